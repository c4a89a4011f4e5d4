// scene/scene.h
// The scene file (YAML, docs/scene-format.md): which sensors a rig has, their
// intrinsics and mountings, the data file each sensor recorded, the CAD models and
// their poses in the world (= model) frame W, and optional ground truth.
//
// Frames and units follow sensor/rig.h and geometry/rigid3.h:
//   x_in_platform = platform_from_world * x_in_world           (metres)
//   x_in_sensor   = sensor_from_platform * x_in_platform
//   x_in_world    = world_from_model * x_in_model               (one per model)
// Angles in the file are degrees (heading_pitch_roll_deg); inside, radians.
//
// Every problem in a scene file throws mv::InputError(file, key, problem), where key
// is the YAML key path ("sensors[1].intrinsics.su") and problem says what is wrong
// and, where it helps, the line ("expected a number, got a sequence (line 14)").
#pragma once

#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <opencv2/core/mat.hpp>

#include "geometry/rigid3.h"
#include "model/import.h"
#include "model/model.h"
#include "sensor/point_cloud.h"
#include "sensor/range_image.h"
#include "sensor/rig.h"

namespace mv {

// The scene format version this program writes (`modelview_scene: 2`); it reads 1 and 2.
// Version 2: a mesh's model frame is the file's own unless `origin: bbox_centre`;
// version 1 files (every mesh moved to its bounding box centre) are read as they meant.
inline constexpr int kSceneFormatVersion = 2;

struct SensorEntry {
  RigSensor sensor;       // name, kind, model (a pinhole's pixels, a lidar's beams), sensor_from_platform (metres)
  std::string data_file;  // as written: relative to the scene file's folder, or absolute; empty = no data
  RangeUnits range_units; // how the data file's pixels convert to metres; range sensors only
};

struct ModelEntry {
  std::string name;    // unique within the scene
  std::string source;  // "builtin:<name>" (model/builtin.h) or a mesh path relative to the scene's folder
  ImportOptions import;  // axes and units of the source file; ignored for built-in models
  Rigid3 world_from_model;  // where the model stands in the world frame W (metres)
};

// The true poses, when the scene was simulated or surveyed; used to score recognition.
struct GroundTruth {
  Rigid3 platform_from_world;
  std::map<std::string, Rigid3> sensor_from_platform;  // by sensor name; may omit sensors
  std::vector<Rigid3> world_from_model;                // per model, in `models` order; may be empty
};

// What `modelview match` found, written into its result scene (`match:`) for people,
// scripts and the viewer. Informational: nothing else in a scene depends on it.
struct MatchRecord {
  std::string model;                      // the matched model's name (a models[] entry)
  std::string verdict;                    // "matched", "ambiguous" or "no match" (match/confidence.h)
  std::string reason;                     // one line for people
  std::vector<std::string> ambiguous_in;  // the parameters the verdict doubts
  // 1-sigma per free parameter (match/hypothesis.h names: dx .. ladar_dy) in the
  // success rule's units: metres, degrees, pixels at the object's depth. Parameters
  // along which the error is flat (an infinite sigma) are left out; their group
  // (position, heading, tilt, flir_offset, ladar_offset) is in ambiguous_in.
  std::map<std::string, double> sigma;
  std::map<std::string, double> terms;    // "total", "range", "color", "flir" at the result, [0, 1]
  std::map<std::string, double> errors;   // against the scene's truth when it has one: position_m, heading_deg, tilt_deg, flir_px, ladar_px
};

struct Scene {
  std::string path;  // the file it came from ("" when built in); relative data paths resolve against its folder
  RigMode rig_mode = RigMode::constrained;
  Rigid3 platform_from_world;  // R_W, T_W of eq 4 (metres)
  std::vector<SensorEntry> sensors;
  std::vector<ModelEntry> models;
  std::optional<GroundTruth> truth;
  std::optional<MatchRecord> match;  // written by `modelview match`

  // The rig of these sensors at platform_from_world. Throws InputError(path, "sensors[i]...", ...)
  // when a sensor is invalid for the rig (duplicate name, constrained-mode mounting that is
  // not a pure XY translation, bad intrinsics).
  Rig rig() const;
  // The inverse of rig(): `rig`'s platform_from_world and each sensor's mounting and model
  // written back (a refined or edited rig into the scene it came from). Throws
  // InputError(path, "sensors", ...) unless `rig` has this scene's sensors, by name, in order.
  void set_rig(const Rig& rig);
  // `relative` unchanged when empty or absolute; otherwise joined to the folder of `path`
  // (the working directory when `path` is empty).
  std::string resolve(const std::string& relative) const;
  // Index of the sensor called `name`, if any.
  std::optional<std::size_t> find_sensor(std::string_view name) const;
  // Every file this scene reads: the scene file itself (when it has one), each data
  // file and each model file, resolved. Outputs must not be any of these
  // (geometry/file_io.h require_output_distinct).
  std::vector<std::string> input_files() const;
};

// Reads and strictly validates a scene file: unknown keys, wrong types, missing keys,
// non-finite numbers, non-positive scale factors and sizes, bad enum values, duplicate
// names, a bad rig, and data and model files that do not exist. Throws
// InputError(path, key, problem). Does not read the data files (load_scene_data does).
Scene load_scene(const std::string& path);

// A model library file (docs/scene-format.md, "Model libraries"): `modelview_models: 1`
// and `models:`, each entry as a scene's model (name, source, axes, units, origin),
// sources relative to the library's folder. Returns the entries with mesh sources made
// absolute. Throws InputError(path, key, ...) as load_scene does.
std::vector<ModelEntry> load_model_library(const std::string& path);

// The same validation on YAML text, except that files are not looked at.
// `path_for_messages` becomes Scene::path (so relative paths resolve against its folder)
// and the file named in every error.
Scene parse_scene(const std::string& yaml_text, const std::string& path_for_messages);

// The scene as YAML in the format parse_scene reads. Numbers are written in their
// shortest exact form, so parse_scene(to_yaml(s)) == s in every field (rotations
// are written as quaternions; a comment beside each gives heading/pitch/roll in degrees).
std::string to_yaml(const Scene& scene);

// Writes to_yaml(scene) atomically. When `path` is in another folder than scene.path,
// relative data and model paths are rewritten relative to the new folder, so they
// still name the same files. Throws InputError(path, ...) when the file cannot be written.
void save_scene(const Scene& scene, const std::string& path);

// The built-in default: fort_carson_rig() (color, flir, ladar; paper Table 1), the
// built-in APC at 100 m range, heading 30°, 5° depression; no data files, no truth.
Scene default_scene();

// Named built-in scenes: "fort-carson" (== default_scene()). Throws
// InputError("<preset>", "unknown preset '...'; known: ...") otherwise.
Scene preset_scene(std::string_view name);
std::vector<std::string> preset_scene_names();

// A scene's models and sensor data, in memory.
struct SceneData {
  std::vector<Model> models;                  // in Scene::models order, model frame (metres)
  std::map<std::string, cv::Mat> images;      // color and thermal data, by sensor name
  std::map<std::string, RangeImage> ranges;   // range data (metres), by sensor name
  std::map<std::string, PointCloud> clouds;   // lidar sweeps (metres, the lidar's frame), by sensor name
};

// Loads every model (built-in or imported with its ImportOptions) and every sensor's
// data file, checking each image's size against the sensor's intrinsics. Throws
// InputError(scene.path, "models[i].source" / "sensors[i].data", <the underlying error>).
SceneData load_scene_data(const Scene& scene);

}  // namespace mv
