// apps/batch/batch_runner.h
// Runs a data set's unfinished frames on every core (oneTBB): frames are taken one at a
// time by whichever thread is free (frames differ in cost), each finished frame's
// record is appended to the journal at once, and the run goes on past failed frames.
// batch/mpi_batch.h spreads the same over MPI ranks.
#pragma once

#include <chrono>
#include <functional>
#include <string>
#include <vector>

#include "apps/batch/dataset.h"
#include "apps/batch/frame_task.h"
#include "apps/batch/journal.h"

namespace mv::batch {

struct BatchProgress {
  std::size_t done = 0;     // frames finished in this run
  std::size_t failed = 0;   // of those, failed
  std::size_t pending = 0;  // frames this run had to do (the data set less those already journalled)
  std::size_t skipped = 0;  // frames an earlier run had finished
  double seconds = 0;       // since this run started
  // Of that, appending to the journal (a write and an fsync per frame), summed over
  // threads; and, with MPI, rank 0's hand-out (answering requests, receiving and
  // journalling records).
  double journal_seconds = 0, handout_seconds = 0;
};
// Called after every finished frame, from one thread at a time.
using ProgressSink = std::function<void(const BatchProgress&)>;

// A frame's time, kept beside the journal (RESULTS/timings.jsonl): not a result.
struct FrameTiming {
  std::string id;
  double seconds = 0;
  int rank = 0;  // the MPI rank that ran it (0 without MPI)
};
using TimingSink = std::function<void(const FrameTiming&)>;

// A run's progress as its frames are journalled. Both runners (run_batch here, the MPI
// coordinator in mpi_batch.h) journal each finished frame through it. One caller at a time.
class RunTally {
 public:
  RunTally(std::size_t frames, std::size_t pending);
  // Appends the frame's record to the journal (timing the append), counts it, and tells
  // the sinks.
  void journal_frame(Journal& journal, const std::string& id, const nlohmann::json& record, double seconds, int rank,
                     const ProgressSink& progress, const TimingSink& timing);
  BatchProgress& progress() { return p_; }  // the MPI coordinator adds its hand-out time

 private:
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
  BatchProgress p_;
};

// The indices of `frames` the journal does not hold yet, in order.
std::vector<std::size_t> pending_frames(const std::vector<DatasetFrame>& frames, const Journal& journal);

// Runs `pending` (indices into `frames`) with at most `threads` frames at once (0: all
// cores), appending each record to `journal`. Returns the final progress.
BatchProgress run_batch(const std::vector<DatasetFrame>& frames, const std::vector<std::size_t>& pending, const BatchOptions& options,
                        const BatchLibrary* library, Journal& journal, int threads, const ProgressSink& progress = {},
                        const TimingSink& timing = {});

}  // namespace mv::batch
