// KITTI calibration and labels: the projection chain by hand, box corners by hand,
// and on the shared frames, the labelled 3-D boxes against the labelled 2-D boxes and
// the lidar points (both recorded independently of each other).
#include "io/kitti.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <numbers>

#include "geometry/error.h"
#include "geometry/file_io.h"
#include "sensor/point_cloud_io.h"

namespace mv {
namespace {

// A rig by hand: velo x forward -> cam z, velo y left -> cam -x, velo z up -> cam -y;
// the camera 0.27 m below and 0.08 m behind the lidar; P2 with a 0.06 m baseline.
const char* kCalib =
    "P0: 700 0 600 0 0 700 180 0 0 0 1 0\n"
    "P1: 700 0 600 -380 0 700 180 0 0 0 1 0\n"
    "P2: 700 0 600 42 0 700 180 0 0 0 1 0\n"
    "P3: 700 0 600 -340 0 700 180 0 0 0 1 0\n"
    "R0_rect: 1 0 0 0 1 0 0 0 1\n"
    "Tr_velo_to_cam: 0 -1 0 0 0 0 -1 -0.27 1 0 0 -0.08\n"
    "Tr_imu_to_velo: 1 0 0 -0.81 0 1 0 0.32 0 0 1 -0.8\n";

std::string error_of(const std::string& text) {
  try {
    parse_kitti_calib(text, "calib.txt");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(KittiCalib, ProjectsThroughTheChain) {
  const KittiCalib c = parse_kitti_calib(kCalib, "calib.txt");
  // velo (10, 1, -0.5): cam (-1, 0.5 - 0.27, 10 - 0.08) = (-1, 0.23, 9.92).
  const Eigen::Vector2d uv = *c.project_velo(2, {10, 1, -0.5});
  EXPECT_NEAR(uv.x(), (700 * -1 + 600 * 9.92 + 42) / 9.92, 1e-9);
  EXPECT_NEAR(uv.y(), (700 * 0.23 + 180 * 9.92) / 9.92, 1e-9);
  EXPECT_FALSE(c.project_velo(2, {-5, 0, 0}));  // behind
  EXPECT_NEAR(c.velo_from_imu.translation.x(), -0.81, 1e-12);
}

TEST(KittiCalib, ErrorsNameTheKeyOrLine) {
  std::string t = kCalib;
  EXPECT_NE(error_of(t.substr(0, t.find("R0_rect"))).find("R0_rect: missing"), std::string::npos);
  std::string bad = t;
  bad.replace(bad.find("P2: 700"), 7, "P2: 7x0");
  EXPECT_NE(error_of(bad).find("line 3"), std::string::npos);
  bad = t;
  bad.replace(bad.find("R0_rect: 1 0 0"), 14, "R0_rect: 2 0 0");
  EXPECT_NE(error_of(bad).find("not a rotation"), std::string::npos);
  bad = t;
  bad.replace(bad.find(" -0.08\n"), 7, "\n");
  EXPECT_NE(error_of(bad).find("Tr_velo_to_cam needs 12 numbers, has 11"), std::string::npos);
  EXPECT_NE(error_of(t + "P0: 1\n").find("given twice"), std::string::npos);
  EXPECT_NE(error_of("garbage\n").find("expected 'KEY: numbers'"), std::string::npos);
}

// The writers against the readers, and against the shared real files' layout.
TEST(KittiWriters, CalibRoundTripsInKittisLayout) {
  const KittiCalib c = parse_kitti_calib(kCalib, "calib.txt");
  const std::string text = format_kitti_calib(c);
  const KittiCalib back = parse_kitti_calib(text, "formatted");
  for (int i = 0; i < 4; ++i) EXPECT_TRUE(back.P[i].isApprox(c.P[i], 1e-12)) << i;
  EXPECT_TRUE(back.R0_rect.isApprox(c.R0_rect, 1e-12));
  EXPECT_TRUE(back.cam0_from_velo.is_approx(c.cam0_from_velo, 1e-11));
  EXPECT_TRUE(back.velo_from_imu.is_approx(c.velo_from_imu, 1e-11));
  // Keys, counts and the %.12e numbers of KITTI's files; an empty line at the end.
  EXPECT_EQ(text.substr(0, 23), "P0: 7.000000000000e+02 ");
  EXPECT_EQ(text.substr(text.size() - 2), "\n\n");
  const char* keys[] = {"P0:", "P1:", "P2:", "P3:", "R0_rect:", "Tr_velo_to_cam:", "Tr_imu_to_velo:"};
  const std::size_t counts[] = {12, 12, 12, 12, 9, 12, 12};
  std::size_t pos = 0;
  for (int k = 0; k < 7; ++k) {
    const std::size_t end = text.find('\n', pos);
    const std::string line = text.substr(pos, end - pos);
    EXPECT_EQ(line.substr(0, line.find(' ')), keys[k]);
    const std::string numbers = line.substr(line.find(' '));
    EXPECT_EQ(static_cast<std::size_t>(std::count(numbers.begin(), numbers.end(), 'e')), counts[k]) << line;
    pos = end + 1;
  }
  const std::filesystem::path shared = std::filesystem::path(MODELVIEW_SHARED_DIR) / "data/kitti-object-vis/training/calib/000000.txt";
  if (!std::filesystem::exists(shared)) GTEST_SKIP() << "shared data absent";
  const std::string real = read_file(shared.string());
  const std::string again = format_kitti_calib(parse_kitti_calib(real, shared.string()));
  // The P lines are byte for byte the file's (the rotations are re-orthonormalised
  // on reading, so theirs differ in the last digits).
  const std::size_t p_end = real.find("R0_rect");
  EXPECT_EQ(again.substr(0, p_end), real.substr(0, p_end));
  EXPECT_EQ(std::count(again.begin(), again.end(), '\n'), std::count(real.begin(), real.end(), '\n'));
}

TEST(KittiWriters, LabelsRoundTripAndAlphaIsTheDevkits) {
  KittiObject a;
  a.type = "Car";
  a.truncated = 0.125;
  a.occluded = 1;
  a.box_2d = {10.25, 20.5, 300.125, 200.0625};
  a.size_hwl = {1.5, 1.75, 4.125};
  a.location = {-2.123456, 1.654321, 17.000001};
  a.rotation_y = -1.234567;
  a.alpha = kitti_alpha(a.rotation_y, a.location);
  KittiObject b = a;
  b.type = "Truck";
  b.score = 0.75;
  const std::vector<KittiObject> back = parse_kitti_labels(format_kitti_labels({a, b}, 6), "formatted");
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].type, "Car");
  EXPECT_EQ(back[0].occluded, 1);
  EXPECT_NEAR(back[0].truncated, 0.125, 1e-12);
  EXPECT_TRUE(back[0].location.isApprox(a.location, 1e-9));
  EXPECT_NEAR(back[0].rotation_y, a.rotation_y, 1e-12);
  EXPECT_NEAR(back[0].alpha, a.alpha, 5e-7);
  EXPECT_TRUE(back[0].box_2d.isApprox(a.box_2d, 1e-9));
  EXPECT_FALSE(back[0].score);
  ASSERT_TRUE(back[1].score);
  EXPECT_NEAR(*back[1].score, 0.75, 1e-12);
  // alpha by hand: -1.234567 - atan2(-2.123456, 17.000001).
  EXPECT_NEAR(a.alpha, -1.234567 - std::atan2(-2.123456, 17.000001), 1e-12);
  EXPECT_NEAR(kitti_alpha(3.0, {-1, 0, -1}), 3.0 - std::atan2(-1, -1) - 2 * std::numbers::pi, 1e-12);  // wrapped

  const std::filesystem::path shared = std::filesystem::path(MODELVIEW_SHARED_DIR) / "data/kitti-object-vis/training/label_2";
  if (!std::filesystem::exists(shared)) GTEST_SKIP() << "shared data absent";
  for (const char* frame : {"000000.txt", "000001.txt", "000002.txt"}) {
    const std::string real = read_file((shared / frame).string());
    for (const KittiObject& o : parse_kitti_labels(real, frame)) {
      if (o.is_dont_care()) continue;
      // KITTI's own lines, two decimals, byte for byte.
      const std::string line = format_kitti_labels({o});
      EXPECT_NE(real.find(line), std::string::npos) << line;
      EXPECT_NEAR(kitti_alpha(o.rotation_y, o.location), o.alpha, 0.02) << line;  // the file's inputs are rounded
    }
  }
}

TEST(KittiLabels, CornersByHand) {
  const std::vector<KittiObject> objects = parse_kitti_labels(
      "Car 0.00 0 1.85 387.63 181.54 423.81 203.12 1.5 2.0 4.0 1 2 30 0\n"
      "Car 0.00 0 1.85 387.63 181.54 423.81 203.12 1.5 2.0 4.0 1 2 30 1.5707963267948966 0.9\n"
      "DontCare -1 -1 -10 503.89 169.71 590.61 190.13 -1 -1 -1 -1000 -1000 -1000 -10\n",
      "label.txt");
  ASSERT_EQ(objects.size(), 3u);
  EXPECT_FALSE(objects[0].score);
  EXPECT_EQ(*objects[1].score, 0.9);
  EXPECT_TRUE(objects[2].is_dont_care());
  // rotation_y 0: length along rect +x, width along +z, top at y - h (rect y is down).
  const auto c0 = objects[0].corners_in_rect();
  EXPECT_TRUE(c0[0].isApprox(Eigen::Vector3d(3, 2, 31)));
  EXPECT_TRUE(c0[6].isApprox(Eigen::Vector3d(-1, 0.5, 29)));
  // rotation_y 90 deg: the length turns onto -z (x' = cos x + sin z, z' = -sin x + cos z).
  const auto c1 = objects[1].corners_in_rect();
  EXPECT_LT((c1[0] - Eigen::Vector3d(2, 2, 28)).norm(), 1e-12);
  EXPECT_THROW(parse_kitti_labels("Car 0 0 0 1 2 3 4 1 1 1 0 0\n", "label.txt"), InputError);
  EXPECT_THROW(parse_kitti_labels("Car 0 0 0 1 2 3 4 0 1 1 0 0 5 0\n", "label.txt"), InputError);  // zero height
  EXPECT_THROW(parse_kitti_labels("Car 0 7e82 0 1 2 3 4 1 1 1 0 0 5 0\n", "label.txt"), InputError);  // occlusion (a fuzzer's find)
}

// On the shared frames: each labelled, untruncated object's 3-D box, projected with
// P2, covers its 2-D box (IoU), and holds lidar points once the sweep is taken
// through R0_rect Tr_velo_to_cam (with the calibration wrong by a few degrees or
// tens of centimetres, the boxes 20-60 m away would hold none).
TEST(KittiShared, BoxesAgreeWithImageBoxesAndLidarPoints) {
  const std::filesystem::path root = std::filesystem::path(MODELVIEW_SHARED_DIR) / "data/kitti-object-vis/training";
  if (!std::filesystem::exists(root)) GTEST_SKIP() << "shared data absent";
  int checked = 0;
  for (const char* frame : {"000000", "000001", "000002"}) {
    SCOPED_TRACE(frame);
    const KittiCalib calib = parse_kitti_calib(read_file((root / "calib" / (std::string(frame) + ".txt")).string()), frame);
    const std::vector<KittiObject> labels =
        parse_kitti_labels(read_file((root / "label_2" / (std::string(frame) + ".txt")).string()), frame);
    const PointCloud sweep = read_point_cloud((root / "velodyne" / (std::string(frame) + ".bin")).string());
    const Rigid3 rect_from_velo = calib.rect_from_velo();
    for (const KittiObject& o : labels) {
      if (o.is_dont_care() || o.truncated > 0.05 || o.occluded > 1) continue;
      SCOPED_TRACE(o.type);
      Eigen::AlignedBox2d projected;
      for (const Eigen::Vector3d& c : o.corners_in_rect()) {
        const Eigen::Vector3d x = calib.P[2] * c.homogeneous();
        projected.extend(Eigen::Vector2d(x.x() / x.z(), x.y() / x.z()));
      }
      const Eigen::AlignedBox2d labelled(o.box_2d.head<2>(), o.box_2d.tail<2>());
      const double iou = projected.intersection(labelled).volume() / projected.merged(labelled).volume();
      EXPECT_GT(iou, 0.7);
      // Points inside the box: into the box's frame (origin at the bottom centre).
      const double c = std::cos(o.rotation_y), s = std::sin(o.rotation_y);
      int inside = 0;
      for (const Eigen::Vector3f& p : sweep.points) {
        const Eigen::Vector3d d = rect_from_velo * p.cast<double>() - o.location;
        const double along = c * d.x() - s * d.z(), across = s * d.x() + c * d.z();
        inside += std::abs(along) < o.size_hwl[2] / 2 && std::abs(across) < o.size_hwl[1] / 2 && d.y() < 0 &&
                  d.y() > -o.size_hwl[0];
      }
      // The HDL-64E's rows are 0.4 deg apart: a car 60 m away is crossed by few.
      EXPECT_GE(inside, o.location.norm() < 40 ? 20 : 5) << "at " << o.location.norm() << " m";
      ++checked;
    }
  }
  EXPECT_GE(checked, 4);
}

}  // namespace
}  // namespace mv
