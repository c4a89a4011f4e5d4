// python/src/py_progress.h
// Long calls (match, recognize) run with the GIL released; these carry their progress
// back to a Python callback and a cancel from another Python thread.
#pragma once

#include <atomic>
#include <exception>
#include <memory>
#include <utility>

#include "py_common.h"

namespace mv::py {

// A cancel switch a script hands to a long call and sets from another thread.
struct CancelToken {
  std::atomic<bool> flag{false};
};
void bind_cancel(pyb::module_& m);

// Calls a Python progress callback from any thread (taking the GIL for it). If the
// callback raises, the run is cancelled (the token, when given, is set) and the
// exception is kept for rethrow() once the call is back with the GIL.
class ProgressRelay {
 public:
  ProgressRelay(pyb::object callback, std::shared_ptr<CancelToken> token)
      : callback_(std::move(callback)), token_(std::move(token)) {}
  const std::atomic<bool>* flag() const { return token_ ? &token_->flag : &own_flag_; }
  // make_args() builds the callback's argument (with the GIL held).
  template <typename MakeArgs>
  void report(const MakeArgs& make_args) {
    if (callback_.is_none()) return;
    // error_ is read and written only with the GIL held, which orders the threads (a
    // mutex here could deadlock: a callback gives the GIL up between bytecodes).
    pyb::gil_scoped_acquire gil;
    if (error_) return;
    try {
      callback_(make_args());
    } catch (...) {
      error_ = std::current_exception();
      (token_ ? token_->flag : own_flag_).store(true);
    }
  }
  // Rethrows the callback's exception, if any (call with the GIL held).
  void rethrow() {
    if (error_) std::rethrow_exception(std::exchange(error_, nullptr));
  }

 private:
  pyb::object callback_;
  std::shared_ptr<CancelToken> token_;
  std::atomic<bool> own_flag_{false};
  std::exception_ptr error_;
};

}  // namespace mv::py
