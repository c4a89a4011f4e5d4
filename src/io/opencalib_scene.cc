#include "io/opencalib_scene.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <numbers>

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

json read_json(const std::string& path) {
  try {
    return json::parse(read_file(path, 1 << 20));
  } catch (const json::exception& e) {
    throw InputError(path, std::string("not JSON: ") + e.what());
  }
}

// The one top-level object's "param" (OpenCalib wraps each file in {"<name>": {...}}).
const json& param_of(const json& j, const std::string& path) {
  if (!j.is_object() || j.size() != 1 || !j.begin()->is_object() || !j.begin()->contains("param"))
    throw InputError(path, "param", "expected OpenCalib's {\"<name>\": {\"param\": ...}}");
  return j.begin()->at("param");
}

// An OpenCalib matrix: {"rows": r, "cols": c, "data": [[...], ...]}.
Eigen::MatrixXd matrix_of(const json& p, const char* key, int rows, int min_cols, int max_cols, const std::string& path) {
  const std::string where = std::string("param.") + key;
  if (!p.contains(key) || !p.at(key).contains("data") || !p.at(key).at("data").is_array())
    throw InputError(path, where, "missing (a matrix with data)");
  const json& data = p.at(key).at("data");
  if (static_cast<int>(data.size()) != rows) throw InputError(path, where, "expected " + std::to_string(rows) + " rows");
  const int cols = data[0].is_array() ? static_cast<int>(data[0].size()) : 0;
  if (cols < min_cols || cols > max_cols) throw InputError(path, where, "expected " + std::to_string(min_cols) + "-" + std::to_string(max_cols) + " columns");
  Eigen::MatrixXd m(rows, cols);
  for (int r = 0; r < rows; ++r) {
    const json& row = data[static_cast<std::size_t>(r)];
    if (!row.is_array() || static_cast<int>(row.size()) != cols) throw InputError(path, where, "rows of different lengths");
    for (int c = 0; c < cols; ++c) {
      if (!row[static_cast<std::size_t>(c)].is_number()) throw InputError(path, where, "expected numbers");
      m(r, c) = row[static_cast<std::size_t>(c)].get<double>();
      if (!std::isfinite(m(r, c))) throw InputError(path, where, "must be finite");
    }
  }
  return m;
}

}  // namespace

SpinningLidar estimated_lidar(const PointCloud& cloud) {
  const auto elevation = [](const Eigen::Vector3f& p) { return std::atan2(p.z(), std::hypot(p.x(), p.y())); };
  std::vector<double> beams;
  if (!cloud.ring.empty()) {
    std::map<int, std::vector<float>> by_ring;
    for (std::size_t i = 0; i < cloud.size(); ++i) by_ring[cloud.ring[i]].push_back(elevation(cloud.points[i]));
    std::vector<double> medians;
    for (auto& [ring, e] : by_ring) {
      std::nth_element(e.begin(), e.begin() + static_cast<std::ptrdiff_t>(e.size() / 2), e.end());
      medians.push_back(e[e.size() / 2]);
    }
    std::sort(medians.begin(), medians.end(), std::greater<>());
    const int rows = static_cast<int>(std::min<std::size_t>(medians.size(), 1024));
    beams = SpinningLidar::even_beams(rows, medians.front() * 180 / std::numbers::pi, medians[rows - 1] * 180 / std::numbers::pi);
  } else {
    std::vector<float> e;
    for (const Eigen::Vector3f& p : cloud.points) e.push_back(elevation(p));
    if (e.empty()) throw InputError("<cloud>", "no points to estimate the lidar's beams from");
    std::sort(e.begin(), e.end());
    const double hi = e[static_cast<std::size_t>(0.99 * (e.size() - 1))], lo = e[static_cast<std::size_t>(0.01 * (e.size() - 1))];
    beams = SpinningLidar::even_beams(64, hi * 180 / std::numbers::pi, lo * 180 / std::numbers::pi);
  }
  // Beams that collapse onto one elevation (a degenerate cloud) get a spread.
  for (std::size_t i = 1; i < beams.size(); ++i)
    if (!(beams[i] < beams[i - 1])) beams[i] = beams[i - 1] - 1e-4;
  SpinningLidar l = SpinningLidar::full_turn(beams, 2048, 200);
  return l;
}

UnorderedPoints estimated_points(const PointCloud& cloud) {
  if (cloud.points.empty()) throw InputError("<cloud>", "no points to estimate their resolution from");
  UnorderedPoints u;
  double far = 1;
  std::vector<Eigen::Vector3f> dirs;
  dirs.reserve(cloud.size());
  for (const Eigen::Vector3f& p : cloud.points) {
    const float r = p.norm();
    if (r > 1e-6f) dirs.push_back(p / r), far = std::max(far, static_cast<double>(r));
  }
  // Nearest neighbours by angle, on up to 400 points against up to 20000: enough for a
  // median, and O(8e6) at most.
  std::vector<double> nearest;
  const std::size_t step_a = std::max<std::size_t>(1, dirs.size() / 400), step_b = std::max<std::size_t>(1, dirs.size() / 20000);
  for (std::size_t i = 0; i < dirs.size(); i += step_a) {
    double best = 1e9;
    for (std::size_t j = 0; j < dirs.size(); j += step_b)
      if (j != i) best = std::min(best, static_cast<double>(std::acos(std::clamp(dirs[i].dot(dirs[j]), -1.0f, 1.0f))));
    if (best < 1e9) nearest.push_back(best);
  }
  constexpr double kDeg = std::numbers::pi / 180;
  double res = 0.2 * kDeg;
  if (!nearest.empty()) {
    std::nth_element(nearest.begin(), nearest.begin() + static_cast<std::ptrdiff_t>(nearest.size() / 2), nearest.end());
    // The subsample of the others spreads them by about sqrt(step_b) in each direction.
    res = nearest[nearest.size() / 2] / std::sqrt(static_cast<double>(step_b));
  }
  u.resolution_rad = std::clamp(res, 0.005 * kDeg, 10 * kDeg);
  u.max_range_m = std::min(far * 1.01, 1e5);
  return u;
}

Scene import_cloud_with_camera(const CloudCameraFiles& f, const std::string& scene_path, CloudImportReport* report) {
  CloudImportReport local;
  CloudImportReport& r = report ? *report : local;
  r = {};
  require_not_an_input(scene_path, {f.cloud, f.image, f.intrinsics_json, f.extrinsic_json});
  const json intrinsics = read_json(f.intrinsics_json), extrinsic = read_json(f.extrinsic_json);
  const json& k_param = param_of(intrinsics, f.intrinsics_json);
  const Eigen::MatrixXd k = matrix_of(k_param, "cam_K", 3, 3, 3, f.intrinsics_json);
  const Eigen::MatrixXd dist = matrix_of(k_param, "cam_dist", 1, 4, 5, f.intrinsics_json);
  const json& t_param = param_of(extrinsic, f.extrinsic_json);
  const Eigen::MatrixXd t = matrix_of(t_param, "sensor_calib", 4, 4, 4, f.extrinsic_json);
  if ((t.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > 1e-9)
    throw InputError(f.extrinsic_json, "param.sensor_calib", "is not a rigid transform (its last row must be 0 0 0 1)");
  // OpenCalib's files print 6 digits: rotations orthonormal to 1e-3.
  const Rigid3 camera_from_lidar =
      checked_rigid(t.topLeftCorner<3, 3>(), t.topRightCorner<3, 1>(), 1e-3, f.extrinsic_json, "param.sensor_calib");

  const cv::Mat image = read_image_file(f.image);
  r.image_width = image.cols;
  r.image_height = image.rows;
  if (k_param.contains("img_dist_w") && k_param.contains("img_dist_h") && k_param["img_dist_w"].is_number() &&
      k_param["img_dist_h"].is_number() &&
      (k_param["img_dist_w"].get<double>() != image.cols || k_param["img_dist_h"].get<double>() != image.rows))
    r.note = "the intrinsics say " + std::to_string(k_param["img_dist_w"].get<int>()) + "x" +
             std::to_string(k_param["img_dist_h"].get<int>()) + ", the image is " + std::to_string(image.cols) + "x" +
             std::to_string(image.rows) + ": the image's size is used";
  Pinhole p;
  p.su = k(0, 0), p.sv = k(1, 1), p.tu = k(0, 2), p.tv = k(1, 2);
  p.width = image.cols, p.height = image.rows;
  p.distortion = {dist(0, 0), dist(0, 1), dist(0, 2), dist(0, 3), dist.cols() > 4 ? dist(0, 4) : 0.0};
  validate(p, f.intrinsics_json, "param.cam_K");

  const PointCloud cloud = read_point_cloud(f.cloud);
  r.points = cloud.size();
  Scene scene;
  scene.path = scene_path;
  scene.rig_mode = RigMode::full;
  // The world is the lidar's frame with the model axes, assuming the lidar's +x
  // forward, +y left, +z up (as the PJLab sweeps are).
  scene.platform_from_world = world_from_forward_left_up().inverse();
  SensorEntry cam;
  cam.sensor.name = "camera";
  cam.sensor.kind = SensorKind::color;
  cam.sensor.model = p;
  cam.sensor.sensor_from_platform = camera_from_lidar;
  cam.data_file = fs::absolute(f.image).lexically_normal().string();
  SensorEntry lidar;
  lidar.sensor.name = "lidar";
  lidar.sensor.kind = SensorKind::range;
  if (f.unordered) lidar.sensor.model = estimated_points(cloud);
  else lidar.sensor.model = estimated_lidar(cloud);
  lidar.data_file = fs::absolute(f.cloud).lexically_normal().string();
  scene.sensors = {cam, lidar};
  save_scene(scene, scene_path);
  return scene;
}

}  // namespace mv
