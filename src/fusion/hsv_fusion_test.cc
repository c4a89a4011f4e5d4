#include "fusion/hsv_fusion.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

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

// Eq 20 / 21 for one pixel by hand in doubles, with the documented choices: a pixel
// mapping outside the FLIR is unchanged, a gray pixel is unchanged in saturation mode.
cv::Vec3d expected_fusion(const cv::Vec3b& c, double flir01, bool mapped, HsvMode mode, double gamma) {
  if (!mapped) return {double(c[0]), double(c[1]), double(c[2])};
  Hsv hsv = rgb_to_hsv(c[0], c[1], c[2]);
  if (mode == HsvMode::value) {
    hsv.v = gamma * 255 * flir01 + (1 - gamma) * hsv.v;
  } else {
    if (hsv.s == 0) return {double(c[0]), double(c[1]), double(c[2])};
    hsv.s = gamma * flir01 + (1 - gamma) * hsv.s;
  }
  return hsv_to_rgb(hsv);
}

// Images wide enough for the vectorised kernel (32 pixels a step) plus a remainder, with
// every kind of pixel: random colors, black, grays, one-level chroma, saturated.
cv::Mat test_color(int width, int height) {
  cv::Mat color(height, width, CV_8UC3);
  cv::RNG rng(7);
  rng.fill(color, cv::RNG::UNIFORM, 0, 256);
  const cv::Vec3b specials[] = {{0, 0, 0}, {255, 255, 255}, {60, 60, 60}, {1, 0, 0}, {255, 254, 254},
                                {0, 0, 255}, {255, 0, 128}, {1, 1, 1}, {200, 201, 200}, {3, 2, 1}};
  for (int v = 0; v < height; ++v)
    for (int u = (v * 5) % 4; u < width; u += 4) color.at<cv::Vec3b>(v, u) = specials[(u + v) % 10];
  return color;
}

void expect_matches_hand_values(const cv::Mat& color, const cv::Mat& flir, const PixelMap& map, HsvMode mode, double gamma) {
  double lo = 0, hi = 0;
  cv::minMaxLoc(flir, &lo, &hi);
  cv::Mat flir_d;
  flir.convertTo(flir_d, CV_64F);
  const cv::Mat out = fuse_hsv(color, flir, map, mode, gamma);
  ASSERT_EQ(out.type(), CV_8UC3);
  int mapped_count = 0;
  for (int v = 0; v < map.height; ++v)
    for (int u = 0; u < map.width; ++u) {
      const std::int32_t t = map.at(u, v);
      const double f01 = t < 0 || hi == lo ? 0.0 : (flir_d.at<double>(t / map.target_width, t % map.target_width) - lo) / (hi - lo);
      mapped_count += t >= 0;
      const cv::Vec3d e = expected_fusion(color.at<cv::Vec3b>(v, u), f01, t >= 0, mode, gamma);
      const cv::Vec3b got = out.at<cv::Vec3b>(v, u);
      for (int ch = 0; ch < 3; ++ch) {
        if (t < 0) {
          ASSERT_EQ(got[ch], e[ch]) << "unmapped pixel (" << u << "," << v << ") ch " << ch;
        }
        ASSERT_NEAR(got[ch], e[ch], 0.51) << to_string(mode) << " pixel (" << u << "," << v << ") ch " << ch;
      }
    }
  EXPECT_GT(mapped_count, map.width * map.height / 3);
}

// A general (per-pixel) map of a w x h image into a tw x th FLIR, with scattered holes,
// a row outside the FLIR, a row with one mapped pixel, rows with long unmapped runs at
// both ends, and the FLIR's first and last samples.
PixelMap scattered_map(int w, int h, int tw, int th) {
  PixelMap m;
  m.width = w, m.height = h, m.target_width = tw, m.target_height = th;
  cv::RNG rng(3);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) {
      const bool hole = v == 1 ? u != 50 : (v % 3 == 2 && (u < 37 || u >= w - 20)) || rng.uniform(0, 6) == 0;
      m.target_index.push_back(hole ? -1 : rng.uniform(0, tw * th));
    }
  m.target_index[3] = 0;
  m.target_index[4] = tw * th - 1;
  m.target_index[static_cast<std::size_t>(w) * h - 1] = tw * th - 1;
  std::fill(m.target_index.begin() + 2 * w, m.target_index.begin() + 3 * w, -1);
  return m;
}

// A separable map with unmapped rows and columns at both ends and a hole inside.
PixelMap separable_map(int w, int h, int tw, int th) {
  PixelMap m;
  m.width = w, m.height = h, m.target_width = tw, m.target_height = th;
  m.separable = true;
  for (int u = 0; u < w; ++u) m.column.push_back(u < 5 || u >= w - 3 || u == 40 ? -1 : (u * 7) % tw);
  for (int v = 0; v < h; ++v) m.row_offset.push_back(v == 0 || v == h - 1 ? -1 : (v / 2 % th) * tw);
  return m;
}

TEST(HsvFusion, WideImagesMatchEquations20And21) {
  const int w = 109, h = 9, tw = 23, th = 11;  // 109 = 3 x 32 + 13: vector steps and a remainder
  const cv::Mat color = test_color(w, h);
  cv::Mat flir8(th, tw, CV_8UC1), flir16(th, tw, CV_16UC1);
  cv::RNG rng(11);
  rng.fill(flir8, cv::RNG::UNIFORM, 20, 231);
  rng.fill(flir16, cv::RNG::UNIFORM, 900, 40001);
  for (const PixelMap& map : {scattered_map(w, h, tw, th), separable_map(w, h, tw, th)})
    for (const cv::Mat& flir : {flir8, flir16})
      for (HsvMode mode : {HsvMode::value, HsvMode::saturation})
        for (double gamma : {0.4, 0.0, 1.0}) {
          SCOPED_TRACE(std::string(map.separable ? "separable" : "per-pixel") + (flir.depth() == CV_8U ? " 8-bit " : " 16-bit ") +
                       to_string(mode) + " gamma " + std::to_string(gamma));
          expect_matches_hand_values(color, flir, map, mode, gamma);
        }
}

// The portable scalar kernels (CPUs without AVX2) give the same bits as the vector ones.
TEST(HsvFusion, ScalarAndVectorKernelsAgree) {
  const int w = 109, h = 9, tw = 23, th = 11;
  const cv::Mat color = test_color(w, h);
  cv::Mat flir8(th, tw, CV_8UC1), flir16(th, tw, CV_16UC1);
  cv::RNG rng(5);
  rng.fill(flir8, cv::RNG::UNIFORM, 0, 256);
  rng.fill(flir16, cv::RNG::UNIFORM, 0, 65536);
  for (const PixelMap& map : {scattered_map(w, h, tw, th), separable_map(w, h, tw, th)})
    for (const cv::Mat& flir : {flir8, flir16})
      for (HsvMode mode : {HsvMode::value, HsvMode::saturation}) {
        hsv_fusion_use_simd(false);
        const cv::Mat scalar = fuse_hsv(color, flir, map, mode, 0.4);
        hsv_fusion_use_simd(true);
        const cv::Mat vector = fuse_hsv(color, flir, map, mode, 0.4);
        EXPECT_EQ(cv::norm(scalar, vector, cv::NORM_INF), 0.0) << (map.separable ? "separable " : "per-pixel ") << to_string(mode);
        hsv_fusion_use_simd(false);
        expect_matches_hand_values(color, flir, map, mode, 0.4);
        hsv_fusion_use_simd(true);
      }
}

TEST(HsvFusion, SixteenBitSaturationByHand) {
  Fixture f;
  f.flir = (cv::Mat_<std::uint16_t>(2, 2) << 1000, 1500, 3000, 1200);  // F[0,1] = (F - 1000) / 2000
  const cv::Mat out = fuse_hsv(f.color, f.flir, f.map, HsvMode::saturation, 0.4);
  // (1,0) = (20, 180, 90), F[0,1] = 0.25: S = 160/180 -> 0.4 * 0.25 + 0.6 * 160/180 = 0.63333;
  // V = 180 fixed, each channel moves to V - (V - c) O_s / I_s with O_s / I_s = 0.63333 * 180/160.
  const double k = (0.1 + 0.6 * 160.0 / 180) * 180.0 / 160;
  expect_pixel(out, 1, 0, {180 - 160 * k, 180, 180 - 90 * k});
  // (0,0) maps to the FLIR minimum: S scaled by 1 - gamma, (200, 100, 50) -> (200, 140, 110).
  expect_pixel(out, 0, 0, {200, 140, 110});
}

TEST(HsvFusion, ConstantFlirNormalisesToZero) {
  Fixture f;
  f.flir = cv::Mat(2, 2, CV_8UC1, cv::Scalar(77));
  const cv::Mat out = fuse_hsv(f.color, f.flir, f.map, HsvMode::value, 0.4);
  expect_pixel(out, 1, 0, {20 * 0.6, 180 * 0.6, 90 * 0.6});
}

TEST(HsvFusion, RejectsMismatchedInputs) {
  Fixture f;
  EXPECT_THROW(fuse_hsv(cv::Mat(3, 3, CV_8UC3), f.flir, f.map, HsvMode::value), InputError);
  EXPECT_THROW(fuse_hsv(f.color, cv::Mat(2, 2, CV_32F), f.map, HsvMode::value), InputError);
  EXPECT_THROW(fuse_hsv(f.color, f.flir, f.map, HsvMode::value, 1.5), InputError);
}

}  // namespace
}  // namespace mv
