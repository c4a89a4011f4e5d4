#include "fusion/hsv_fusion.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "geometry/error.h"

namespace mv {
namespace {

// Textbook hexcone HSV, in doubles: H in degrees, S in [0,1], V in [0,255].
struct Hsv { double h, s, v; };
Hsv rgb_to_hsv(double r, double g, double b) {
  const double mx = std::max({r, g, b}), mn = std::min({r, g, b}), c = mx - mn;
  double h = 0;
  if (c > 0) {
    if (mx == r) h = 60 * std::fmod((g - b) / c + 6, 6);
    else if (mx == g) h = 60 * ((b - r) / c + 2);
    else h = 60 * ((r - g) / c + 4);
  }
  return {h, mx > 0 ? c / mx : 0, mx};
}
cv::Vec3d hsv_to_rgb(const Hsv& x) {
  const double c = x.v * x.s, hp = x.h / 60, xx = c * (1 - std::abs(std::fmod(hp, 2) - 1)), m = x.v - c;
  double r = 0, g = 0, b = 0;
  if (hp < 1) r = c, g = xx;
  else if (hp < 2) r = xx, g = c;
  else if (hp < 3) g = c, b = xx;
  else if (hp < 4) g = xx, b = c;
  else if (hp < 5) r = xx, b = c;
  else r = c, b = xx;
  return {r + m, g + m, b + m};
}

// A 2x2 color image, a 2x2 FLIR (values 0, 100, 255, 30), identity pixel map.
struct Fixture {
  cv::Mat color = (cv::Mat_<cv::Vec3b>(2, 2) << cv::Vec3b(200, 100, 50), cv::Vec3b(20, 180, 90),
                   cv::Vec3b(60, 60, 60), cv::Vec3b(0, 0, 0));
  cv::Mat flir = (cv::Mat_<std::uint8_t>(2, 2) << 0, 100, 255, 30);
  PixelMap map = [] {
    PixelMap m;
    m.width = m.height = m.target_width = m.target_height = 2;
    m.target_index = {0, 1, 2, 3};
    return m;
  }();
};

void expect_pixel(const cv::Mat& out, int u, int v, const cv::Vec3d& expected) {
  const cv::Vec3b got = out.at<cv::Vec3b>(v, u);
  for (int ch = 0; ch < 3; ++ch) EXPECT_NEAR(got[ch], expected[ch], 0.51) << "pixel (" << u << "," << v << ") ch " << ch;
}

TEST(HsvFusion, ValueModeIsEquation20) {
  Fixture f;
  const double gamma = 0.4;
  const cv::Mat out = fuse_hsv(f.color, f.flir, f.map, HsvMode::value, gamma);
  // Pixel (0,0): FLIR 0 -> F[0,255] = 0; (1,0): 100 -> 100 (FLIR spans 0..255 already).
  for (auto [u, v, flir255] : {std::tuple{0, 0, 0.0}, std::tuple{1, 0, 100.0}, std::tuple{0, 1, 255.0}}) {
    const cv::Vec3b c = f.color.at<cv::Vec3b>(v, u);
    Hsv hsv = rgb_to_hsv(c[0], c[1], c[2]);
    hsv.v = gamma * flir255 + (1 - gamma) * hsv.v;
    expect_pixel(out, u, v, hsv_to_rgb(hsv));
  }
  // Hand value for (1,0): V = 180 -> 0.4*100 + 0.6*180 = 148; RGB scales by 148/180.
  expect_pixel(out, 1, 0, {20 * 148.0 / 180, 148, 90 * 148.0 / 180});
  // Black (1,1) with FLIR 30: gray of 0.4 * 30.
  expect_pixel(out, 1, 1, {12, 12, 12});
}

TEST(HsvFusion, SaturationModeIsEquation21) {
  Fixture f;
  const double gamma = 0.4;
  const cv::Mat out = fuse_hsv(f.color, f.flir, f.map, HsvMode::saturation, gamma);
  for (auto [u, v, flir01] : {std::tuple{0, 0, 0.0}, std::tuple{1, 0, 100.0 / 255}}) {
    const cv::Vec3b c = f.color.at<cv::Vec3b>(v, u);
    Hsv hsv = rgb_to_hsv(c[0], c[1], c[2]);
    hsv.s = gamma * flir01 + (1 - gamma) * hsv.s;
    expect_pixel(out, u, v, hsv_to_rgb(hsv));
  }
  // Hand value for (0,0): S = 150/200 = 0.75 -> 0.6 * 0.75 = 0.45; V = 200, H = 20 deg:
  // C = 90, X = 30, m = 110 -> (200, 140, 110).
  expect_pixel(out, 0, 0, {200, 140, 110});
  // Gray pixel (0,1) keeps its gray: no hue to saturate.
  expect_pixel(out, 0, 1, {60, 60, 60});
}

TEST(HsvFusion, FlirIsNormalisedOverItsRange) {
  Fixture f;
  f.flir = (cv::Mat_<std::uint16_t>(2, 2) << 1000, 1500, 3000, 1200);  // 16-bit: F[0,255] = 255 (F - 1000) / 2000
  const cv::Mat out = fuse_hsv(f.color, f.flir, f.map, HsvMode::value, 1.0);
  expect_pixel(out, 1, 0, {20 * 63.75 / 180, 63.75, 90 * 63.75 / 180});
}

TEST(HsvFusion, UnmappedPixelsPassThrough) {
  Fixture f;
  f.map.target_index = {-1, -1, -1, -1};
  const cv::Mat out = fuse_hsv(f.color, f.flir, f.map, HsvMode::value, 0.4);
  EXPECT_EQ(cv::norm(out, f.color, cv::NORM_INF), 0.0);
}

TEST(HsvFusion, RejectsMismatchedInputs) {
  Fixture f;
  EXPECT_THROW(fuse_hsv(cv::Mat(3, 3, CV_8UC3), f.flir, f.map, HsvMode::value), InputError);
  EXPECT_THROW(fuse_hsv(f.color, cv::Mat(2, 2, CV_32F), f.map, HsvMode::value), InputError);
  EXPECT_THROW(fuse_hsv(f.color, f.flir, f.map, HsvMode::value, 1.5), InputError);
}

}  // namespace
}  // namespace mv
