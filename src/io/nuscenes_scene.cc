#include "io/nuscenes_scene.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <filesystem>
#include <numbers>
#include <map>
#include <set>

#include "geometry/error.h"
#include "geometry/file_io.h"
#include "io/box_models.h"
#include "io/frames.h"
#include "sensor/image.h"
#include "sensor/point_cloud_io.h"

namespace mv {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

struct Reader {
  std::string file;
  const json& at(const json& j, const std::string& key, const std::string& where) const {
    if (!j.is_object() || !j.contains(key)) throw InputError(file, where.empty() ? key : where + "." + key, "missing");
    return j.at(key);
  }
  double number(const json& j, const std::string& where) const {
    if (!j.is_number()) throw InputError(file, where, "expected a number");
    const double v = j.get<double>();
    if (!std::isfinite(v)) throw InputError(file, where, "must be finite");
    return v;
  }
  std::string string(const json& j, const std::string& where) const {
    if (!j.is_string() || j.get<std::string>().empty()) throw InputError(file, where, "expected a file name");
    const std::string s = j.get<std::string>();
    if (s.find('/') != std::string::npos || s.find('\\') != std::string::npos || s == "." || s == "..")
      throw InputError(file, where, "expected a file name in the info file's folder, got '" + s + "'");
    return s;
  }
  Eigen::MatrixXd matrix(const json& j, int rows, int cols, const std::string& where) const {
    if (!j.is_array() || static_cast<int>(j.size()) != rows)
      throw InputError(file, where, "expected " + std::to_string(rows) + " rows of " + std::to_string(cols));
    Eigen::MatrixXd m(rows, cols);
    for (int r = 0; r < rows; ++r) {
      const json& row = j[static_cast<std::size_t>(r)];
      if (!row.is_array() || static_cast<int>(row.size()) != cols)
        throw InputError(file, where, "expected " + std::to_string(rows) + " rows of " + std::to_string(cols));
      for (int c = 0; c < cols; ++c) m(r, c) = number(row[static_cast<std::size_t>(c)], where);
    }
    return m;
  }
  // A 4x4 rigid transform (last row 0 0 0 1, an orthonormal rotation to 1e-4).
  Rigid3 rigid(const json& j, const std::string& where) const {
    const Eigen::MatrixXd m = matrix(j, 4, 4, where);
    const Eigen::Matrix3d r = m.topLeftCorner<3, 3>();
    if ((m.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9)
      throw InputError(file, where, "is not a rigid transform (its last row must be 0 0 0 1)");
    return checked_rigid(r, m.topRightCorner<3, 1>(), 1e-4, file, where);
  }
};

// Python's json module writes NaN, Infinity and -Infinity for non-finite floats (an
// info file's unknown velocities): outside strings they become null, which the fields
// read here refuse where a number is needed.
std::string python_json_to_json(std::string text) {
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (text.compare(i, 3, "NaN") == 0) {
      text.replace(i, 3, "null");
    } else if (text.compare(i, 9, "-Infinity") == 0) {
      text.replace(i, 9, "null");
    } else if (text.compare(i, 8, "Infinity") == 0) {
      text.replace(i, 8, "null");
    }
  }
  return text;
}

json read_json(const std::string& path) {
  const std::string text = python_json_to_json(read_file(path, 64 << 20));
  try {
    return json::parse(text, nullptr, true, false);
  } catch (const json::exception& e) {
    throw InputError(path, std::string("not JSON: ") + e.what());
  }
}

bool is_vehicle(const std::string& label) {
  static const std::set<std::string> k = {"car", "truck", "bus", "trailer", "construction_vehicle"};
  return k.count(label) > 0;
}

// The info file's boxes, checked.
std::vector<NuScenesBox> boxes_of(const json& info, const Reader& rd) {
  std::map<int, std::string> names;  // category index -> name
  if (info.contains("metainfo") && info["metainfo"].contains("categories") && info["metainfo"]["categories"].is_object())
    for (const auto& [name, index] : info["metainfo"]["categories"].items())
      if (index.is_number_integer()) names[index.get<int>()] = name;
  std::vector<NuScenesBox> out;
  const json& instances = rd.at(info, "instances", "");
  if (!instances.is_array()) throw InputError(rd.file, "instances", "expected a list");
  for (std::size_t i = 0; i < instances.size(); ++i) {
    const std::string where = "instances[" + std::to_string(i) + "]";
    const json& inst = instances[i];
    const Eigen::MatrixXd b = rd.matrix(json::array({rd.at(inst, "bbox_3d", where)}), 1, 7, where + ".bbox_3d");
    NuScenesBox box;
    box.centre = Eigen::Vector3d(b(0, 0), b(0, 1), b(0, 2));
    box.length = b(0, 3), box.width = b(0, 4), box.height = b(0, 5), box.yaw = b(0, 6);
    if (!(box.length > 0 && box.width > 0 && box.height > 0 && box.length < 100 && box.width < 100 && box.height < 100))
      throw InputError(rd.file, where + ".bbox_3d", "the box's length, width and height must be in (0, 100) m");
    if (box.centre.cwiseAbs().maxCoeff() > kMaxPoseTranslationM)
      throw InputError(rd.file, where + ".bbox_3d", "the box is beyond the 10 km limit");
    const json& label = rd.at(inst, "bbox_label_3d", where);
    if (!label.is_number_integer()) throw InputError(rd.file, where + ".bbox_label_3d", "expected a category index");
    const auto name = names.find(label.get<int>());
    box.label = name == names.end() ? "category_" + std::to_string(label.get<int>()) : name->second;
    if (inst.contains("num_lidar_pts") && inst["num_lidar_pts"].is_number())
      box.lidar_points = static_cast<int>(std::clamp(inst["num_lidar_pts"].get<double>(), -1.0, 1e9));
    out.push_back(box);
  }
  return out;
}

Rigid3 lidar_from_box(const NuScenesBox& b) {
  const double c = std::cos(b.yaw), s = std::sin(b.yaw);
  Eigen::Matrix3d r;  // the model's axes in the lidar frame
  r.col(0) = Eigen::Vector3d(c, s, 0);   // nose: the length
  r.col(1) = Eigen::Vector3d(0, 0, 1);   // up
  r.col(2) = Eigen::Vector3d(s, -c, 0);  // right = nose x up
  return Rigid3(r, b.centre);
}

}  // namespace

bool NuScenesBox::contains(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d d = lidar_from_box(*this).inverse() * p;
  return std::abs(d.x()) <= length / 2 && std::abs(d.z()) <= width / 2 && std::abs(d.y()) <= height / 2;
}

std::vector<NuScenesBox> nuscenes_boxes(const std::string& info_json) {
  return boxes_of(read_json(info_json), Reader{info_json});
}

Scene import_nuscenes_sample(const std::string& info_json, const std::string& scene_path, NuScenesImportReport* report,
                             const std::vector<ModelEntry>* library) {
  NuScenesImportReport local;
  NuScenesImportReport& r = report ? *report : local;
  r = {};
  const json info = read_json(info_json);
  const Reader rd{info_json};
  const fs::path dir = fs::path(info_json).parent_path();
  const auto data_path = [&](const json& j, const std::string& where) {
    const std::string p = (dir / rd.string(j, where)).string();
    require_readable_file(p);
    return fs::absolute(p).lexically_normal().string();
  };
  std::vector<std::string> inputs = {info_json};

  const json& lidar_json = rd.at(info, "lidar_points", "");
  const std::string sweep = data_path(rd.at(lidar_json, "lidar_path", "lidar_points"), "lidar_points.lidar_path");
  inputs.push_back(sweep);
  const Rigid3 ego_from_lidar = rd.rigid(rd.at(lidar_json, "lidar2ego", "lidar_points"), "lidar_points.lidar2ego");
  r.points = read_point_cloud(sweep, CloudFormat::nuscenes_bin).size();

  Scene scene;
  scene.path = scene_path;
  scene.rig_mode = RigMode::full;
  scene.platform_from_world = (world_from_forward_left_up() * ego_from_lidar).inverse();
  const json& images = rd.at(info, "images", "");
  if (!images.is_object()) throw InputError(info_json, "images", "expected a mapping of cameras");
  // nuScenes' own order, front row then back row, as the mosaic lays them out.
  const std::vector<std::string> order = {"CAM_FRONT_LEFT", "CAM_FRONT", "CAM_FRONT_RIGHT",
                                          "CAM_BACK_LEFT",  "CAM_BACK",  "CAM_BACK_RIGHT"};
  std::vector<std::string> cameras;
  for (const std::string& c : order)
    if (images.contains(c)) cameras.push_back(c);
  for (const auto& [name, cam] : images.items())
    if (std::find(cameras.begin(), cameras.end(), name) == cameras.end()) cameras.push_back(name);
  for (const std::string& name : cameras) {
    const std::string where = "images." + name;
    const json& cam = images.at(name);
    SensorEntry e;
    e.sensor.name = name;
    e.sensor.kind = SensorKind::color;
    e.data_file = data_path(rd.at(cam, "img_path", where), where + ".img_path");
    inputs.push_back(e.data_file);
    const Eigen::MatrixXd k = rd.matrix(rd.at(cam, "cam2img", where), 3, 3, where + ".cam2img");
    const cv::Mat image = read_image_file(e.data_file);
    Pinhole p;
    p.su = k(0, 0), p.sv = k(1, 1), p.tu = k(0, 2), p.tv = k(1, 2);
    p.width = image.cols, p.height = image.rows;
    if (std::abs(k(0, 1)) > 1e-9 || k.row(2).cwiseAbs().sum() - 1 > 1e-9 || std::abs(k(2, 2) - 1) > 1e-9)
      throw InputError(info_json, where + ".cam2img", "is not a pinhole matrix (no skew, last row 0 0 1)");
    validate(p, info_json, where + ".cam2img");
    e.sensor.model = p;
    // The static calibration chained: camera_from_lidar = (cam2ego)^-1 lidar2ego. (The
    // info file's lidar2cam also carries the ego motion between the sweep and this
    // exposure, up to 0.33 m in the shared sample: not the rig's.)
    e.sensor.sensor_from_platform = rd.rigid(rd.at(cam, "cam2ego", where), where + ".cam2ego").inverse() * ego_from_lidar;
    scene.sensors.push_back(std::move(e));
  }
  r.cameras = scene.sensors.size();
  SensorEntry lidar;
  lidar.sensor.name = "LIDAR_TOP";
  lidar.sensor.kind = SensorKind::range;
  // The HDL-32E: 32 beams +10.67 to -30.67 deg; LIDAR_TOP's +y is forward, so the sweep
  // starts behind (azimuth -90 deg) and forward is the middle column.
  SpinningLidar hdl32 = SpinningLidar::full_turn(SpinningLidar::even_beams(32, 10.67, -30.67), 1084, 100);
  hdl32.azimuth_start_rad = -std::numbers::pi / 2;
  lidar.sensor.model = hdl32;
  lidar.data_file = sweep;
  scene.sensors.push_back(lidar);
  require_not_an_input(scene_path, inputs);

  GroundTruth truth;
  truth.platform_from_world = scene.platform_from_world;
  const Rigid3 world_from_lidar = world_from_forward_left_up() * ego_from_lidar;
  for (const NuScenesBox& b : boxes_of(info, rd)) {
    if (!is_vehicle(b.label)) {
      ++r.skipped_boxes;
      continue;
    }
    const std::string name = std::to_string(r.vehicles) + "_" + b.label;
    VehicleModel m = vehicle_model(name, b.label, b.length, b.height, b.width, world_from_lidar * lidar_from_box(b), library,
                                   fs::path(scene_path).parent_path().string(), inputs);
    if (!m.box_file.empty()) r.box_files.push_back(m.box_file);
    truth.world_from_model.push_back(m.entry.world_from_model);
    scene.models.push_back(std::move(m.entry));
    ++r.vehicles;
  }
  scene.truth = truth;
  save_scene(scene, scene_path);
  return scene;
}

}  // namespace mv
