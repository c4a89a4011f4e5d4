// sim/frame_directory.h
// A simulated frame on disk: a scene file the rest of ModelView loads unchanged
// (scene/scene.h), the three sensor images in the formats that scene file names, and
// the ground truth.
//
//   scene.yaml              sensors (color, flir, ladar; Table 1), their data files, the
//                           model(s) with their true poses, and `truth` (poses, XY offsets)
//   color.png               720 x 480 RGB, 8-bit sRGB
//   flir.png                256 x 256 grey, 8- or 16-bit (automatic gain)
//   ladar.png               120 x 24 16-bit raw counts: range_ft = raw x 1074 / 4095,
//                           0 = no return (sky, beyond 1074 ft, dropout)
//   truth_mask_<sensor>.png 8-bit object ids per pixel of each sensor: 0 background
//                           (terrain, clutter, sky), i + 1 = model i of scene.yaml
//   truth_range_<sensor>.png noise-free range per LADAR pixel, 16-bit counts with
//                           65535 = 1074 ft (5.0 mm steps; 0 = nothing within range)
//   truth.json              everything else that is true: options, sun, air temperature,
//                           depression, site_from_world, sensor poses, file encodings
#pragma once

#include <functional>
#include <string>
#include <vector>

#include "scene/scene.h"
#include "sim/simulate.h"

namespace mv {

// The scene file's content for `frame`, as if stored at `scene_path`: data files and
// model sources (built-ins as "builtin:<name>", mesh files as absolute paths) and
// GroundTruth equal to the true poses; platform_from_world is the true pose too.
Scene frame_scene(const SimFrame& frame, const std::string& scene_path);

// The names of every file write_frame_directory writes for `frame`.
std::vector<std::string> frame_file_names(const SimFrame& frame);

// Writes `frame` into `dir` (created with its parents when missing). An existing
// directory must be empty or a previous frame directory — holding only files whose
// names frame directories use — otherwise InputError(dir, "", "... exists and holds
// other files ...") is thrown before anything is written.
// The whole frame is atomic: it is written into a temporary sibling folder
// (temporary_name(dir), geometry/file_io.h) and then swapped with `dir` in one
// rename (renameat2 RENAME_EXCHANGE), so a process killed at any moment leaves the
// old frame or the new one, never a mix; a temporary left by a killed run is removed
// by the next. Throws InputError(path, ...) on a failed write.
void write_frame_directory(const SimFrame& frame, const std::string& dir);

// A data set of `count` frames (dataset_frame_options(base, i)) in `root`, as
// root/frame-0000, frame-0001, ...: frame i is written (PNG encoding, files) on a
// thread of its own while frame i + 1 is simulated, so at most two frames are in
// memory whatever the count. `root` may be new, empty or a previous data set (only
// frame-NNNN folders); anything else there is refused (InputError(root, ...)) and
// left alone. `on_frame(i)` (may be empty) is called after frame i is simulated.
void write_simulated_dataset(const SimOptions& base, int count, const std::string& root,
                             const std::function<void(int)>& on_frame = {});
// "frame-0007": the folder of frame i of a data set.
std::string dataset_frame_name(int index);

}  // namespace mv
