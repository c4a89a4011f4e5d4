#include "fusion/range_texture.h"

#include <gtest/gtest.h>

#include <cmath>

#include "fusion/pixel_mapping.h"
#include "geometry/fort_carson.h"
#include "geometry/range_projection.h"

namespace mv {
namespace {

// A color image whose red channel encodes the column and green the row (u mod 256, v mod 256),
// so the sampled color tells exactly where a range pixel landed.
cv::Mat coordinate_image(const Pinhole& k) {
  cv::Mat img(k.height, k.width, CV_8UC3);
  for (int v = 0; v < k.height; ++v)
    for (int u = 0; u < k.width; ++u) img.at<cv::Vec3b>(v, u) = cv::Vec3b(u % 256, v % 256, 0);
  return img;
}

RangeImage constant_range(const Pinhole& k, float d) {
  RangeImage r = RangeImage::no_returns(k.width, k.height);
  std::fill(r.range_m.begin(), r.range_m.end(), d);
  return r;
}

const Rigid3 kColorFromLadar = Rigid3::from_translation({0.45, -0.15, 0.0});

TEST(RangeTexture, BackProjectionPaintsThePixelTheGeometryGives) {
  const Pinhole l = fort_carson::ladar(), c = fort_carson::color();
  const cv::Mat img = coordinate_image(c);
  RangeImage r = constant_range(l, 30.0f);
  r.range_m[5 * l.width + 7] = 12.0f;  // one nearer return: parallax moves it
  const RangeColors colors = color_range_by_back_projection(r, l, kColorFromLadar, c, img);
  for (auto [u, v] : {std::pair{60, 12}, std::pair{7, 5}, std::pair{100, 20}}) {
    const auto p = project(c, kColorFromLadar * back_project_range(l, u, v, r.at(u, v)));
    ASSERT_TRUE(p);
    const std::size_t i = static_cast<std::size_t>(v) * l.width + u;
    ASSERT_TRUE(colors.valid[i]);
    // Bilinear on a linear ramp reproduces the coordinate (red = u mod 256 stays linear here).
    EXPECT_NEAR(colors.rgb[i].x() * 255, std::fmod(p->x(), 256.0), 1e-3);
    EXPECT_NEAR(colors.rgb[i].y() * 255, std::fmod(p->y(), 256.0), 1e-3);
  }
  EXPECT_EQ(colors.no_return, 0u);
}

TEST(RangeTexture, NoReturnsAreSkippedAndCounted) {
  const Pinhole l = fort_carson::ladar(), c = fort_carson::color();
  RangeImage r = constant_range(l, 50.0f);
  r.range_m[0] = std::nanf("");
  r.range_m[1] = std::nanf("");
  const RangeColors colors = color_range_by_back_projection(r, l, kColorFromLadar, c, coordinate_image(c));
  EXPECT_EQ(colors.no_return, 2u);
  EXPECT_FALSE(colors.valid[0]);
  EXPECT_TRUE(colors.valid[2]);
}

TEST(RangeTexture, AveragingAgreesWithBackProjectionOnlyAtItsDepth) {
  const Pinhole l = fort_carson::ladar(), c = fort_carson::color();
  const cv::Mat img = coordinate_image(c);
  const std::size_t centre = 12 * l.width + 60;
  // At the averaging depth, both land on the same spot (the footprint's centre).
  {
    const RangeImage r = constant_range(l, 40.0f);
    const RangeColors exact = color_range_by_back_projection(r, l, kColorFromLadar, c, img);
    const RangeColors averaged = color_range_by_pixel_averaging(r, l, kColorFromLadar, c, img, 40.0);
    ASSERT_TRUE(averaged.valid[centre]);
    EXPECT_NEAR(averaged.rgb[centre].x() * 255, exact.rgb[centre].x() * 255, 1.0);
  }
  // At 10 m the true point is displaced by the 0.45 m baseline: 978 * 0.45 (1/10 - 1/40) = 33 px.
  {
    const RangeImage r = constant_range(l, 10.0f);
    const RangeColors exact = color_range_by_back_projection(r, l, kColorFromLadar, c, img);
    const RangeColors averaged = color_range_by_pixel_averaging(r, l, kColorFromLadar, c, img, 40.0);
    EXPECT_NEAR((exact.rgb[centre].x() - averaged.rgb[centre].x()) * 255, 978 * 0.45 * (0.1 - 0.025), 1.5);
  }
}

TEST(RangeTexture, OpticalDepthFromRangeCoversTheFootprints) {
  const Pinhole l = fort_carson::ladar(), c = fort_carson::color();
  const RangeImage r = constant_range(l, 60.0f);
  const std::vector<float> depth = optical_depth_from_range(r, l, kColorFromLadar, c);
  // The color pixel at the LADAR's centre direction has the depth of that return.
  const auto p = project(c, kColorFromLadar * back_project_range(l, 59.5, 11.5, 60.0));
  ASSERT_TRUE(p);
  const float z = depth[std::lround(p->y()) * c.width + std::lround(p->x())];
  EXPECT_NEAR(z, 60.0, 0.1);
  // Far outside the LADAR's narrow field of view nothing is known.
  EXPECT_TRUE(std::isnan(depth[10 * c.width + 10]));
}

}  // namespace
}  // namespace mv

namespace mv {
namespace {

// The check of eq 19: with range data of a wall at depth D (every range pixel's
// Z = D), the per-pixel-depth mapping equals the constant-depth mapping at D.
TEST(RangeTexture, PerPixelMappingFromAWallAtDEqualsTheConstantDepthMapping) {
  const Pinhole l = fort_carson::ladar(), c = fort_carson::color(), f = fort_carson::flir();
  const double d = 87.0;
  RangeImage wall = RangeImage::no_returns(l.width, l.height);
  for (int v = 0; v < l.height; ++v)
    for (int u = 0; u < l.width; ++u) {
      const double alpha = (u - l.tu) / l.su, beta = (v - l.tv) / l.sv;
      wall.range_m[v * l.width + u] = static_cast<float>(d * std::sqrt(alpha * alpha + beta * beta + 1));  // eq 15 inverted
    }
  const Rigid3 flir_from_color = Rigid3::from_translation({0.25, -0.1, 0});
  const std::vector<float> depth = optical_depth_from_range(wall, l, kColorFromLadar, c);
  std::size_t known = 0;
  for (float z : depth)
    if (std::isfinite(z)) {
      ++known;
      EXPECT_NEAR(z, d, 1e-3);
    }
  EXPECT_GT(known, 10000u);  // the LADAR's footprint covers part of the color image
  EXPECT_EQ(per_pixel_depth_map(c, f, flir_from_color, depth, d).indices(),
            constant_depth_map(c, f, flir_from_color, d).indices());
}

}  // namespace
}  // namespace mv
