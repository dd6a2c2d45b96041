// One background thread that runs jobs in the order they are given, at most one waiting behind
// the one running: what lets a pipeline work on frame k+1 while its second stage finishes
// frame k, without ever running two of that stage's jobs at once or falling more than a frame
// behind.
//
//   SerialWorker worker;
//   worker.Submit([&] { ... frame k's second stage ... });  // waits while a job is queued
//   worker.Wait();                                          // all done: its state may be read
//
// A job runs to its end; the destructor waits for the jobs given. An exception that leaves a
// job is kept and thrown again by the next Submit or Wait, on the caller's thread (as if the
// job had run there); the job queued behind it is dropped.
#pragma once

#include <condition_variable>
#include <exception>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>

namespace perch {

class SerialWorker {
 public:
  SerialWorker() : thread_([this] { Loop(); }) {}
  ~SerialWorker() {
    {
      std::unique_lock<std::mutex> lock(mutex_);
      changed_.wait(lock, [this] { return !queued_ && !running_; });
      stopping_ = true;
    }
    changed_.notify_all();
    thread_.join();
  }
  SerialWorker(const SerialWorker&) = delete;
  SerialWorker& operator=(const SerialWorker&) = delete;

  // Queues `job` behind the one running; blocks while another is already queued.
  void Submit(std::function<void()> job) {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return !queued_ || failure_; });
    RethrowFailure();
    queued_ = std::move(job);
    changed_.notify_all();
  }
  // Blocks until every job given has run.
  void Wait() {
    std::unique_lock<std::mutex> lock(mutex_);
    changed_.wait(lock, [this] { return !queued_ && !running_; });
    RethrowFailure();
  }

 private:
  void Loop() {
    std::unique_lock<std::mutex> lock(mutex_);
    for (;;) {
      changed_.wait(lock, [this] { return queued_ || stopping_; });
      if (!queued_) return;  // stopping, nothing left
      std::function<void()> job = std::move(*queued_);
      queued_.reset();
      running_ = true;
      changed_.notify_all();  // a Submit waiting for the slot may queue the next job now
      lock.unlock();
      std::exception_ptr failure;
      try {
        job();
      } catch (...) {
        failure = std::current_exception();
      }
      lock.lock();
      running_ = false;
      if (failure) {
        failure_ = failure;
        queued_.reset();
      }
      changed_.notify_all();
    }
  }

  // With the lock held.
  void RethrowFailure() {
    if (!failure_) return;
    std::exception_ptr failure = failure_;
    failure_ = nullptr;
    std::rethrow_exception(failure);
  }

  std::mutex mutex_;
  std::condition_variable changed_;
  std::optional<std::function<void()>> queued_;
  bool running_ = false, stopping_ = false;
  std::exception_ptr failure_;
  std::thread thread_;  // last: started once the state above exists
};

}  // namespace perch
