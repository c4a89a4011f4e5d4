#include "sensor/point_cloud.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "geometry/error.h"

namespace mv {
namespace {

SpinningLidar small_lidar() { return SpinningLidar::full_turn(SpinningLidar::even_beams(8, 10, -10), 360, 100); }

TEST(SphericalRangeImage, CellCentresComeBackWhereTheyWere) {
  const SpinningLidar l = small_lidar();
  PointCloud cloud;
  for (int row = 0; row < l.rows(); ++row)
    for (int col = 0; col < l.cols(); col += 7) {
      cloud.points.push_back((5.0 + row + 0.01 * col) * l.ray(row, col).cast<float>());
      cloud.intensity.push_back(static_cast<float>(row * 1000 + col));
    }
  SphericalProjectionReport report;
  const SphericalRangeImage image = to_spherical_image(cloud, l, false, &report);
  EXPECT_EQ(report.placed, cloud.size());
  EXPECT_EQ(report.outside + report.occluded, 0u);
  EXPECT_NEAR(image.range_at(3, 14), 5.0 + 3 + 0.14, 1e-5);
  EXPECT_EQ(image.range_at(3, 15), 0.0f);
  const PointCloud back = from_spherical_image(image, &cloud);
  ASSERT_EQ(back.size(), cloud.size());  // row-major, as the cloud was made
  for (std::size_t i = 0; i < back.size(); ++i) {
    EXPECT_LT((back.points[i] - cloud.points[i]).norm(), 1e-5f) << i;
    EXPECT_EQ(back.intensity[i], cloud.intensity[i]);
  }
}

TEST(SphericalRangeImage, TheNearestPointWinsACellAndFarOrOffFanPointsAreLeftOut) {
  const SpinningLidar l = small_lidar();
  PointCloud cloud;
  const Eigen::Vector3f d = l.ray(2, 100).cast<float>();
  cloud.points = {20 * d, 8 * d, 12 * d, 150 * d, Eigen::Vector3f(10, 0, 10)};  // 150 m: past 100; 45 deg up
  SphericalProjectionReport report;
  const SphericalRangeImage image = to_spherical_image(cloud, l, false, &report);
  EXPECT_NEAR(image.range_at(2, 100), 8.0f, 1e-5);
  EXPECT_EQ(image.point[2 * 360 + 100], 1);
  EXPECT_EQ(report.placed, 1u);
  EXPECT_EQ(report.occluded, 2u);
  EXPECT_EQ(report.outside, 2u);
}

TEST(SphericalRangeImage, RingsAreRankedByElevationHighestFirst) {
  // A recorder that numbers its beams bottom-up (ring 0 lowest), with elevations a
  // little off the nominal table: the rows follow the rings, not the nearest beam.
  const SpinningLidar l = small_lidar();
  PointCloud cloud;
  for (int ring = 0; ring < 8; ++ring)
    for (int col = 0; col < 360; col += 30) {
      // 1.6 deg high: nearer the next beam up than its own (spacing 2.86 deg).
      const double elevation = (-10 + ring * 20.0 / 7 + 1.6) * std::numbers::pi / 180;
      const double azimuth = l.azimuth_of_col(col);
      cloud.points.push_back(10 * Eigen::Vector3f(std::cos(elevation) * std::cos(azimuth),
                                                  std::cos(elevation) * std::sin(azimuth), std::sin(elevation)));
      cloud.ring.push_back(ring);
    }
  SphericalProjectionReport report;
  const SphericalRangeImage by_ring = to_spherical_image(cloud, l, true, &report);
  EXPECT_EQ(report.placed, cloud.size());
  for (int ring = 0; ring < 8; ++ring) EXPECT_EQ(by_ring.point[(7 - ring) * 360 + 30], ring * 12 + 1) << ring;
  // By elevation alone each ring lands a row too high, and the top ring falls above
  // the fan (11.6 deg, the top beam 10 deg and half a spacing 1.43 deg).
  const SphericalRangeImage by_elevation = to_spherical_image(cloud, l, false, &report);
  for (int ring = 0; ring < 7; ++ring) EXPECT_EQ(by_elevation.point[(6 - ring) * 360 + 30], ring * 12 + 1) << ring;
  EXPECT_EQ(report.outside, 12u);
  cloud.ring.pop_back();
  EXPECT_THROW(to_spherical_image(cloud, l, true), InputError);  // a field of the wrong length
}

}  // namespace
}  // namespace mv
