// A PJLab cloud and camera (OpenCalib JSON) as a scene: through the scene's rig, lidar
// points land where OpenCV's distortion model, written out here by hand, puts them.
#include "io/opencalib_scene.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <set>
#include <tuple>

#include "geometry/error.h"
#include "sensor/point_cloud_io.h"

namespace mv {
namespace {
namespace fs = std::filesystem;

TEST(OpenCalibScene, SharedFramesImportWithTheirDistortion) {
  const fs::path root = fs::path(MODELVIEW_SHARED_DIR) / "data/lidar-camera-pjlab";
  if (!fs::exists(root)) GTEST_SKIP() << "shared data absent";
  const fs::path out = fs::temp_directory_path() / ("mv_opencalib_" + std::to_string(::getpid()));
  fs::create_directories(out);
  for (const auto& [folder, cloud, image] : {std::tuple{"manual_calib", "0.pcd", "0.png"}, std::tuple{"auto_calib", "calib.pcd", "calib.png"}}) {
    SCOPED_TRACE(folder);
    const fs::path d = root / folder;
    CloudCameraFiles f{(d / cloud).string(), (d / image).string(), (d / "center_camera-intrinsic.json").string(),
                       (d / "top_center_lidar-to-center_camera-extrinsic.json").string()};
    CloudImportReport r;
    import_cloud_with_camera(f, (out / (std::string(folder) + ".yaml")).string(), &r);
    EXPECT_EQ(r.image_width, 1920);
    EXPECT_EQ(r.image_height, 1200);
    if (std::string(folder) == "manual_calib") {
      EXPECT_NE(r.note.find("1920x1080"), std::string::npos) << r.note;
    }
    const Scene s = load_scene((out / (std::string(folder) + ".yaml")).string());
    const Rig rig = s.rig();
    const Pinhole& k = rig.sensor(0).pinhole();
    const Rigid3 cam_from_lidar = rig.sensor_from_world(0) * rig.sensor_from_world(1).inverse();
    const PointCloud sweep = read_point_cloud(f.cloud);
    int compared = 0;
    for (std::size_t i = 0; i < sweep.size(); i += 17) {
      const Eigen::Vector3d c = cam_from_lidar * sweep.points[i].cast<double>();
      if (c.z() < 1) continue;
      // OpenCV's model: x' = x (1 + k1 r^2 + k2 r^4 + k3 r^6) + 2 p1 x y + p2 (r^2 + 2 x^2), ...
      const double x = c.x() / c.z(), y = c.y() / c.z(), r2 = x * x + y * y;
      const Distortion& dd = k.distortion;
      const double radial = 1 + dd.k1 * r2 + dd.k2 * r2 * r2 + dd.k3 * r2 * r2 * r2;
      const double xd = x * radial + 2 * dd.p1 * x * y + dd.p2 * (r2 + 2 * x * x);
      const double yd = y * radial + dd.p1 * (r2 + 2 * y * y) + 2 * dd.p2 * x * y;
      const Eigen::Vector2d expected(k.su * xd + k.tu, k.sv * yd + k.tv);
      if (!k.contains(expected)) continue;
      const auto got = project(k, c);
      ASSERT_TRUE(got);
      EXPECT_LT((*got - expected).norm(), 1e-6);
      ++compared;
    }
    EXPECT_GT(compared, 300);
    // The lidar estimated from the cloud: the auto frame records rings (its beam count).
    const SpinningLidar& l = std::get<SpinningLidar>(rig.sensor(1).model);
    if (!sweep.ring.empty()) {
      EXPECT_EQ(static_cast<std::size_t>(l.rows()), std::set<int>(sweep.ring.begin(), sweep.ring.end()).size());
    }
  }
  CloudCameraFiles bad{(root / "manual_calib/0.pcd").string(), (root / "manual_calib/0.png").string(),
                       (root / "manual_calib/top_center_lidar-to-center_camera-extrinsic.json").string(),
                       (root / "manual_calib/top_center_lidar-to-center_camera-extrinsic.json").string()};
  EXPECT_THROW(import_cloud_with_camera(bad, (out / "bad.yaml").string()), InputError);  // no cam_K there
  fs::remove_all(out);
}

// --unordered: the same cloud as unordered points, their resolution estimated from the
// points' angular spacing; the points still land on the same pixels.
TEST(OpenCalibScene, UnorderedPointsFromTheSameCloud) {
  const fs::path root = fs::path(MODELVIEW_SHARED_DIR) / "data/lidar-camera-pjlab/auto_calib";
  if (!fs::exists(root)) GTEST_SKIP() << "shared data absent";
  const fs::path out = fs::temp_directory_path() / ("mv_opencalib_u_" + std::to_string(::getpid()));
  fs::create_directories(out);
  CloudCameraFiles f{(root / "calib.pcd").string(), (root / "calib.png").string(), (root / "center_camera-intrinsic.json").string(),
                     (root / "top_center_lidar-to-center_camera-extrinsic.json").string()};
  f.unordered = true;
  import_cloud_with_camera(f, (out / "u.yaml").string());
  const Scene s = load_scene((out / "u.yaml").string());
  const auto* u = std::get_if<UnorderedPoints>(&s.sensors[1].sensor.model);
  ASSERT_TRUE(u);
  // A spinning lidar's sweep: neighbours an azimuth step or a beam apart (0.1-0.5 deg).
  const double deg = u->resolution_rad * 180 / M_PI;
  EXPECT_GT(deg, 0.03);
  EXPECT_LT(deg, 1.0);
  const PointCloud sweep = read_point_cloud(f.cloud);
  float far = 0;
  for (const auto& p : sweep.points) far = std::max(far, p.norm());
  EXPECT_GE(u->max_range_m, far);
  fs::remove_all(out);
}

}  // namespace
}  // namespace mv
