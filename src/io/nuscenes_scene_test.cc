// A nuScenes sample as a scene: six cameras and the lidar, the boxes where the
// annotation's own lidar point counts say they are, and the camera chain consistent
// with the ego frame.
#include "io/nuscenes_scene.h"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

#include <filesystem>
#include <fstream>

#include "geometry/error.h"
#include "geometry/file_io.h"
#include "sensor/point_cloud_io.h"

namespace mv {
namespace {
namespace fs = std::filesystem;

fs::path sample_dir() { return fs::path(MODELVIEW_SHARED_DIR) / "data/nuscenes-sample"; }

TEST(NuScenesScene, SharedSampleImports) {
  if (!fs::exists(sample_dir())) GTEST_SKIP() << "shared data absent";
  const std::string info = (sample_dir() / "sample_info.json").string();
  const fs::path out = fs::temp_directory_path() / ("mv_nuscenes_" + std::to_string(::getpid()));
  fs::remove_all(out);
  NuScenesImportReport r;
  import_nuscenes_sample(info, (out / "scene.yaml").string(), &r);
  EXPECT_EQ(r.cameras, 6u);
  EXPECT_EQ(r.points, 34688u);
  EXPECT_EQ(r.vehicles, 12u);  // SOURCE.md: 8 cars, 2 trucks, a bus, a construction vehicle
  const Scene s = load_scene((out / "scene.yaml").string());
  ASSERT_EQ(s.sensors.size(), 7u);
  EXPECT_EQ(s.sensors[1].sensor.name, "CAM_FRONT");
  const Rig rig = s.rig();

  // The boxes against the annotation's point counts (independent of our convention).
  const PointCloud sweep = read_point_cloud(s.resolve(s.sensors.back().data_file));
  int checked = 0;
  for (const NuScenesBox& b : nuscenes_boxes(info)) {
    if (b.lidar_points < 10) continue;
    int inside = 0;
    for (const Eigen::Vector3f& p : sweep.points) inside += b.contains(p.cast<double>());
    EXPECT_NEAR(inside, b.lidar_points, 0.1 * b.lidar_points + 3) << b.label;
    ++checked;
  }
  EXPECT_GE(checked, 5);

  // lidar2cam against cam2ego and lidar2ego, given separately in the file.
  std::string text = read_file(info);
  for (std::size_t at; (at = text.find("NaN")) != std::string::npos;) text.replace(at, 3, "null");  // Python's json
  const nlohmann::json j = nlohmann::json::parse(text);
  const auto rigid = [](const nlohmann::json& m) {
    Eigen::Matrix4d t;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) t(r, c) = m[r][c].get<double>();
    return Rigid3::from_matrix(t);
  };
  const Rigid3 ego_from_lidar = rigid(j["lidar_points"]["lidar2ego"]);
  for (std::size_t i = 0; i + 1 < s.sensors.size(); ++i) {
    const std::string& name = s.sensors[i].sensor.name;
    const Rigid3 chained = rigid(j["images"][name]["cam2ego"]).inverse() * ego_from_lidar;
    const Rigid3 got = rig.sensor_from_world(i) * rig.sensor_from_world(s.sensors.size() - 1).inverse();
    EXPECT_TRUE(got.is_approx(chained, 1e-9)) << name;
  }
  // mmdetection3d's lidar2cam adds the ego motion between sweep and exposure: for
  // CAM_BACK_LEFT, exposed 0.5 ms after the sweep's time, it is the same to 5 mm,
  // an independent check of the chain.
  const Rigid3 back_left = rig.sensor_from_world(3) * rig.sensor_from_world(6).inverse();
  ASSERT_EQ(s.sensors[3].sensor.name, "CAM_BACK_LEFT");
  EXPECT_TRUE(back_left.is_approx(rigid(j["images"]["CAM_BACK_LEFT"]["lidar2cam"]), 5e-3));
  // Refused: an info file naming a path outside its folder, a missing key.
  nlohmann::json bad = j;
  bad["lidar_points"]["lidar_path"] = "../../etc/passwd";
  const std::string bad_path = (out / "bad.json").string();
  std::ofstream(bad_path) << bad.dump();
  EXPECT_THROW(import_nuscenes_sample(bad_path, (out / "s2.yaml").string()), InputError);
  bad = j;
  bad.erase("images");
  std::ofstream(bad_path) << bad.dump();
  EXPECT_THROW(import_nuscenes_sample(bad_path, (out / "s3.yaml").string()), InputError);
  std::ofstream(bad_path) << "{not json";
  EXPECT_THROW(import_nuscenes_sample(bad_path, (out / "s4.yaml").string()), InputError);
  fs::remove_all(out);
}

}  // namespace
}  // namespace mv
