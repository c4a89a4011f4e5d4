// apps/batch/dataset.h
// A data set for `modelview batch`: its frames, each one scene file, in a fixed order
// (the order of every result file, whatever the parallelism).
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

namespace mv::batch {

struct DatasetFrame {
  std::string id;     // the frame's path relative to the data set (a folder or scene file name); unique
  std::string scene;  // the scene file
};

// DATASET is
//  - a folder: its frame folders (sub-folders holding scene.yaml, as `simulate --count`
//    and `import` write them) and scene files (.yaml, .yml), in name order; or
//  - a list file (any other file): one scene file or frame folder per line, relative to
//    the list's folder, blank lines and '#' comments skipped, in the list's order.
// Throws InputError(dataset, "frames", ...) for a missing data set, an empty one, a list
// entry that is neither a scene file nor a frame folder, a frame listed twice, or a list
// longer than 10,000,000 lines or with a line over 4,096 bytes.
std::vector<DatasetFrame> list_dataset(const std::string& dataset);

// The numbers truth.json beside `scene_path` holds about a simulated frame (range_m,
// heading_deg, time_hours), or an empty object when there is none or it cannot be read
// (metadata is optional: the frame still runs). Reads at most 4 MiB.
nlohmann::json frame_metadata(const std::string& scene_path);
// The same from truth.json's text (for tests and the fuzz harness).
nlohmann::json frame_metadata_from_text(const std::string& text);

}  // namespace mv::batch
