// apps/batch/mpi_batch.h
// `modelview batch --mpi` under mpirun: rank 0 hands the frames out one at a time to
// whichever rank asks (frames differ in cost) and alone writes the journal; every rank,
// rank 0 too, runs `threads` frames at once. The records are those a single process
// writes (batch/frame_task.h: deterministic), so the result files are byte for byte the
// same. A rank that dies takes the frames it held with it unjournalled (mpirun ends the
// job); a rerun of the same command finishes them.
//
// Messages (MPI_COMM_WORLD): a worker asks for a frame (kRequest), rank 0 answers with
// one (kWork: its index in the data set) or kStop once none are left; a worker sends
// each finished frame's record (kResult: "<index> <seconds>\n<record JSON>") and, once
// it has nothing asked, held or unsent, kDone. Rank 0 ends when every worker is done.
// Built without MPI (no libopenmpi-dev), MpiSession(true) refuses.
#pragma once

#include <string>

#include "apps/batch/batch_runner.h"

namespace mv::batch {

class MpiSession {
 public:
  // use: MPI_Init_thread (only this thread calls MPI); else a session of one.
  // Throws InputError("<command line>", "--mpi", ...) when built without MPI.
  explicit MpiSession(bool use);
  // MPI_Finalize; MPI_Abort when an exception is unwinding (so no rank waits forever).
  ~MpiSession();
  MpiSession(const MpiSession&) = delete;
  MpiSession& operator=(const MpiSession&) = delete;
  // With other ranks: prints "error: <message>" and ends every rank with status 2 (an
  // exception on one rank would leave the others waiting). Alone: returns.
  void abort_with_error(const std::string& message);
  int rank() const { return rank_; }
  int size() const { return size_; }
  bool coordinator() const { return rank_ == 0; }

 private:
  bool active_ = false;
  int rank_ = 0, size_ = 1;
};

// Rank 0: the hand-out, the journal, and its own `threads` frames at once (0: all cores).
BatchProgress run_batch_coordinator(MpiSession& mpi, const std::vector<DatasetFrame>& frames, const std::vector<std::size_t>& pending,
                                    const BatchOptions& options, const BatchLibrary* library, Journal& journal, int threads,
                                    const ProgressSink& progress, const TimingSink& timing);
// Every other rank.
void run_batch_worker(MpiSession& mpi, const std::vector<DatasetFrame>& frames, const BatchOptions& options, const BatchLibrary* library,
                      int threads);

}  // namespace mv::batch
