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

RunTally::RunTally(std::size_t frames, std::size_t pending) {
  p_.pending = pending;
  p_.skipped = frames - pending;
}

void RunTally::journal_frame(Journal& journal, const std::string& id, const nlohmann::json& record, double seconds, int rank,
                             const ProgressSink& progress, const TimingSink& timing) {
  const auto a0 = std::chrono::steady_clock::now();
  journal.append(record);
  const auto a1 = std::chrono::steady_clock::now();
  p_.journal_seconds += std::chrono::duration<double>(a1 - a0).count();
  ++p_.done;
  p_.failed += record.value("status", "") != "ok";
  p_.seconds = std::chrono::duration<double>(a1 - t0_).count();
  if (timing) timing({id, seconds, rank});
  if (progress) progress(p_);
}

BatchProgress run_batch(const std::vector<DatasetFrame>& frames, const std::vector<std::size_t>& pending, const BatchOptions& options,
                        const BatchLibrary* library, Journal& journal, int threads, const ProgressSink& progress,
                        const TimingSink& timing) {
  RunTally tally(frames.size(), pending.size());
  std::mutex mutex;  // the tally (the journal, the progress, the sinks)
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
            std::lock_guard lock(mutex);
            tally.journal_frame(journal, frames[i].id, out.record, out.seconds, 0, progress, timing);
          }
        },
        tbb::simple_partitioner());
  });
  return tally.progress();
}

}  // namespace mv::batch
