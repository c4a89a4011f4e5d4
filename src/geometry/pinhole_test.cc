#include "geometry/pinhole.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "geometry/error.h"
#include "geometry/fort_carson.h"

namespace mv {
namespace {

TEST(Pinhole, FortCarsonFieldsOfViewMatchTable1) {
  // Table 1, radians column.
  EXPECT_NEAR(horizontal_fov(fort_carson::color()), 0.705, 0.005);
  EXPECT_NEAR(vertical_fov(fort_carson::color()), 0.496, 0.005);
  EXPECT_NEAR(horizontal_fov(fort_carson::flir()), 0.434, 0.005);
  EXPECT_NEAR(vertical_fov(fort_carson::flir()), 0.401, 0.005);
  EXPECT_NEAR(horizontal_fov(fort_carson::ladar()), 0.271, 0.005);
  EXPECT_NEAR(vertical_fov(fort_carson::ladar()), 0.060, 0.005);
}

TEST(Pinhole, FortCarsonFieldsOfViewMatchTable1Degrees) {
  constexpr double deg = 180.0 / M_PI;
  EXPECT_NEAR(horizontal_fov(fort_carson::color()) * deg, 40.4, 0.05);
  EXPECT_NEAR(vertical_fov(fort_carson::color()) * deg, 28.4, 0.05);
  EXPECT_NEAR(horizontal_fov(fort_carson::flir()) * deg, 24.9, 0.05);
  EXPECT_NEAR(vertical_fov(fort_carson::flir()) * deg, 23.0, 0.05);
  EXPECT_NEAR(horizontal_fov(fort_carson::ladar()) * deg, 15.5, 0.05);
  EXPECT_NEAR(vertical_fov(fort_carson::ladar()) * deg, 3.4, 0.05);
}

TEST(Pinhole, ProjectsByEquation2) {
  const Pinhole k = fort_carson::color();
  // A point 2 m right, 1 m down, 100 m ahead: u = 978 * 0.02 + 345 = 364.56, v = 947 * 0.01 + 227.8 = 237.27.
  const auto p = project(k, {2.0, 1.0, 100.0});
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x(), 364.56, 1e-9);
  EXPECT_NEAR(p->y(), 237.27, 1e-9);
}

TEST(Pinhole, PointsAtOrBehindTheImagePlaneDoNotProject) {
  const Pinhole k = fort_carson::flir();
  EXPECT_FALSE(project(k, {0, 0, 0}));
  EXPECT_FALSE(project(k, {1, 1, -5}));
  EXPECT_FALSE(project(k, {std::nan(""), 0, 5}));
  EXPECT_TRUE(project(k, {0, 0, 0.01}));
}

TEST(Pinhole, PixelToRayInvertsProjection) {
  Pinhole k = fort_carson::color();
  for (const Distortion d : {Distortion{}, Distortion{-0.25, 0.08, 0.001, -0.0005, -0.01}}) {
    k.distortion = d;
    for (double u : {0.0, 100.5, 345.0, 719.0})
      for (double v : {0.0, 227.8, 479.0}) {
        const Eigen::Vector3d ray = pixel_to_ray(k, {u, v});
        EXPECT_NEAR(ray.norm(), 1.0, 1e-12);
        const auto back = project(k, ray * 37.0);
        ASSERT_TRUE(back);
        EXPECT_NEAR(back->x(), u, 1e-6);
        EXPECT_NEAR(back->y(), v, 1e-6);
      }
  }
}

TEST(Pinhole, DistortionMovesOffAxisPointsByTheBrownConradyFormula) {
  Pinhole k{1000, 1000, 500, 500, 1000, 1000, {0.1, 0, 0, 0, 0}};
  // x = 0.2, y = 0: r2 = 0.04, radial = 1.004, u = 1000 * 0.2008 + 500.
  const auto p = project(k, {0.2, 0, 1});
  ASSERT_TRUE(p);
  EXPECT_NEAR(p->x(), 700.8, 1e-9);
  EXPECT_NEAR(p->y(), 500.0, 1e-9);
}

TEST(Pinhole, ValidationNamesTheProblem) {
  Pinhole k = fort_carson::ladar();
  EXPECT_NO_THROW(validate(k));
  k.su = -440;
  try {
    validate(k, "scene.yaml", "sensors[2].intrinsics");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "scene.yaml");
    EXPECT_EQ(e.key(), "sensors[2].intrinsics.su");
    EXPECT_NE(std::string(e.what()).find("positive"), std::string::npos);
  }
  k = fort_carson::ladar();
  k.sv = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(validate(k), InputError);
  k = fort_carson::ladar();
  k.width = 0;
  EXPECT_THROW(validate(k), InputError);
}

TEST(Pinhole, ContainsUsesPixelCentresAtIntegers) {
  const Pinhole k = fort_carson::ladar();
  EXPECT_TRUE(k.contains({-0.5, -0.5}));
  EXPECT_TRUE(k.contains({119.49, 23.49}));
  EXPECT_FALSE(k.contains({119.5, 0}));
  EXPECT_FALSE(k.contains({0, -0.51}));
}

}  // namespace
}  // namespace mv
