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

}  // namespace
}  // namespace mv
