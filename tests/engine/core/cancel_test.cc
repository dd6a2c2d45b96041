#include "engine/core/cancel.h"

#include <gtest/gtest.h>

#include <thread>

namespace perch {
namespace {

TEST(CancelTokenTest, CopiesShareOneFlagAcrossThreads) {
  CancelToken token;
  EXPECT_FALSE(token.cancelled());
  int iterations = 0;
  std::thread worker([copy = token, &iterations] {
    while (!copy.cancelled()) {
      ++iterations;
      std::this_thread::yield();
    }
  });
  token.Cancel();
  worker.join();  // would hang if the copy did not see the flag
  EXPECT_TRUE(token.cancelled());
  EXPECT_GE(iterations, 0);
}

TEST(CancelTokenTest, SeparateTokensAreIndependent) {
  CancelToken a, b;
  a.Cancel();
  EXPECT_TRUE(a.cancelled());
  EXPECT_FALSE(b.cancelled());
}

}  // namespace
}  // namespace perch
