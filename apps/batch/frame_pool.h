// apps/batch/frame_pool.h
// A rank's own threads for batch --mpi: `threads` workers run the frames put in its
// queue and leave each outcome in its outbox, for the rank's MPI thread to pass on.
#pragma once

#include <condition_variable>
#include <deque>
#include <mutex>
#include <thread>
#include <utility>
#include <vector>

#include "apps/batch/frame_task.h"

namespace mv::batch {

class FramePool {
 public:
  FramePool(const std::vector<DatasetFrame>& frames, const BatchOptions& options, const BatchLibrary* library, int threads);
  ~FramePool();  // finishes the frames it holds, then joins
  FramePool(const FramePool&) = delete;
  FramePool& operator=(const FramePool&) = delete;

  int threads() const { return static_cast<int>(workers_.size()); }
  void put(std::size_t frame);
  // Frames put and not yet taken back by take(): queued, running or in the outbox.
  std::size_t held();
  // The outcomes finished since the last call, with their frames' indices.
  std::vector<std::pair<std::size_t, FrameOutcome>> take();
  // The same, waiting until there is at least one (or nothing is held).
  std::vector<std::pair<std::size_t, FrameOutcome>> wait_take();

 private:
  void work();
  std::vector<std::pair<std::size_t, FrameOutcome>> take_locked();  // mutex_ held
  const std::vector<DatasetFrame>& frames_;
  const BatchOptions& options_;
  const BatchLibrary* library_;
  std::mutex mutex_;
  std::condition_variable wake_, finished_;
  std::deque<std::size_t> queue_;
  std::vector<std::pair<std::size_t, FrameOutcome>> outbox_;
  std::size_t held_ = 0;
  bool closing_ = false;
  std::vector<std::thread> workers_;
};

}  // namespace mv::batch
