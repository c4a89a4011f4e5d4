// apps/viewer/recognize_controller.h
// Runs one recognition (match/recognize_scene.h recognize_in_scene) for the viewer on a
// worker thread, so the window keeps drawing while the library's models are loaded and
// fitted: the events it reports (candidates, each fit as it ends) are collected for the
// UI to show the search, and it can be cancelled (the run returns what it has).
//
// Threads: every public function is for the UI thread; the worker touches only the
// shared Channel (mutex-protected) and its own copies of the scene and data.
#pragma once

#include <atomic>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "apps/viewer/match_controller.h"
#include "match/recognize_scene.h"

namespace mv::viewer {

class RecognizeController {
 public:
  RecognizeController() = default;
  ~RecognizeController();  // cancels and joins the worker
  RecognizeController(const RecognizeController&) = delete;
  RecognizeController& operator=(const RecognizeController&) = delete;

  // Starts a recognition of `scene` (its data already loaded) with the library named by
  // `library` (a .yaml library, a folder or a list: model_library_entries). The previous
  // run, if any, is cancelled and forgotten. The library is read on the worker: a bad one
  // ends the run "failed" with its message.
  void start(const Scene& scene, const SceneData& data, const std::string& library, const SceneRecognitionOptions& options);
  // No further fit starts; the run ends "cancelled" with the hypotheses it has.
  void cancel();
  void reset();  // stops any run and forgets it: back to idle

  // Moves the events the worker delivered into events() and notices the end of the run.
  // Returns how many events arrived since the last call.
  std::size_t poll();

  // idle, running, done, cancelled or failed (never paused).
  MatchState state() const { return state_; }
  bool active() const { return state_ == MatchState::running; }
  const std::vector<RecognitionEvent>& events() const { return events_; }
  // The library once the worker has read it (empty before), in the result's model order.
  const std::vector<ModelEntry>& entries() const { return entries_; }
  const std::vector<Model>& models() const { return models_; }
  // The result once state() is done or cancelled.
  const std::optional<Recognition>& result() const { return result_; }
  const std::string& error() const { return error_; }  // once failed
  const std::string& library() const { return library_; }
  // Of the current run: fits ended and the total its stage will run.
  RecognitionEvent::Stage stage() const { return stage_; }
  int done() const { return done_; }
  int total() const { return total_; }

 private:
  struct Channel {
    std::mutex mutex;
    std::vector<RecognitionEvent> delivered;  // not yet moved to events_
    bool library_ready = false;
    std::vector<ModelEntry> entries;
    std::vector<Model> models;
    bool finished = false;
    std::optional<Recognition> result;
    std::string error;
    std::atomic<bool> cancel{false};
  };
  void stop();
  void collect(Channel& ch);

  std::shared_ptr<Channel> channel_;
  std::thread worker_;
  MatchState state_ = MatchState::idle;
  std::vector<RecognitionEvent> events_;
  std::vector<ModelEntry> entries_;
  std::vector<Model> models_;
  std::optional<Recognition> result_;
  std::string error_, library_;
  RecognitionEvent::Stage stage_ = RecognitionEvent::Stage::detected;
  int done_ = 0, total_ = 0;
};

}  // namespace mv::viewer
