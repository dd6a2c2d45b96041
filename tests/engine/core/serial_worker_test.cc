#include "engine/core/serial_worker.h"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <stdexcept>
#include <thread>
#include <vector>

namespace perch {
namespace {

TEST(SerialWorkerTest, RunsJobsInOrderOnOneOtherThread) {
  std::vector<int> order;
  std::vector<std::thread::id> threads;
  {
    SerialWorker worker;
    for (int i = 0; i < 50; ++i) {
      worker.Submit([&, i] {
        order.push_back(i);  // never two at once: no lock needed
        threads.push_back(std::this_thread::get_id());
      });
    }
    worker.Wait();
    ASSERT_EQ(order.size(), 50u);
  }
  for (int i = 0; i < 50; ++i) EXPECT_EQ(order[i], i);
  for (const auto& id : threads) {
    EXPECT_EQ(id, threads.front());
    EXPECT_NE(id, std::this_thread::get_id());
  }
}

// One job running and one waiting at most: the caller never runs more than a frame ahead.
TEST(SerialWorkerTest, SubmitWaitsWhileAJobIsQueued) {
  SerialWorker worker;
  std::atomic<bool> release{false};
  std::atomic<int> done{0};
  worker.Submit([&] {
    while (!release) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    ++done;
  });
  worker.Submit([&] { ++done; });  // queued behind the running one
  std::atomic<bool> third_submitted{false};
  std::thread caller([&] {
    worker.Submit([&] { ++done; });
    third_submitted = true;
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(50));
  EXPECT_FALSE(third_submitted) << "the slot was taken";
  release = true;
  caller.join();
  worker.Wait();
  EXPECT_EQ(done, 3);
}

TEST(SerialWorkerTest, AnExceptionComesOutOfTheNextCallAndDropsTheQueuedJob) {
  SerialWorker worker;
  std::atomic<bool> dropped_ran{false}, later_ran{false};
  worker.Submit([] { throw std::runtime_error("job failed"); });
  // The next call throws: the Submit, if the job has failed by then, or else the Wait, with the
  // job queued behind the failing one dropped.
  EXPECT_THROW(
      {
        worker.Submit([&] { dropped_ran = true; });
        worker.Wait();
      },
      std::runtime_error);
  worker.Wait();  // reported once
  EXPECT_FALSE(dropped_ran);
  worker.Submit([&] { later_ran = true; });
  worker.Wait();
  EXPECT_TRUE(later_ran) << "the worker goes on after a failure";
}

TEST(SerialWorkerTest, TheDestructorWaitsForTheJobsGiven) {
  std::atomic<int> done{0};
  {
    SerialWorker worker;
    for (int i = 0; i < 3; ++i) {
      worker.Submit([&] {
        std::this_thread::sleep_for(std::chrono::milliseconds(5));
        ++done;
      });
    }
  }
  EXPECT_EQ(done, 3);
}

}  // namespace
}  // namespace perch
