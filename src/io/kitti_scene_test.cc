// A KITTI frame as a scene: the rig the scene describes projects a lidar point to the
// same pixel as the devkit's chain P2 R0_rect Tr_velo_to_cam, and the labelled boxes
// stand where the labels put them.
#include "io/kitti_scene.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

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

// With a model library: the truck is the library's "vehicle" mesh, the car its "car"
// mesh, each scaled to its label's box: the loaded model's bounding box, placed in the
// world, has the label's 8 corners (the devkit's, through the calibration).
TEST(KittiScene, LibraryMeshesStandInTheLabelledBoxes) {
  if (!fs::exists(kitti_root())) GTEST_SKIP() << "shared data absent";
  const fs::path out = fs::temp_directory_path() / ("mv_kitti_library_" + std::to_string(::getpid()));
  fs::create_directories(out);
  // Two meshes written here: a wedge for cars and an L-shaped block for the rest.
  std::ofstream(out / "wedge.obj") << "v 0 0 0\nv 2 0 0\nv 0 0 1\nv 2 0 1\nv 0 1 0\nv 0 1 1\n"
                                      "f 1 2 4 3\nf 1 5 2\nf 3 4 6\nf 1 3 6 5\nf 2 5 6 4\n";  // wound outward
  std::ofstream(out / "tall.obj") << "v -1 -1 -1\nv 1 -1 -1\nv 1 1 -1\nv -1 1 -1\nv -1 -1 3\nv 1 -1 3\nv 1 1 3\nv -1 1 3\n"
                                     "f 1 4 3 2\nf 5 6 7 8\nf 1 2 6 5\nf 2 3 7 6\nf 3 4 8 7\nf 4 1 5 8\n";
  std::ofstream(out / "library.yaml") << "modelview_models: 1\nmodels:\n  - name: car\n    source: wedge.obj\n"
                                         "  - name: vehicle\n    source: tall.obj\n    up: \"+z\"\n    forward: \"+x\"\n";
  const std::vector<ModelEntry> library = load_model_library((out / "library.yaml").string());
  ASSERT_EQ(library.size(), 2u);
  EXPECT_EQ(library[0].source, (out / "wedge.obj").string());  // made absolute
  KittiImportReport r;
  const Scene s = import_kitti_frame(kitti_root().string(), "000001", (out / "scene.yaml").string(), &r, &library);
  EXPECT_TRUE(r.box_files.empty());
  const Scene loaded = load_scene((out / "scene.yaml").string());
  ASSERT_EQ(loaded.models.size(), 2u);
  EXPECT_EQ(loaded.models[0].source, (out / "tall.obj").string());  // the Truck: "vehicle"
  EXPECT_EQ(loaded.models[1].source, (out / "wedge.obj").string());  // the Car
  const SceneData data = load_scene_data(loaded);
  const KittiFrameFiles files = kitti_frame_files(kitti_root().string(), "000001");
  const KittiCalib calib = parse_kitti_calib(read_file(files.calib), files.calib);
  const std::vector<KittiObject> labels = parse_kitti_labels(read_file(files.label), files.label);
  std::size_t m = 0;
  for (const KittiObject& o : labels) {
    if (o.type != "Truck" && o.type != "Car") continue;
    SCOPED_TRACE(o.type);
    ASSERT_LT(m, data.models.size());
    const Model& model = data.models[m];
    for (const Eigen::Vector3d& c : o.corners_in_rect()) {
      const Eigen::Vector3d in_model =
          loaded.models[m].world_from_model.inverse() * (world_from_velo() * (calib.rect_from_velo().inverse() * c));
      // Each corner of the label is a corner of the model's bounding box.
      for (int a = 0; a < 3; ++a)
        EXPECT_NEAR(std::min(std::abs(in_model[a] - model.bbox_min()[a]), std::abs(in_model[a] - model.bbox_max()[a])), 0, 1e-6);
    }
    ++m;
  }
  EXPECT_EQ(m, 2u);
  // Without an entry for the class or "vehicle", a box is written.
  const std::vector<ModelEntry> cars_only(library.begin(), library.begin() + 1);
  import_kitti_frame(kitti_root().string(), "000001", (out / "scene2.yaml").string(), &r, &cars_only);
  ASSERT_EQ(r.box_files.size(), 1u);
  EXPECT_NE(r.box_files[0].find("0_Truck.obj"), std::string::npos);
  // A built-in stands at its true size (no fitting), and the scene loads.
  const std::vector<ModelEntry> builtin = {ModelEntry{"vehicle", "builtin:truck", ImportOptions{}, Rigid3()}};
  import_kitti_frame(kitti_root().string(), "000001", (out / "scene3.yaml").string(), &r, &builtin);
  const Scene with_builtin = load_scene((out / "scene3.yaml").string());
  ASSERT_EQ(with_builtin.models.size(), 2u);
  EXPECT_EQ(with_builtin.models[0].source, "builtin:truck");
  EXPECT_FALSE(with_builtin.models[0].import.fit_size_m);
  fs::remove_all(out);
}

}  // namespace
}  // namespace mv
