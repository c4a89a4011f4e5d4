#include "apps/batch/mpi_batch.h"

#include <mpi.h>
#include <tbb/global_control.h>

#include <chrono>
#include <cstdio>
#include <exception>
#include <sstream>
#include <thread>

#include "apps/batch/frame_pool.h"
#include "geometry/error.h"

namespace mv::batch {
namespace {

enum Tag : int { kRequest = 1, kWork = 2, kStop = 3, kResult = 4, kDone = 5 };

using Clock = std::chrono::steady_clock;

void send_int(int to, Tag tag, long long v) { MPI_Send(&v, 1, MPI_LONG_LONG, to, tag, MPI_COMM_WORLD); }
long long recv_int(int from, Tag tag) {
  long long v = 0;
  MPI_Recv(&v, 1, MPI_LONG_LONG, from, tag, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return v;
}

std::string result_message(std::size_t frame, const FrameOutcome& out) {
  std::ostringstream s;
  s.precision(17);
  s << frame << " " << out.seconds << "\n" << out.record.dump();
  return s.str();
}

// Rank 0's wait when a pass of its loop found nothing to do: from 50 us doubling to 2 ms
// while nothing comes (polling costs the frames' threads CPU: at a fixed 200 us, 2 ranks
// on 2 cores ran 14% slower than 2 threads), back to 50 us once something does. A
// request waits at most ~2 ms for its answer; a frame takes ~0.5 s.
class Backoff {
 public:
  void busy() { wait_ = kMin; }
  void idle() {
    std::this_thread::sleep_for(wait_);
    wait_ = std::min(wait_ * 2, kMax);
  }

 private:
  static constexpr std::chrono::microseconds kMin{50}, kMax{2000};
  std::chrono::microseconds wait_ = kMin;
};

int pool_threads(int threads) { return threads > 0 ? threads : static_cast<int>(std::max(1u, std::thread::hardware_concurrency())); }

}  // namespace

MpiSession::MpiSession(bool use) {
  if (!use) return;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  active_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

MpiSession::~MpiSession() {
  if (!active_) return;
  if (std::uncaught_exceptions() > 0 && size_ > 1) MPI_Abort(MPI_COMM_WORLD, 2);  // the others would wait forever
  MPI_Finalize();
}

void MpiSession::abort_with_error(const std::string& message) {
  if (!active_ || size_ < 2) return;
  std::fprintf(stderr, "error: %s (rank %d of %d)\n", message.c_str(), rank_, size_);
  std::fflush(stderr);
  MPI_Abort(MPI_COMM_WORLD, 2);
}

BatchProgress run_batch_coordinator(MpiSession& mpi, const std::vector<DatasetFrame>& frames, const std::vector<std::size_t>& pending,
                                    const BatchOptions& options, const BatchLibrary* library, Journal& journal, int threads,
                                    const ProgressSink& progress, const TimingSink& timing) {
  const int n_threads = pool_threads(threads);
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(n_threads));
  FramePool pool(frames, options, library, n_threads);
  RunTally tally(frames.size(), pending.size());
  BatchProgress& p = tally.progress();
  std::size_t next = 0;
  int done_workers = 0;
  Backoff backoff;
  const auto record = [&](std::size_t frame, const nlohmann::json& r, double seconds, int rank) {
    tally.journal_frame(journal, frames[frame].id, r, seconds, rank, progress, timing);
  };
  while (done_workers < mpi.size() - 1 || next < pending.size() || pool.held() > 0) {
    bool busy = false;
    int flag = 1;
    MPI_Status st;
    while ((MPI_Iprobe(MPI_ANY_SOURCE, MPI_ANY_TAG, MPI_COMM_WORLD, &flag, &st), flag)) {
      busy = true;
      const auto h0 = Clock::now();
      const double journal_before = p.journal_seconds;
      const int from = st.MPI_SOURCE;
      if (st.MPI_TAG == kRequest) {
        recv_int(from, kRequest);
        if (next < pending.size()) send_int(from, kWork, static_cast<long long>(pending[next++]));
        else send_int(from, kStop, 0);
      } else if (st.MPI_TAG == kResult) {
        int bytes = 0;
        MPI_Get_count(&st, MPI_CHAR, &bytes);
        std::string text(static_cast<std::size_t>(bytes), '\0');
        MPI_Recv(text.data(), bytes, MPI_CHAR, from, kResult, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
        std::istringstream in(text);
        std::size_t frame = 0;
        double seconds = 0;
        in >> frame >> seconds;
        in.ignore(1);
        const std::string json(std::istreambuf_iterator<char>(in), {});
        record(frame, nlohmann::json::parse(json), seconds, from);
      } else if (st.MPI_TAG == kDone) {
        recv_int(from, kDone);
        ++done_workers;
      } else {
        throw InputError("<mpi>", "message", "rank " + std::to_string(from) + " sent an unknown tag " + std::to_string(st.MPI_TAG));
      }
      // The hand-out alone: the journal's write and fsync are counted apart.
      p.handout_seconds += std::chrono::duration<double>(Clock::now() - h0).count() - (p.journal_seconds - journal_before);
    }
    // Rank 0's own threads take frames too, one per free thread.
    while (next < pending.size() && pool.held() < static_cast<std::size_t>(pool.threads())) pool.put(pending[next++]), busy = true;
    for (auto& [frame, out] : pool.take()) record(frame, out.record, out.seconds, 0), busy = true;
    if (busy) backoff.busy();
    else backoff.idle();
  }
  return p;
}

void run_batch_worker(MpiSession& mpi, const std::vector<DatasetFrame>& frames, const BatchOptions& options, const BatchLibrary* library,
                      int threads) {
  (void)mpi;
  const int n_threads = pool_threads(threads);
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<std::size_t>(n_threads));
  FramePool pool(frames, options, library, n_threads);
  // One frame more than threads is held, so a thread that finishes has the next at once.
  const std::size_t depth = static_cast<std::size_t>(pool.threads()) + 1;
  bool stopped = false;
  while (true) {
    // Ask until the pool is full or rank 0 has no more; each answer is waited for (rank 0
    // answers within its poll, ~2 ms at most).
    while (!stopped && pool.held() < depth) {
      send_int(0, kRequest, 0);
      MPI_Status st;
      MPI_Probe(0, MPI_ANY_TAG, MPI_COMM_WORLD, &st);
      if (st.MPI_TAG == kWork) {
        const long long frame = recv_int(0, kWork);
        if (frame < 0 || static_cast<std::size_t>(frame) >= frames.size())
          throw InputError("<mpi>", "message", "rank 0 handed out frame " + std::to_string(frame) + " of " + std::to_string(frames.size()) +
                                                   ": the ranks list different data sets");
        pool.put(static_cast<std::size_t>(frame));
      } else if (st.MPI_TAG == kStop) {
        recv_int(0, kStop);
        stopped = true;
      } else {
        throw InputError("<mpi>", "message", "rank 0 sent an unknown tag " + std::to_string(st.MPI_TAG));
      }
    }
    if (stopped && pool.held() == 0) break;
    // No MPI call while the frames run: wait for one to finish, send its record.
    for (auto& [frame, out] : pool.wait_take()) {
      const std::string m = result_message(frame, out);
      MPI_Send(m.data(), static_cast<int>(m.size()), MPI_CHAR, 0, kResult, MPI_COMM_WORLD);
    }
  }
  send_int(0, kDone, 0);
}

}  // namespace mv::batch
