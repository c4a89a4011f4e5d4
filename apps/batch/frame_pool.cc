#include "apps/batch/frame_pool.h"

namespace mv::batch {

FramePool::FramePool(const std::vector<DatasetFrame>& frames, const BatchOptions& options, const BatchLibrary* library, int threads)
    : frames_(frames), options_(options), library_(library) {
  const int n = threads > 0 ? threads : std::max(1u, std::thread::hardware_concurrency());
  for (int i = 0; i < n; ++i) workers_.emplace_back([this] { work(); });
}

FramePool::~FramePool() {
  {
    std::lock_guard lock(mutex_);
    closing_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : workers_) t.join();
}

void FramePool::put(std::size_t frame) {
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(frame);
    ++held_;
  }
  wake_.notify_one();
}

std::size_t FramePool::held() {
  std::lock_guard lock(mutex_);
  return held_;
}

std::vector<std::pair<std::size_t, FrameOutcome>> FramePool::take() {
  std::lock_guard lock(mutex_);
  return take_locked();
}

std::vector<std::pair<std::size_t, FrameOutcome>> FramePool::take_locked() {
  std::vector<std::pair<std::size_t, FrameOutcome>> out;
  out.swap(outbox_);
  held_ -= out.size();
  return out;
}

std::vector<std::pair<std::size_t, FrameOutcome>> FramePool::wait_take() {
  std::unique_lock lock(mutex_);
  finished_.wait(lock, [&] { return !outbox_.empty() || held_ == 0; });
  return take_locked();
}

void FramePool::work() {
  while (true) {
    std::size_t frame = 0;
    {
      std::unique_lock lock(mutex_);
      wake_.wait(lock, [&] { return closing_ || !queue_.empty(); });
      if (queue_.empty()) return;  // closing, nothing left
      frame = queue_.front();
      queue_.pop_front();
    }
    FrameOutcome out = run_frame(frames_[frame], frame, options_, library_);
    {
      std::lock_guard lock(mutex_);
      outbox_.emplace_back(frame, std::move(out));
    }
    finished_.notify_all();
  }
}

}  // namespace mv::batch
