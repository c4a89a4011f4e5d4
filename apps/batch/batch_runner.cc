#include "apps/batch/batch_runner.h"

#include <tbb/global_control.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <mutex>

namespace mv::batch {

std::vector<std::size_t> pending_frames(const std::vector<DatasetFrame>& frames, const Journal& journal) {
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < frames.size(); ++i)
    if (!journal.done().contains(frames[i].id)) out.push_back(i);
  return out;
}

BatchProgress run_batch(const std::vector<DatasetFrame>& frames, const std::vector<std::size_t>& pending, const BatchOptions& options,
                        const BatchLibrary* library, Journal& journal, int threads, const ProgressSink& progress,
                        const TimingSink& timing) {
  const auto t0 = std::chrono::steady_clock::now();
  BatchProgress p;
  p.pending = pending.size();
  p.skipped = frames.size() - pending.size();
  std::mutex mutex;  // the progress, the sinks
  tbb::task_arena arena(threads > 0 ? threads : tbb::task_arena::automatic);
  arena.execute([&] {
    // Grain 1 and the simple partitioner: each frame is its own task, taken by whichever
    // thread is free.
    tbb::parallel_for(
        tbb::blocked_range<std::size_t>(0, pending.size(), 1),
        [&](const tbb::blocked_range<std::size_t>& r) {
          for (std::size_t k = r.begin(); k < r.end(); ++k) {
            const std::size_t i = pending[k];
            const FrameOutcome out = run_frame(frames[i], i, options, library);
            const auto a0 = std::chrono::steady_clock::now();
            journal.append(out.record);
            const double appending = std::chrono::duration<double>(std::chrono::steady_clock::now() - a0).count();
            std::lock_guard lock(mutex);
            p.journal_seconds += appending;
            ++p.done;
            p.failed += out.record.value("status", "") != "ok";
            p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            if (timing) timing({frames[i].id, out.seconds, 0});
            if (progress) progress(p);
          }
        },
        tbb::simple_partitioner());
  });
  return p;
}

}  // namespace mv::batch
