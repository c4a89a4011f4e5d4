#include "apps/viewer/match_controller.h"

#include <exception>

namespace mv::viewer {

const char* to_string(MatchState s) {
  switch (s) {
    case MatchState::idle: return "idle";
    case MatchState::running: return "running";
    case MatchState::paused: return "paused";
    case MatchState::done: return "done";
    case MatchState::cancelled: return "cancelled";
    case MatchState::failed: return "failed";
  }
  return "?";
}

MatchController::MatchController() = default;

MatchController::~MatchController() { stop(); }

void MatchController::stop() {
  if (channel_) {
    {
      std::lock_guard lock(channel_->mutex);
      channel_->cancelled = true;
    }
    channel_->wake.notify_all();
  }
  job_.reset();  // cancels and joins; the sink is no longer blocked
  channel_.reset();
}

void MatchController::start(const Scene& scene, const SceneData& data, const MatchOptions& options, bool start_paused) {
  stop();
  trace_.clear();
  result_.reset();
  error_.clear();
  scene_ = scene;
  channel_ = std::make_shared<Channel>();
  channel_->paused = start_paused;
  // The sink holds the channel by shared_ptr: it stays valid while the worker runs.
  TraceSink sink = [ch = channel_](const TraceStep& step) {
    std::unique_lock lock(ch->mutex);
    ch->delivered.push_back(step);
    if (ch->paused && !ch->cancelled) {
      ch->wake.wait(lock, [&] { return !ch->paused || ch->step_tokens > 0 || ch->cancelled; });
      if (ch->step_tokens > 0) --ch->step_tokens;
    }
  };
  state_ = start_paused ? MatchState::paused : MatchState::running;
  job_ = std::make_unique<MatchJob>(scene, data, options, std::move(sink));
}

void MatchController::reset() {
  stop();
  trace_.clear();
  result_.reset();
  error_.clear();
  state_ = MatchState::idle;
}

void MatchController::pause() {
  if (!active() || !channel_) return;
  std::lock_guard lock(channel_->mutex);
  channel_->paused = true;
  channel_->step_tokens = 0;
  state_ = MatchState::paused;
}

void MatchController::resume() {
  if (!active() || !channel_) return;
  {
    std::lock_guard lock(channel_->mutex);
    channel_->paused = false;
    state_ = MatchState::running;
  }
  channel_->wake.notify_all();
}

void MatchController::step() {
  if (!active() || !channel_) return;
  {
    std::lock_guard lock(channel_->mutex);
    channel_->paused = true;
    ++channel_->step_tokens;
    state_ = MatchState::paused;
  }
  channel_->wake.notify_all();
}

void MatchController::cancel() {
  if (!active() || !channel_) return;
  {
    std::lock_guard lock(channel_->mutex);
    channel_->cancelled = true;
  }
  channel_->wake.notify_all();
  job_->cancel();
}

std::size_t MatchController::poll() {
  if (!channel_) return 0;
  std::size_t n = 0;
  bool cancelled = false;
  {
    std::lock_guard lock(channel_->mutex);
    n = channel_->delivered.size();
    for (auto& s : channel_->delivered) trace_.push_back(std::move(s));
    channel_->delivered.clear();
    cancelled = channel_->cancelled;
  }
  if (job_ && job_->done()) {
    try {
      result_ = job_->wait();
      state_ = (cancelled || result_->search.cancelled) ? MatchState::cancelled : MatchState::done;
    } catch (const std::exception& e) {
      error_ = e.what();
      state_ = MatchState::failed;
    }
    job_.reset();
    // Steps the worker delivered after the lock above (the final one) are collected here.
    std::lock_guard lock(channel_->mutex);
    n += channel_->delivered.size();
    for (auto& s : channel_->delivered) trace_.push_back(std::move(s));
    channel_->delivered.clear();
  }
  return n;
}

}  // namespace mv::viewer
