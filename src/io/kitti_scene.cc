#include "io/kitti_scene.h"

#include "io/box_models.h"
#include "io/frames.h"

#include <filesystem>
#include <set>

#include <opencv2/imgcodecs.hpp>

#include "geometry/error.h"
#include "geometry/file_io.h"
#include "sensor/image.h"
#include "sensor/point_cloud_io.h"

namespace mv {
namespace fs = std::filesystem;

KittiFrameFiles kitti_frame_files(const std::string& dir, const std::string& frame) {
  require_frame_id(frame);
  fs::path root(dir);
  if (!fs::exists(root / "calib") && fs::exists(root / "training" / "calib")) root /= "training";
  KittiFrameFiles f;
  f.calib = (root / "calib" / (frame + ".txt")).string();
  f.image = (root / "image_2" / (frame + ".png")).string();
  f.velodyne = (root / "velodyne" / (frame + ".bin")).string();
  for (const std::string* p : {&f.calib, &f.image, &f.velodyne}) require_readable_file(*p);
  const fs::path label = root / "label_2" / (frame + ".txt");
  if (fs::exists(label)) f.label = label.string();
  return f;
}

Rigid3 world_from_velo() { return world_from_forward_left_up(); }

namespace {

// P = K [I | t]: K the left 3x3 (upper triangular for KITTI's rectified cameras).
Eigen::Vector3d offset_of(const Eigen::Matrix<double, 3, 4>& p) {
  return p.leftCols<3>().inverse() * p.col(3);
}

}  // namespace

Rigid3 camera_from_velo(const KittiCalib& calib, int camera) {
  const Eigen::Matrix<double, 3, 4>& p = calib.P.at(static_cast<std::size_t>(camera));
  return Rigid3::from_translation(offset_of(p)) * calib.rect_from_velo();
}

Pinhole camera_pinhole(const KittiCalib& calib, int camera, int width, int height) {
  const Eigen::Matrix<double, 3, 4>& p = calib.P.at(static_cast<std::size_t>(camera));
  if (std::abs(p(0, 1)) > 1e-9 || std::abs(p(1, 0)) > 1e-9 || std::abs(p(2, 0)) > 1e-9 || std::abs(p(2, 1)) > 1e-9)
    throw InputError("<calib>", "P" + std::to_string(camera), "has skew or is not upper triangular: not a rectified KITTI camera");
  Pinhole k;
  k.su = p(0, 0);
  k.sv = p(1, 1);
  k.tu = p(0, 2);
  k.tv = p(1, 2);
  k.width = width;
  k.height = height;
  return k;
}

Rigid3 world_from_box(const KittiCalib& calib, const KittiObject& box) {
  const double c = std::cos(box.rotation_y), s = std::sin(box.rotation_y);
  Eigen::Matrix3d rect_from_model;  // columns: the model's axes in rect (whose +y is down)
  rect_from_model.col(0) = Eigen::Vector3d(c, 0, -s);   // nose: the box's length
  rect_from_model.col(1) = Eigen::Vector3d(0, -1, 0);   // up
  rect_from_model.col(2) = Eigen::Vector3d(-s, 0, -c);  // right = nose x up
  const Eigen::Vector3d centre = box.location - Eigen::Vector3d(0, box.size_hwl[0] / 2, 0);
  return world_from_velo() * calib.rect_from_velo().inverse() * Rigid3(rect_from_model, centre);
}

namespace {

bool is_vehicle(const std::string& type) {
  static const std::set<std::string> kVehicles = {"Car", "Van", "Truck", "Tram"};
  return kVehicles.count(type) > 0;
}

}  // namespace

Scene import_kitti_frame(const std::string& dir, const std::string& frame, const std::string& scene_path,
                         KittiImportReport* report, const std::vector<ModelEntry>* library) {
  const KittiFrameFiles files = kitti_frame_files(dir, frame);
  require_not_an_input(scene_path, {files.calib, files.image, files.velodyne, files.label});  // before anything is written
  KittiImportReport local;
  KittiImportReport& r = report ? *report : local;
  r = {};
  const KittiCalib calib = parse_kitti_calib(read_file(files.calib, 1 << 20), files.calib);
  const std::vector<KittiObject> labels =
      files.label.empty() ? std::vector<KittiObject>{} : parse_kitti_labels(read_file(files.label, 16 << 20), files.label);
  const cv::Mat image = read_image_file(files.image);
  r.points = read_point_cloud(files.velodyne, CloudFormat::kitti_bin).size();

  Scene scene;
  scene.path = scene_path;
  scene.rig_mode = RigMode::full;
  scene.platform_from_world = world_from_velo().inverse();
  SensorEntry cam;
  cam.sensor.name = "cam2";
  cam.sensor.kind = SensorKind::color;
  cam.sensor.model = camera_pinhole(calib, 2, image.cols, image.rows);
  cam.sensor.sensor_from_platform = camera_from_velo(calib, 2);
  cam.data_file = fs::absolute(files.image).lexically_normal().string();
  SensorEntry velo;
  velo.sensor.name = "velo";
  velo.sensor.kind = SensorKind::range;
  velo.sensor.model = SpinningLidar::full_turn(SpinningLidar::even_beams(64, 2.0, -24.9), 2048);
  velo.data_file = fs::absolute(files.velodyne).lexically_normal().string();
  scene.sensors = {cam, velo};

  const fs::path out_dir = fs::path(scene_path).parent_path();
  const std::vector<std::string> inputs = {files.calib, files.image, files.velodyne, files.label};
  GroundTruth truth;
  truth.platform_from_world = scene.platform_from_world;
  for (const KittiObject& o : labels) {
    if (!is_vehicle(o.type)) {
      ++r.skipped_labels;
      continue;
    }
    const std::string name = std::to_string(r.vehicles) + "_" + o.type;
    VehicleModel m = vehicle_model(name, o.type, o.size_hwl[2], o.size_hwl[0], o.size_hwl[1], world_from_box(calib, o),
                                   library, out_dir.string(), inputs);
    if (!m.box_file.empty()) r.box_files.push_back(m.box_file);
    truth.world_from_model.push_back(m.entry.world_from_model);
    scene.models.push_back(std::move(m.entry));
    ++r.vehicles;
  }
  scene.truth = truth;
  require_not_an_input(scene_path, inputs);
  save_scene(scene, scene_path);
  return scene;
}

}  // namespace mv
