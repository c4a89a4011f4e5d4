#include "fusion/pixel_mapping.h"

#include <gtest/gtest.h>

#include <cmath>

#include "geometry/fort_carson.h"

namespace mv {
namespace {

const Rigid3 kFlirFromColor = Rigid3::from_translation({0.25, -0.1, 0.0});

TEST(PixelMapping, MapPixelMatchesEquation19ByHand) {
  const Pinhole c = fort_carson::color(), f = fort_carson::flir();
  // u_F = 580 (400 - 345)/978 + 127.5 + 580 * 0.25/100; v_F = 630 (300 - 227.8)/947 + 127.5 + 630 * (-0.1)/100.
  const auto p = map_pixel(c, f, kFlirFromColor, {400, 300}, 100.0);
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x(), 580.0 * 55.0 / 978.0 + 127.5 + 1.45, 1e-9);
  EXPECT_NEAR(p->y(), 630.0 * 72.2 / 947.0 + 127.5 - 0.63, 1e-9);
}

TEST(PixelMapping, ConstantDepthEqualsPerPixelWhenEveryDepthIsD) {
  const Pinhole c = fort_carson::color(), f = fort_carson::flir();
  const double d = 87.0;
  const PixelMap constant = constant_depth_map(c, f, kFlirFromColor, d);
  const std::vector<float> depth(static_cast<std::size_t>(c.width) * c.height, static_cast<float>(d));
  const PixelMap per_pixel = per_pixel_depth_map(c, f, kFlirFromColor, depth, 1.0);
  EXPECT_TRUE(constant.separable);
  EXPECT_EQ(constant.indices(), per_pixel.indices());
  // The FLIR's narrower field of view leaves much of the color image unmapped.
  EXPECT_GT(constant.outside_count(), 0u);
  EXPECT_LT(constant.outside_count(), constant.indices().size());
}

TEST(PixelMapping, NearestPixelOfTheMappedPoint) {
  const Pinhole c = fort_carson::color(), f = fort_carson::flir();
  const PixelMap m = constant_depth_map(c, f, kFlirFromColor, 50.0);
  for (int v : {100, 227, 350})
    for (int u : {250, 345, 500}) {
      const auto p = map_pixel(c, f, kFlirFromColor, {u, v}, 50.0);
      ASSERT_TRUE(p);
      const int expected = static_cast<int>(std::lround(p->y()) * f.width + std::lround(p->x()));
      EXPECT_EQ(m.at(u, v), expected);
    }
}

TEST(PixelMapping, GeneralTransformBackProjectsAndReprojects) {
  const Pinhole c = fort_carson::color(), f = fort_carson::flir();
  const Rigid3 rotated(Eigen::Quaterniond(Eigen::AngleAxisd(0.01, Eigen::Vector3d::UnitY())), Eigen::Vector3d(0.3, 0, 0.1));
  const auto p = map_pixel(c, f, rotated, {300, 200}, 40.0);
  ASSERT_TRUE(p);
  const Eigen::Vector3d p_in_color(40.0 * (300 - c.tu) / c.su, 40.0 * (200 - c.tv) / c.sv, 40.0);
  const auto expected = project(f, rotated * p_in_color);
  ASSERT_TRUE(expected);
  EXPECT_LT((*p - *expected).norm(), 1e-9);
  const PixelMap m = constant_depth_map(c, f, rotated, 40.0);
  EXPECT_EQ(m.at(300, 200), static_cast<int>(std::lround(p->y()) * f.width + std::lround(p->x())));
}

TEST(PixelMapping, UnknownDepthFallsBackAndNonPositiveDepthMapsNothing) {
  const Pinhole c = fort_carson::color(), f = fort_carson::flir();
  const std::vector<float> nan_depth(static_cast<std::size_t>(c.width) * c.height, std::nanf(""));
  EXPECT_EQ(per_pixel_depth_map(c, f, kFlirFromColor, nan_depth, 60.0).indices(),
            constant_depth_map(c, f, kFlirFromColor, 60.0).indices());
  EXPECT_EQ(constant_depth_map(c, f, kFlirFromColor, 0.0).outside_count(), static_cast<std::size_t>(c.width) * c.height);
}

}  // namespace
}  // namespace mv
