// match/recognize_scene.h
// Recognition (match/recognize.h) on a scene: its range sensor's returns brought into
// the world frame W (a lidar's sweep, or the paper's LADAR image back-projected, eq 16's
// D(u, v, D)), and a library of models named on the command line.
#pragma once

#include <string>
#include <vector>

#include "match/lidar_scene_fit.h"
#include "match/recognize.h"
#include "scene/scene.h"

namespace mv {

// The scene's first range sensor's returns in W (metres) and its origin there: a lidar's
// points (lidar_in_world), or every pixel of a pinhole range image with a return,
// back-projected along its ray. Throws InputError(scene.path, ...) for a scene without
// a range sensor or without its data.
LidarInWorld range_points_in_world(const Scene& scene, const SceneData& data);

// A library named by `spec`: a model library file (.yaml, scene.h load_model_library), a
// folder (every model file in it, by extension: meshes and BRL-CAD .asc, sorted by name;
// default import options, so +y up unless the files say otherwise), or a comma-separated
// list of model files and builtin:NAME entries. Names are unique (a file's stem, with
// -2, -3 ... added for repeats). Throws InputError(spec, ...) for an empty or unreadable
// library.
std::vector<ModelEntry> model_library_entries(const std::string& spec);

// Loads each entry's model (built-in or from its absolute path). Throws
// InputError(spec, "models[i].source", ...) naming the entry that failed.
std::vector<Model> load_library_models(const std::vector<ModelEntry>& entries, const std::string& spec);

// Recognition on the scene's range data with `library` (entries and their loaded models,
// in the same order). options.detect.angular_spacing_rad 0 takes the range sensor's own
// pixel spacing (footprint_m at 1 m). use_cameras: every colour camera with an image
// confirms the candidates (RecognizeOptions::max_camera_term).
Recognition recognize_scene(const Scene& scene, const SceneData& data, const std::vector<ModelEntry>& entries,
                            const std::vector<Model>& models, const RecognizeOptions& options = {}, bool use_cameras = false);

}  // namespace mv
