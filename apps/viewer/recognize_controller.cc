#include "apps/viewer/recognize_controller.h"

#include <exception>

namespace mv::viewer {

RecognizeController::~RecognizeController() { stop(); }

void RecognizeController::stop() {
  if (channel_) channel_->cancel = true;
  if (worker_.joinable()) worker_.join();
  channel_.reset();
}

void RecognizeController::reset() {
  stop();
  events_.clear();
  entries_.clear();
  models_.clear();
  result_.reset();
  error_.clear();
  state_ = MatchState::idle;
  done_ = total_ = 0;
}

void RecognizeController::start(const Scene& scene, const SceneData& data, const std::string& library,
                                const SceneRecognitionOptions& options) {
  reset();
  library_ = library;
  channel_ = std::make_shared<Channel>();
  state_ = MatchState::running;
  // The worker holds the channel by shared_ptr and its own copies of the inputs.
  worker_ = std::thread([ch = channel_, scene, data, library, options] {
    std::optional<Recognition> result;
    std::string error;
    try {
      std::vector<ModelEntry> entries = model_library_entries(library);
      std::vector<Model> models = load_library_models(entries, library);
      {
        std::lock_guard lock(ch->mutex);
        ch->entries = entries;
        ch->models = models;
        ch->library_ready = true;
      }
      RecognitionMonitor monitor;
      monitor.cancel = &ch->cancel;
      monitor.on_event = [&ch](const RecognitionEvent& e) {
        std::lock_guard lock(ch->mutex);
        ch->delivered.push_back(e);
      };
      result = recognize_in_scene(scene, data, entries, models, options, monitor);
    } catch (const std::exception& e) {
      error = e.what();
    }
    std::lock_guard lock(ch->mutex);
    ch->result = std::move(result);
    ch->error = std::move(error);
    ch->finished = true;
  });
}

void RecognizeController::cancel() {
  if (active() && channel_) channel_->cancel = true;
}

void RecognizeController::collect(Channel& ch) {
  if (ch.library_ready && entries_.empty()) {
    entries_ = std::move(ch.entries);
    models_ = std::move(ch.models);
  }
  for (RecognitionEvent& e : ch.delivered) {
    stage_ = e.stage;
    done_ = e.done;
    total_ = e.total;
    events_.push_back(std::move(e));
  }
  ch.delivered.clear();
}

std::size_t RecognizeController::poll() {
  if (!channel_) return 0;
  const std::size_t before = events_.size();
  bool finished = false;
  {
    std::lock_guard lock(channel_->mutex);
    collect(*channel_);
    finished = channel_->finished;
  }
  if (finished) {
    worker_.join();  // the worker is done with the channel
    collect(*channel_);
    result_ = std::move(channel_->result);
    error_ = std::move(channel_->error);
    state_ = !result_ ? MatchState::failed : result_->cancelled ? MatchState::cancelled : MatchState::done;
    channel_.reset();
  }
  return events_.size() - before;
}

}  // namespace mv::viewer
