// The sensor-model seam: each model's project, pixel_ray, back_project and footprint
// agree with one another and with the model's own functions.
#include "geometry/sensor_model.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "geometry/error.h"
#include "geometry/fort_carson.h"

namespace mv {
namespace {

TEST(SensorModel, PinholeIsThePinholesOwnFunctions) {
  const SensorModel m = fort_carson::color();
  const Pinhole& k = std::get<Pinhole>(m);
  EXPECT_STREQ(model_name(m), "pinhole");
  EXPECT_EQ(image_size(m), Eigen::Vector2i(k.width, k.height));
  const Eigen::Vector3d p(0.3, -0.2, 12);
  EXPECT_TRUE(project(m, p)->isApprox(*project(k, p)));
  const Eigen::Vector2d pixel = *project(m, p);
  // D(u, v, D): the point at its range along its pixel's ray is the point.
  EXPECT_LT((back_project(m, pixel, p.norm()) - p).norm(), 1e-9);
  EXPECT_NEAR(footprint_m(m, 100), 100 / k.su, 1e-12);
}

TEST(SensorModel, SpinningLidarRoundTripsAndItsColumnIsContinuous) {
  const SensorModel m = SpinningLidar::full_turn(SpinningLidar::even_beams(32, 10.67, -30.67), 1024);
  const SpinningLidar& l = std::get<SpinningLidar>(m);
  EXPECT_STREQ(model_name(m), "spinning_lidar");
  EXPECT_EQ(image_size(m), Eigen::Vector2i(1024, 32));
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> col(0, 1023.49), range(1, 80);
  std::uniform_int_distribution<int> row(0, 31);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector2d pixel(col(rng), row(rng));
    const double d = range(rng);
    const Eigen::Vector3d p = back_project(m, pixel, d);
    EXPECT_NEAR(p.norm(), d, 1e-9);
    const auto back = project(m, p);
    ASSERT_TRUE(back);
    EXPECT_NEAR(back->x(), pixel.x(), 1e-9);  // the fraction of a column is kept
    EXPECT_EQ(back->y(), pixel.y());
  }
  // Across the seam behind the sensor, columns run on past the last one to 1023.4.
  const Eigen::Vector2d near_seam = *project(m, back_project(m, {1023.4, 5}, 10));
  EXPECT_NEAR(near_seam.x(), 1023.4, 1e-9);
  EXPECT_NEAR(footprint_m(m, 50), 50 * 2 * std::numbers::pi / 1024, 1e-12);
  EXPECT_FALSE(project(m, {0, 0, 0}));
  SpinningLidar bad = l;
  bad.azimuth_count = 0;
  try {
    validate(SensorModel(bad), "scene.yaml", "sensors[1].lidar");
    ADD_FAILURE() << "accepted";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "sensors[1].lidar.azimuth_count");
  }
}

TEST(SensorModel, UnorderedPointsAreASphericalImageAtTheirResolution) {
  constexpr double kDeg = std::numbers::pi / 180;
  UnorderedPoints u;
  u.resolution_rad = 0.25 * kDeg;
  u.max_range_m = 150;
  const SensorModel m = u;
  EXPECT_STREQ(model_name(m), "unordered_points");
  EXPECT_EQ(image_size(m), Eigen::Vector2i(1440, 721));  // 360 / 0.25, 180 / 0.25 + 1
  // By hand: ahead (+x) is the middle column and the horizon row; left (+y) a quarter
  // turn earlier (clockwise from behind); straight up row 0.
  EXPECT_TRUE(project(m, {10, 0, 0})->isApprox(Eigen::Vector2d(720, 360), 1e-9));
  EXPECT_TRUE(project(m, {0, 5, 0})->isApprox(Eigen::Vector2d(360, 360), 1e-9));
  EXPECT_NEAR(project(m, {0, 0, 3})->y(), 0, 1e-9);
  EXPECT_NEAR(project(m, {1, 0, -1})->y(), 360 + 45 / 0.25, 1e-9);
  EXPECT_FALSE(project(m, {0, 0, 0}));
  EXPECT_FALSE(project(m, {151, 0, 0}));  // past the range limit
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(-50, 50);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(d(rng), d(rng), d(rng));
    const auto px = project(m, p);
    ASSERT_TRUE(px);
    EXPECT_LT((back_project(m, *px, p.norm()) - p).norm(), 1e-9);
  }
  EXPECT_NEAR(footprint_m(m, 100), 100 * 0.25 * kDeg, 1e-12);
  u.resolution_rad = 20 * kDeg;
  EXPECT_THROW(validate(SensorModel(u), "s.yaml", "ladar.points"), InputError);
  // Its grid as a spinning lidar's: the same pixel for the same point.
  u.resolution_rad = 0.25 * kDeg;
  const SpinningLidar g = spherical_grid(u);
  EXPECT_EQ(g.rows(), 721);
  EXPECT_EQ(g.cols(), 1440);
  const auto cell = g.cell_of({10, 2, 1});
  const auto px = u.project({10, 2, 1});
  ASSERT_TRUE(cell);
  EXPECT_EQ(cell->row, static_cast<int>(std::lround(px->y())));
  EXPECT_EQ(cell->col, static_cast<int>(std::floor(px->x() + 0.5)));
}

}  // namespace
}  // namespace mv
