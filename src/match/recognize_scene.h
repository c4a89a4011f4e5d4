// match/recognize_scene.h
// Recognition (match/recognize.h) on a scene: its range sensor's returns brought into
// the world frame W (a lidar's sweep, or the paper's LADAR image back-projected, eq 16's
// D(u, v, D)), and a library of models named on the command line.
#pragma once

#include <string>
#include <vector>

#include "match/lidar_scene_fit.h"
#include "match/recognize.h"
#include "match/recognize_frame.h"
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
                            const std::vector<Model>& models, const RecognizeOptions& options = {}, bool use_cameras = false,
                            const RecognitionMonitor& monitor = {});

// Whether the scene's first range sensor is a pinhole LADAR image (the paper's rig)
// rather than a lidar sweep.
bool has_ladar_image(const Scene& scene);

// What `modelview recognize` and the viewer ask of a recognition on a scene; the rest
// follows from its range sensor (recognize_options_for).
struct SceneRecognitionOptions {
  int top_k = RecognizeOptions{}.top_k;    // hypotheses kept per candidate
  int refine = RecognizeOptions{}.refine;  // models per candidate fitted fully
  int threads = 0;                         // 0: all cores
  double max_range_m = 0;     // 0: the sensor's (a lidar's LidarDetectOptions default, a LADAR's 1000 m)
  double range_noise_m = -1;  // < 0: the sensor's (a LADAR image the paper's 1 ft, a lidar the defaults)
  bool cameras = false;       // confirm the candidates with the colour cameras (lidar scenes)
  int coregister = FrameRecognitionOptions{}.coregister;  // a LADAR scene: hypotheses coregistered (0: range only)
  void validate() const;      // InputError("<recognize>", key, ...)
};

// The recognition options for `scene`'s range sensor: its noise's (recognize_options_for_range_noise),
// the detection range, and `o`'s counts. Throws InputError for invalid `o`.
RecognizeOptions recognize_options_for(const Scene& scene, const SceneRecognitionOptions& o);

// Recognition on a scene as `modelview recognize` runs it: on the paper's rig (a LADAR
// image) with o.coregister > 0, the range candidates' best hypotheses coregistered with
// every sensor and ranked by the match's error (recognize_frame, ranked_by_coregistration);
// otherwise range only (recognize_scene). `models` are `entries`' loaded models.
Recognition recognize_in_scene(const Scene& scene, const SceneData& data, const std::vector<ModelEntry>& entries,
                               const std::vector<Model>& models, const SceneRecognitionOptions& o,
                               const RecognitionMonitor& monitor = {});

// The scene with its models replaced by one hypothesis of each candidate: choice[k] is
// the rank (0 = best) shown at candidate k, or -1 for none. An empty `choice` shows each
// candidate's best hypothesis unless the candidate is "no match". The model k shows is
// named <model>-<k>; the scene's truth and match record are dropped (they were of other
// models). `shown` (optional) receives, per model of the result, what it shows.
struct ShownHypothesis {
  std::size_t candidate = 0, rank = 0, model = 0;  // model: its library index
};
Scene scene_with_hypotheses(Scene scene, const std::vector<ModelEntry>& entries, const Recognition& recognition,
                            const std::vector<int>& choice = {}, std::vector<ShownHypothesis>* shown = nullptr);

}  // namespace mv
