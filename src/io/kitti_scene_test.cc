// A KITTI frame as a scene: the rig the scene describes projects a lidar point to the
// same pixel as the devkit's chain P2 R0_rect Tr_velo_to_cam, and the labelled boxes
// stand where the labels put them.
#include "io/kitti_scene.h"

#include <gtest/gtest.h>

#include <filesystem>

#include "geometry/error.h"
#include "geometry/file_io.h"
#include "sensor/point_cloud_io.h"

namespace mv {
namespace {
namespace fs = std::filesystem;

fs::path kitti_root() { return fs::path(MODELVIEW_SHARED_DIR) / "data/kitti-object-vis"; }

TEST(KittiScene, WorldAxesAreTheModelAxes) {
  const Rigid3 w = world_from_velo();
  EXPECT_TRUE((w * Eigen::Vector3d(1, 0, 0)).isApprox(Eigen::Vector3d(1, 0, 0)));   // forward
  EXPECT_TRUE((w * Eigen::Vector3d(0, 0, 1)).isApprox(Eigen::Vector3d(0, 1, 0)));   // up
  EXPECT_TRUE((w * Eigen::Vector3d(0, -1, 0)).isApprox(Eigen::Vector3d(0, 0, 1)));  // right
}

TEST(KittiScene, SharedFrameImportsWithTheChainExact) {
  if (!fs::exists(kitti_root())) GTEST_SKIP() << "shared data absent";
  const fs::path out = fs::temp_directory_path() / ("mv_kitti_scene_" + std::to_string(::getpid()));
  fs::remove_all(out);
  KittiImportReport report;
  const Scene written = import_kitti_frame(kitti_root().string(), "000001", (out / "scene.yaml").string(), &report);
  EXPECT_EQ(report.points, 120268u);
  EXPECT_EQ(report.vehicles, 2u);  // the truck and the car; the cyclist and DontCare skipped
  EXPECT_EQ(report.skipped_labels, 5u);
  const Scene s = load_scene((out / "scene.yaml").string());
  ASSERT_EQ(s.models.size(), 2u);
  const Rig rig = s.rig();
  const std::size_t cam = *s.find_sensor("cam2"), velo = *s.find_sensor("velo");
  const KittiFrameFiles files = kitti_frame_files(kitti_root().string(), "000001");
  const KittiCalib calib = parse_kitti_calib(read_file(files.calib), files.calib);
  const PointCloud sweep = read_point_cloud(files.velodyne);
  // Every lidar point in front of the camera lands on the devkit's pixel.
  const Rigid3 cam_from_velo = rig.sensor_from_world(cam) * rig.sensor_from_world(velo).inverse();
  int compared = 0;
  for (std::size_t i = 0; i < sweep.size(); i += 97) {
    const Eigen::Vector3d p = sweep.points[i].cast<double>();
    const auto expected = calib.project_velo(2, p);
    const auto got = project(rig.sensor(cam).pinhole(), cam_from_velo * p);
    ASSERT_EQ(bool(expected), bool(got));
    // Points just in front of the camera's plane project far off the image, where
    // rounding is magnified: compare the ones on the image.
    if (!expected || !rig.sensor(cam).pinhole().contains(*expected)) continue;
    EXPECT_LT((*expected - *got).norm(), 1e-6) << i;
    ++compared;
  }
  EXPECT_GT(compared, 100);
  // The boxes: the model's centre at the label's box centre, its nose along the label's heading.
  const std::vector<KittiObject> labels = parse_kitti_labels(read_file(files.label), files.label);
  const KittiObject& truck = labels[0];
  ASSERT_EQ(truck.type, "Truck");
  const Eigen::Vector3d centre_rect = truck.location - Eigen::Vector3d(0, truck.size_hwl[0] / 2, 0);
  const Eigen::Vector3d centre_world = world_from_velo() * (calib.rect_from_velo().inverse() * centre_rect);
  EXPECT_LT((s.models[0].world_from_model.translation - centre_world).norm(), 1e-9);
  // The box mesh is the label's size.
  const SceneData data = load_scene_data(s);  // the image, the sweep and both boxes load
  EXPECT_EQ(data.clouds.at("velo").size(), 120268u);
  const Model& box = data.models[0];
  Eigen::AlignedBox3d b;
  for (const Eigen::Vector3d& v : box.vertices) b.extend(v);
  EXPECT_NEAR(b.sizes().x(), truck.size_hwl[2], 1e-5);  // length along the nose
  EXPECT_NEAR(b.sizes().y(), truck.size_hwl[0], 1e-5);  // height
  EXPECT_NEAR(b.sizes().z(), truck.size_hwl[1], 1e-5);  // width
  // All 8 corners in the world, back in rect, are the devkit's corners.
  const auto corners = truck.corners_in_rect();
  for (const Eigen::Vector3d& c : corners) {
    const Eigen::Vector3d in_model = s.models[0].world_from_model.inverse() * (world_from_velo() * (calib.rect_from_velo().inverse() * c));
    EXPECT_NEAR(std::abs(in_model.x()), truck.size_hwl[2] / 2, 1e-9);
    EXPECT_NEAR(std::abs(in_model.y()), truck.size_hwl[0] / 2, 1e-9);
    EXPECT_NEAR(std::abs(in_model.z()), truck.size_hwl[1] / 2, 1e-9);
  }
  // Importing over one of its inputs is refused.
  EXPECT_THROW(import_kitti_frame(kitti_root().string(), "000001", files.calib), InputError);
  EXPECT_THROW(import_kitti_frame(kitti_root().string(), "../x", (out / "s2.yaml").string()), InputError);
  EXPECT_THROW(import_kitti_frame(kitti_root().string(), "999999", (out / "s3.yaml").string()), InputError);
  fs::remove_all(out);
}

}  // namespace
}  // namespace mv
