// apps/viewer/match_controller.h
// Drives one recognition run (match/run_match.h MatchJob) for the viewer: Run, Pause,
// Step, Cancel, and the trace of accepted steps the displays follow (paper §8).
//
// MatchJob runs the search on a worker thread and hands every accepted TraceStep to a
// sink on that thread. Pause and Step are implemented here, in the sink: while paused
// the sink blocks on a condition variable after delivering its step, so the search
// stops between accepted steps; step() lets exactly one more accepted step through;
// cancel() releases the sink and cancels the job (the search returns its best so far).
//
// Threads: every public function is for the UI thread; the sink is the only code that
// runs on the worker, and it touches only the shared Channel (mutex-protected).
#pragma once

#include <condition_variable>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "match/run_match.h"
#include "match/search.h"
#include "scene/scene.h"

namespace mv::viewer {

enum class MatchState { idle, running, paused, done, cancelled, failed };
const char* to_string(MatchState s);

class MatchController {
 public:
  MatchController();
  ~MatchController();  // releases a paused sink, cancels and joins the worker
  MatchController(const MatchController&) = delete;
  MatchController& operator=(const MatchController&) = delete;

  // Starts a run on `scene` (its rig is the "pose" start) and `data`; the previous
  // run, if any, is cancelled and its trace dropped. `start_paused` delivers the start
  // step (step 0) and waits for step()/resume().
  void start(const Scene& scene, const SceneData& data, const MatchOptions& options, bool start_paused = false);
  void pause();
  void resume();
  void step();    // one more accepted step, then paused again
  void cancel();  // the search stops within one evaluation; its best so far is the result
  // Stops any run and forgets its trace: back to idle.
  void reset();

  // Moves steps the worker delivered into trace() and notices the end of the run.
  // Returns how many steps arrived since the last call.
  std::size_t poll();

  MatchState state() const { return state_; }
  bool active() const { return state_ == MatchState::running || state_ == MatchState::paused; }
  const std::vector<TraceStep>& trace() const { return trace_; }
  // The run's result once state() is done or cancelled.
  const std::optional<MatchResult>& result() const { return result_; }
  // The error message once state() is failed (e.g. the scene has no data to match).
  const std::string& error() const { return error_; }
  // The scene the run started from (scene_at_trace_step needs it).
  const Scene& scene() const { return scene_; }

 private:
  struct Channel {
    std::mutex mutex;
    std::condition_variable wake;
    std::vector<TraceStep> delivered;  // not yet moved to trace_
    bool paused = false;
    bool cancelled = false;
    int step_tokens = 0;  // accepted steps allowed through while paused
  };
  void stop();

  std::shared_ptr<Channel> channel_;
  std::unique_ptr<MatchJob> job_;
  MatchState state_ = MatchState::idle;
  std::vector<TraceStep> trace_;
  std::optional<MatchResult> result_;
  std::string error_;
  Scene scene_;
};

}  // namespace mv::viewer
