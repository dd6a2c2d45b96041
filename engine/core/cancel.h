// A cancel token: the GUI's Cancel button (or the CLI's Ctrl-C) sets it, long-running engine
// loops poll it between frames and return StatusCode::kCancelled. Copies share one flag, so the
// caller keeps a copy and hands another to the run.
//
//   CancelToken token;
//   worker = std::thread([token] { for (...) { if (token.cancelled()) return; ... } });
//   token.Cancel();
#pragma once

#include <atomic>
#include <memory>

namespace perch {

class CancelToken {
 public:
  CancelToken() : flag_(std::make_shared<std::atomic<bool>>(false)) {}
  void Cancel() const { flag_->store(true, std::memory_order_relaxed); }
  bool cancelled() const { return flag_->load(std::memory_order_relaxed); }

 private:
  std::shared_ptr<std::atomic<bool>> flag_;
};

}  // namespace perch
