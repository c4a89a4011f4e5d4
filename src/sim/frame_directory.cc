#include "sim/frame_directory.h"

#include <fcntl.h>
#include <stdio.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <future>
#include <iomanip>
#include <regex>
#include <sstream>
#include <nlohmann/json.hpp>
#include <initializer_list>
#include <string_view>

#include "geometry/error.h"
#include "geometry/file_io.h"
#include "sensor/image.h"
#include "sensor/range_image.h"

namespace mv {
namespace fs = std::filesystem;

namespace {

// Concatenation by appending: GCC 12 warns falsely (-Wrestrict) on "literal" + string chains.
std::string cat(std::initializer_list<std::string_view> parts) {
  std::string out;
  for (const auto p : parts) out.append(p);
  return out;
}

constexpr const char* kSceneFile = "scene.yaml";
constexpr const char* kTruthFile = "truth.json";

std::string data_file(const RigSensor& s) { return cat({s.name, ".png"}); }
std::string mask_file(const RigSensor& s) { return cat({"truth_mask_", s.name, ".png"}); }
std::string range_truth_file(const RigSensor& s) { return cat({"truth_range_", s.name, ".png"}); }

// A file name a frame directory may hold, whatever its sensors are called.
bool is_frame_file_name(const std::string& name) {
  auto ends_png = [&](const std::string& prefix) {
    return name.size() > prefix.size() + 4 && name.rfind(prefix, 0) == 0 && name.substr(name.size() - 4) == ".png";
  };
  if (name == kSceneFile || name == kTruthFile) return true;
  if (ends_png("truth_mask_") || ends_png("truth_range_")) return true;
  return name == "color.png" || name == "flir.png" || name == "ladar.png";
}

nlohmann::json to_json(const Rigid3& t) {
  const Eigen::Vector3d hpr = heading_pitch_roll_from_rotation(t.rotation);
  return {{"rotation_wxyz", {t.rotation.w(), t.rotation.x(), t.rotation.y(), t.rotation.z()}},
          {"translation_m", {t.translation.x(), t.translation.y(), t.translation.z()}},
          {"heading_pitch_roll_deg", {hpr.x() * 180 / M_PI, hpr.y() * 180 / M_PI, hpr.z() * 180 / M_PI}}};
}

nlohmann::json to_json(const RangeUnits& u) {
  return {{"encoding", u.encoding == RangeUnits::Encoding::raw_counts ? "raw_counts" : "millimetres"},
          {"max_range_m", u.max_range_m},
          {"max_raw", u.max_raw}};
}

std::string model_source(const SimVehicle& v) {
  if (v.model_path.empty()) return cat({"builtin:", v.builtin});
  return fs::absolute(v.model_path).lexically_normal().string();
}

}  // namespace

Scene frame_scene(const SimFrame& frame, const std::string& scene_path) {
  Scene scene;
  scene.path = scene_path;
  scene.rig_mode = frame.rig.mode();
  scene.platform_from_world = frame.rig.platform_from_world();
  for (const auto& s : frame.rig.sensors()) {
    SensorEntry e;
    e.sensor = s;
    e.data_file = data_file(s);
    if (s.kind == SensorKind::range) e.range_units = ladar_units();
    scene.sensors.push_back(e);
  }
  GroundTruth truth;
  truth.platform_from_world = frame.rig.platform_from_world();
  for (const auto& s : frame.rig.sensors()) truth.sensor_from_platform[s.name] = s.sensor_from_platform;
  for (std::size_t i = 0; i < frame.world_from_model.size(); ++i) {
    ModelEntry m;
    const SimVehicle& v = frame.options.vehicles.at(i);
    m.name = v.model_path.empty() ? v.builtin : fs::path(v.model_path).stem().string();
    if (i > 0) m.name = cat({m.name, "_", std::to_string(i)});
    m.source = model_source(v);
    m.import = v.import;
    m.import.recentre = true;  // the simulator stands each mesh by its bounding box centre (sim/options.cc)
    m.world_from_model = frame.world_from_model[i];
    scene.models.push_back(m);
    truth.world_from_model.push_back(frame.world_from_model[i]);
  }
  scene.truth = truth;
  return scene;
}

std::vector<std::string> frame_file_names(const SimFrame& frame) {
  std::vector<std::string> names;
  for (const auto& s : frame.rig.sensors()) {
    names.push_back(data_file(s));
    names.push_back(mask_file(s));
    if (s.kind == SensorKind::range) names.push_back(range_truth_file(s));
  }
  names.push_back(kTruthFile);
  names.push_back(kSceneFile);
  return names;
}

namespace {
// Writes every file of `frame` into the (new, empty) folder `root`.
void write_frame_files(const SimFrame& frame, const fs::path& root);
}  // namespace

void write_frame_directory(const SimFrame& frame, const std::string& dir) {
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw InputError(dir, "", "exists and is not a directory; refusing to overwrite it");
    std::vector<std::string> others;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      const std::string name = entry.path().filename().string();
      if ((!entry.is_regular_file() || !is_frame_file_name(name)) && !is_temporary_name(name)) others.push_back(name);
    }
    if (ec) throw InputError(dir, "", cat({"cannot list the directory: ", ec.message()}));
    if (!others.empty())
      throw InputError(dir, "",
                       cat({"exists and holds other files (", others.front(),
                            others.size() > 1 ? cat({" and ", std::to_string(others.size() - 1), " more"}) : "",
                            "); refusing to overwrite: choose an empty or new directory"}));
  }
  const fs::path target = fs::absolute(dir).lexically_normal();
  const fs::path final_dir = target.filename().empty() ? target.parent_path() : target;  // "out/frame/" -> "out/frame"
  if (final_dir.has_parent_path()) {
    fs::create_directories(final_dir.parent_path(), ec);
    if (ec) throw InputError(dir, "", cat({"cannot create the parent directory: ", ec.message()}));
  }
  remove_stale_temporaries(final_dir.string());
  const fs::path root(temporary_name(final_dir.string()));
  fs::remove_all(root, ec);
  fs::create_directory(root, ec);
  if (ec) throw InputError(dir, "", cat({"cannot create the directory: ", ec.message()}));
  try {
    write_frame_files(frame, root);
  } catch (...) {
    fs::remove_all(root, ec);
    throw;
  }
  // One rename puts the whole frame in place: an exchange with the old frame, or a
  // plain rename when there was none.
  const bool replacing = fs::exists(final_dir, ec);
  const int moved = replacing ? ::renameat2(AT_FDCWD, root.c_str(), AT_FDCWD, final_dir.c_str(), RENAME_EXCHANGE)
                              : ::rename(root.c_str(), final_dir.c_str());
  if (moved != 0) {
    const std::string why = std::strerror(errno);
    fs::remove_all(root, ec);
    throw InputError(dir, "", cat({"cannot move the new frame into place: ", why}));
  }
  if (replacing) fs::remove_all(root, ec);  // now the old frame
}

namespace {

void write_frame_files(const SimFrame& frame, const fs::path& root) {
  auto path = [&](const std::string& name) { return (root / name).string(); };

  nlohmann::json sensors = nlohmann::json::array();
  for (std::size_t i = 0; i < frame.rig.sensors().size(); ++i) {
    const RigSensor& s = frame.rig.sensor(i);
    const cv::Mat* mask = i == frame.color_sensor     ? &frame.color.mask
                          : i == frame.thermal_sensor ? &frame.thermal.mask
                          : i == frame.range_sensor   ? &frame.range.mask
                                                      : nullptr;
    if (i == frame.color_sensor) save_image(path(data_file(s)), frame.color.rgb);
    if (i == frame.thermal_sensor) save_image(path(data_file(s)), frame.thermal.image);
    if (i == frame.range_sensor) {
      save_image(path(data_file(s)), frame.range.raw);  // already the raw counts the scene's range_units decode
      save_range_image(path(range_truth_file(s)), frame.range.truth, truth_range_units());
    }
    if (mask) save_image(path(mask_file(s)), *mask);
    nlohmann::json js = {{"name", s.name},
                         {"data", data_file(s)},
                         {"mask", mask ? mask_file(s) : ""},
                         {"xy_offset_m", {frame.rig.xy_offset(i).x(), frame.rig.xy_offset(i).y()}},
                         {"sensor_from_world", to_json(frame.rig.sensor_from_world(i))}};
    if (i == frame.range_sensor) {
      js["units"] = to_json(ladar_units());
      js["true_range"] = range_truth_file(s);
      js["true_range_units"] = to_json(truth_range_units());
    }
    if (i == frame.thermal_sensor) {
      js["bits"] = frame.options.thermal_bits;
      js["gain_low_k"] = frame.thermal.gain_low_k;
      js["gain_high_k"] = frame.thermal.gain_high_k;
    }
    sensors.push_back(js);
  }
  nlohmann::json models = nlohmann::json::array();
  for (std::size_t i = 0; i < frame.world_from_model.size(); ++i)
    models.push_back({{"object_id", i + 1},
                      {"name", frame.model_names.at(i)},
                      {"source", model_source(frame.options.vehicles.at(i))},
                      {"size_m", {frame.model_size[i].x(), frame.model_size[i].y(), frame.model_size[i].z()}},
                      {"world_from_model", to_json(frame.world_from_model[i])}});
  const SimOptions& o = frame.options;
  const nlohmann::json truth = {
      {"generator", "ModelView sim"},
      {"seed", o.seed},
      {"range_m", o.range_m},
      {"heading_deg", o.heading_rad * 180 / M_PI},
      {"bearing_deg", o.bearing_rad * 180 / M_PI},
      {"time_hours", o.time_hours},
      {"day_of_year", o.day_of_year},
      {"latitude_deg", o.latitude_rad * 180 / M_PI},
      {"mast_height_m", o.mast_height_m},
      {"depression_deg", frame.depression_rad * 180 / M_PI},
      {"air_temperature_k", frame.air_temperature_k},
      {"sun", {{"elevation_deg", frame.sun.elevation_rad * 180 / M_PI},
               {"azimuth_deg", frame.sun.azimuth_rad * 180 / M_PI},
               {"direction_in_world", {frame.sun_in_world.x(), frame.sun_in_world.y(), frame.sun_in_world.z()}}}},
      {"site_from_world", to_json(frame.site_from_world)},
      {"site_frame", "+x east, +y up, +z south (metres)"},
      {"platform_from_world", to_json(frame.rig.platform_from_world())},
      {"object_ids", "0 background (terrain, clutter, sky); i + 1 = models[i]"},
      {"sensors", sensors},
      {"models", models}};
  write_file_atomically(path(kTruthFile), truth.dump(2) + "\n");
  save_scene(frame_scene(frame, path(kSceneFile)), path(kSceneFile));
}

// A dataset root may be new, empty, or a previous dataset (only frame-NNNN folders).
void check_dataset_root(const fs::path& root) {
  std::error_code ec;
  if (!fs::exists(root, ec)) return;
  if (!fs::is_directory(root, ec)) throw InputError(root.string(), "exists and is not a directory");
  static const std::regex frame_dir(R"(^frame-\d{4,}$)");
  for (const auto& entry : fs::directory_iterator(root)) {
    const std::string name = entry.path().filename().string();
    if (is_temporary_name(name)) continue;  // a killed run's; removed when its frame is written
    if (!entry.is_directory() || !std::regex_match(name, frame_dir))
      throw InputError(root.string(), "exists and holds other files (" + name + "); choose a new or empty folder");
  }
}
}  // namespace

std::string dataset_frame_name(int index) {
  std::ostringstream s;
  s << "frame-" << std::setw(4) << std::setfill('0') << index;
  return s.str();
}

void write_simulated_dataset(const SimOptions& base, int count, const std::string& root_path,
                             const std::function<void(int)>& on_frame) {
  if (count < 1) throw InputError(root_path, "count", "must be at least 1 (got " + std::to_string(count) + ")");
  const fs::path root(root_path);
  check_dataset_root(root);
  fs::create_directories(root);
  std::future<void> writing;
  for (int i = 0; i < count; ++i) {
    const SimOptions o = dataset_frame_options(base, i);
    SimFrame frame = simulate_frame(o, root_path);
    if (writing.valid()) writing.get();  // the previous frame is on disk (or its error is thrown here)
    writing = std::async(std::launch::async, [f = std::move(frame), dir = (root / dataset_frame_name(i)).string()] {
      write_frame_directory(f, dir);
    });
    if (on_frame) on_frame(i);
  }
  writing.get();
}

}  // namespace mv
