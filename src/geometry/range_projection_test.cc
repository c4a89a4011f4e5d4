#include "geometry/range_projection.h"

#include <gtest/gtest.h>

#include <cmath>

#include "geometry/fort_carson.h"

namespace mv {
namespace {

TEST(RangeProjection, BackProjectionSatisfiesEquation13) {
  const Pinhole k = fort_carson::ladar();
  for (double u : {0.0, 17.0, 59.5, 119.0})
    for (double v : {0.0, 11.5, 23.0})
      for (double range : {5.0, 100.0, 327.0}) {
        const Eigen::Vector3d p = back_project_range(k, u, v, range);
        EXPECT_NEAR(k.su * p.x() / p.z() + k.tu, u, 1e-9);
        EXPECT_NEAR(k.sv * p.y() / p.z() + k.tv, v, 1e-9);
        EXPECT_NEAR(p.norm(), range, 1e-9);
      }
}

TEST(RangeProjection, CentrePixelLooksStraightAhead) {
  const Eigen::Vector3d p = back_project_range(fort_carson::ladar(), 59.5, 11.5, 100.0);
  EXPECT_NEAR(p.x(), 0, 1e-12);
  EXPECT_NEAR(p.y(), 0, 1e-12);
  EXPECT_NEAR(p.z(), 100, 1e-12);
}

TEST(RangeProjection, HandComputedPixel) {
  // u = 69.5, v = 21.5 on the LADAR: alpha = 10/440, beta = 10/400,
  // gamma = 100 / sqrt(alpha^2 + beta^2 + 1).
  const double alpha = 10.0 / 440.0, beta = 10.0 / 400.0;
  const double gamma = 100.0 / std::sqrt(alpha * alpha + beta * beta + 1);
  const Eigen::Vector3d p = back_project_range(fort_carson::ladar(), 69.5, 21.5, 100.0);
  EXPECT_NEAR(p.x(), alpha * gamma, 1e-12);
  EXPECT_NEAR(p.y(), beta * gamma, 1e-12);
  EXPECT_NEAR(p.z(), gamma, 1e-12);
}

TEST(RangeProjection, CornersSpanThePixelFootprint) {
  const Pinhole k = fort_carson::ladar();
  const auto c = range_pixel_corners(k, 30, 5, 120.0);
  const double du[4] = {-0.5, 0.5, 0.5, -0.5}, dv[4] = {-0.5, -0.5, 0.5, 0.5};
  for (int i = 0; i < 4; ++i) {
    EXPECT_NEAR(c[i].norm(), 120.0, 1e-9);
    EXPECT_NEAR(k.su * c[i].x() / c[i].z() + k.tu, 30 + du[i], 1e-9);
    EXPECT_NEAR(k.sv * c[i].y() / c[i].z() + k.tv, 5 + dv[i], 1e-9);
  }
  // At 120 m a LADAR pixel is about 120/440 m wide and 120/400 m tall.
  EXPECT_NEAR((c[1] - c[0]).norm(), 120.0 / 440.0, 2e-3);
  EXPECT_NEAR((c[3] - c[0]).norm(), 120.0 / 400.0, 2e-3);
}

}  // namespace
}  // namespace mv
