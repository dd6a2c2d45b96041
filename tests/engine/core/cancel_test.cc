#include "engine/core/cancel.h"

#include <gtest/gtest.h>

#include <thread>

namespace perch {
namespace {

TEST(CancelTokenTest, CopiesShareOneFlagAcrossThreads) {
  CancelToken token;
  EXPECT_FALSE(token.cancelled());
  std::thread worker([copy = token] {
    while (!copy.cancelled()) std::this_thread::yield();
  });
  token.Cancel();
  worker.join();  // would hang (and time out) if the copy did not see the flag
  EXPECT_TRUE(token.cancelled());
}

TEST(CancelTokenTest, SeparateTokensAreIndependent) {
  CancelToken a, b;
  a.Cancel();
  EXPECT_TRUE(a.cancelled());
  EXPECT_FALSE(b.cancelled());
}

}  // namespace
}  // namespace perch
