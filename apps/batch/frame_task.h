// apps/batch/frame_task.h
// One frame of a batch: its task run on its scene, and the record the journal keeps.
// A record holds only what the task computed from the frame (deterministic: the same
// bytes whatever the parallelism or the machine count, given the seeds); the time a
// frame took is kept beside it (FrameOutcome::seconds, timings.csv).
//
// Record fields (JSON; docs/batch.md lists them): "id", "frame" (its index in the data
// set), "status" ("ok" or "failed"), "error" (failed: the message, naming the file),
// "meta" (truth.json beside a simulated frame: range_m, heading_deg, time_hours), and
//   match:     "fits" — per model: model, verdict, reason, terms, sigma, pose (W to
//              platform, or world_from_model for a lidar fit), offsets_px, errors against
//              the truth and "success" (the coregistration success rule) when it has one;
//   recognize: "verdict", "candidates" (centre, verdict, best model, error) and
//              "vehicles" — per true model: detected (a candidate within 2 m), named (the
//              best model there when not "no match"), right (named as the truth's name).
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "apps/batch/dataset.h"
#include "match/match_options.h"
#include "match/recognize_scene.h"

namespace mv::batch {

enum class BatchTask { match, recognize };
const char* to_string(BatchTask t);

struct BatchOptions {
  BatchTask task = BatchTask::match;
  MatchOptions match;                  // task match (init perturb starts off the truth, seeded per frame)
  SceneRecognitionOptions recognize;   // task recognize
  std::string models;                  // task recognize: the library (recognize_scene.h model_library_entries)
  void validate() const;               // InputError("<batch>", key, ...)
  // What makes two runs' records comparable: the task, its options in full, the library.
  // The journal's header (a rerun with another is refused).
  nlohmann::json header() const;
};

// The library a recognize batch shares between its frames, loaded once.
struct BatchLibrary {
  std::vector<ModelEntry> entries;
  std::vector<Model> models;
};

struct FrameOutcome {
  nlohmann::json record;
  double seconds = 0;  // wall time of the frame (load, task), not in the record
};

// Runs the task on one frame. Never throws for the frame's own input: a bad scene or
// data file is a "failed" record with the error's message. `library`: task recognize.
// The match's seed for frame `index` is options.match.seed + index, so each frame of a
// perturbed start has its own start and a rerun the same.
FrameOutcome run_frame(const DatasetFrame& frame, std::size_t index, const BatchOptions& options, const BatchLibrary* library);

}  // namespace mv::batch
