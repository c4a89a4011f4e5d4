#include "match/recognize_scene.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <set>

#include "cad/brlcad_model.h"
#include "geometry/error.h"
#include "model/builtin.h"

namespace mv {

namespace fs = std::filesystem;

LidarInWorld range_points_in_world(const Scene& scene, const SceneData& data) {
  if (lidar_of(scene)) return lidar_in_world(scene, data);
  const std::string file = scene.path.empty() ? "<scene>" : scene.path;
  const Rig rig = scene.rig();
  for (std::size_t i = 0; i < rig.sensors().size(); ++i) {
    const RigSensor& s = rig.sensor(i);
    if (s.kind != SensorKind::range || !s.is_pinhole()) continue;
    const auto range = data.ranges.find(s.name);
    if (range == data.ranges.end()) throw InputError(file, "sensors", "the range sensor '" + s.name + "' has no data");
    const Rigid3 world_from_sensor = rig.sensor_from_world(i).inverse();
    LidarInWorld out;
    out.origin = world_from_sensor.translation;
    out.points = range_image_points(s.model, world_from_sensor, range->second);
    return out;
  }
  throw InputError(file, "sensors", "has no range sensor (a LADAR or a lidar) to recognise from");
}

namespace {

bool is_model_file(const fs::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return std::tolower(c); });
  static const std::set<std::string> known = {".obj", ".ply", ".stl", ".off", ".gltf", ".glb", ".asc", ".dae", ".fbx", ".3ds"};
  return known.contains(e);
}

// Each entry's name unique: a repeated name gets -2, -3, ...
void unique_names(std::vector<ModelEntry>& entries) {
  std::map<std::string, int> seen;
  for (ModelEntry& e : entries) {
    const int n = ++seen[e.name];
    if (n > 1) e.name += "-" + std::to_string(n);
  }
}

ModelEntry entry_for_file(const std::string& path) {
  ModelEntry e;
  e.name = fs::path(path).stem().string();
  e.source = fs::absolute(path).lexically_normal().string();
  e.import = import_defaults_for(path);
  return e;
}

}  // namespace

std::vector<ModelEntry> model_library_entries(const std::string& spec) {
  if (spec.empty()) throw InputError("<command line>", "--models", "names no library");
  std::vector<ModelEntry> out;
  std::error_code ec;
  if (spec.find(',') == std::string::npos && !spec.starts_with("builtin:")) {
    const fs::path p(spec);
    if (fs::is_directory(p, ec)) {
      std::vector<fs::path> files;
      for (const auto& f : fs::directory_iterator(p, ec))
        if (f.is_regular_file(ec) && is_model_file(f.path())) files.push_back(f.path());
      std::sort(files.begin(), files.end());
      for (const fs::path& f : files) out.push_back(entry_for_file(f.string()));
      if (out.empty()) throw InputError(spec, "models", "the folder holds no model file (.obj, .ply, .stl, .off, .gltf, .glb, .asc, ...)");
      unique_names(out);
      return out;
    }
    std::string ext = p.extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    if (ext == ".yaml" || ext == ".yml") return load_model_library(spec);
  }
  // A list: files and builtin:NAME.
  std::size_t at = 0;
  while (at <= spec.size()) {
    const std::size_t comma = std::min(spec.find(',', at), spec.size());
    const std::string item = spec.substr(at, comma - at);
    at = comma + 1;
    if (item.empty()) continue;
    if (item.starts_with("builtin:")) {
      const std::string name = item.substr(8);
      const auto names = builtin_model_names();
      if (std::find(names.begin(), names.end(), name) == names.end())
        throw InputError(spec, "models", "unknown built-in model '" + name + "'");
      ModelEntry e;
      e.name = name;
      e.source = item;
      out.push_back(e);
      continue;
    }
    if (!fs::is_regular_file(item, ec)) throw InputError(item, "models", "is not a model file (or a folder, or a .yaml library)");
    out.push_back(entry_for_file(item));
  }
  if (out.empty()) throw InputError(spec, "models", "names no model");
  unique_names(out);
  return out;
}

std::vector<Model> load_library_models(const std::vector<ModelEntry>& entries, const std::string& spec) {
  std::vector<Model> models;
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const ModelEntry& e = entries[i];
    try {
      Model m = e.source.starts_with("builtin:") ? builtin_model(std::string_view(e.source).substr(8)) : load_model_file(e.source, e.import);
      m.name = e.name;
      models.push_back(std::move(m));
    } catch (const InputError& err) {
      throw InputError(spec, "models[" + std::to_string(i) + "].source", err.what());
    }
  }
  return models;
}

Recognition recognize_scene(const Scene& scene, const SceneData& data, const std::vector<ModelEntry>& entries,
                            const std::vector<Model>& models, const RecognizeOptions& options, bool use_cameras,
                            const RecognitionMonitor& monitor) {
  options.validate();
  const LidarInWorld points = range_points_in_world(scene, data);
  // The detector's cluster reach from the range sensor's own pixel spacing, unless given.
  RecognizeOptions o = options;
  if (o.detect.angular_spacing_rad == 0) {
    const Rig rig = scene.rig();
    for (std::size_t i = 0; i < rig.sensors().size(); ++i)
      if (rig.sensor(i).kind == SensorKind::range) {
        o.detect.angular_spacing_rad = angular_spacing_of(rig.sensor(i).model);
        break;
      }
  }
  std::vector<LibraryModel> library;
  for (std::size_t i = 0; i < models.size() && i < entries.size(); ++i) library.push_back({entries[i].name, &models[i]});
  // The colour cameras with images, to confirm the candidates (RecognizeOptions::max_camera_term).
  std::vector<FitCamera> cameras;
  if (use_cameras) {
    const Rig rig = scene.rig();
    OpticalTermOptions optical;
    optical.gradient_upsample = 1;
    for (std::size_t i = 0; i < rig.sensors().size(); ++i) {
      const RigSensor& s = rig.sensor(i);
      const auto image = data.images.find(s.name);
      if (s.kind != SensorKind::color || !s.is_pinhole() || image == data.images.end()) continue;
      cameras.push_back({s.pinhole(), rig.sensor_from_world(i), make_gradient_image(image->second, optical)});
    }
  }
  return recognize_in_points(points.points, points.origin, library, o, cameras, monitor);
}

bool has_ladar_image(const Scene& scene) {
  for (const SensorEntry& s : scene.sensors)
    if (s.sensor.kind == SensorKind::range) return s.sensor.is_pinhole();
  return false;
}

void SceneRecognitionOptions::validate() const {
  const auto bad = [](const std::string& key, const std::string& problem) { throw InputError("<recognize>", key, problem); };
  if (top_k < 1) bad("top", "must be at least 1");
  if (refine < 1) bad("refine", "must be at least 1");
  if (threads < 0 || threads > 1024) bad("threads", "must be in [0, 1024] (0: all cores)");
  if (!(max_range_m == 0 || (max_range_m >= 1 && max_range_m <= 1000))) bad("max_range", "must be in [1, 1000] m (0: the sensor's)");
  if (!(range_noise_m < 0 || range_noise_m <= 5)) bad("range_noise", "must be at most 5 m (negative: the sensor's)");
  if (coregister < 0 || coregister > 100) bad("coregister", "must be in [0, 100]");
}

RecognizeOptions recognize_options_for(const Scene& scene, const SceneRecognitionOptions& so) {
  so.validate();
  const bool ladar = has_ladar_image(scene);
  RecognizeOptions o = recognize_options_for_range_noise(so.range_noise_m >= 0 ? so.range_noise_m : ladar ? kPaperLadarNoiseM : 0);
  o.top_k = so.top_k;
  o.refine = so.refine;
  o.threads = so.threads;
  o.detect.max_range_m = so.max_range_m > 0 ? so.max_range_m : ladar ? 1000 : LidarDetectOptions{}.max_range_m;
  o.validate();
  return o;
}

Recognition recognize_in_scene(const Scene& scene, const SceneData& data, const std::vector<ModelEntry>& entries,
                               const std::vector<Model>& models, const SceneRecognitionOptions& so, const RecognitionMonitor& monitor) {
  const RecognizeOptions options = recognize_options_for(scene, so);
  if (!has_ladar_image(scene) || so.coregister == 0) return recognize_scene(scene, data, entries, models, options, so.cameras, monitor);
  std::vector<LibraryModel> library;
  for (std::size_t i = 0; i < models.size() && i < entries.size(); ++i) library.push_back({entries[i].name, &models[i]});
  FrameRecognitionOptions fo;
  fo.recognize = options;
  fo.coregister = so.coregister;
  return ranked_by_coregistration(recognize_frame(match_inputs(scene, data), library, fo, monitor));
}

Scene scene_with_hypotheses(Scene scene, const std::vector<ModelEntry>& entries, const Recognition& r, const std::vector<int>& choice,
                            std::vector<ShownHypothesis>* shown) {
  scene.models.clear();
  scene.truth.reset();
  scene.match.reset();
  if (shown) shown->clear();
  for (std::size_t k = 0; k < r.candidates.size(); ++k) {
    const RecognizedCandidate& c = r.candidates[k];
    const int rank = choice.empty() ? (c.verdict == MatchVerdict::no_match ? -1 : 0) : k < choice.size() ? choice[k] : -1;
    if (rank < 0 || static_cast<std::size_t>(rank) >= c.ranked.size()) continue;
    const RecognitionHypothesis& h = c.ranked[static_cast<std::size_t>(rank)];
    if (h.model >= entries.size()) throw InputError("<recognize>", "models", "a hypothesis names a model the library does not hold");
    ModelEntry e = entries[h.model];
    e.name += "-" + std::to_string(k);
    e.world_from_model = h.world_from_model;
    scene.models.push_back(e);
    if (shown) shown->push_back({k, static_cast<std::size_t>(rank), h.model});
  }
  return scene;
}

}  // namespace mv
