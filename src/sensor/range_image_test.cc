#include "sensor/range_image.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <limits>
#include <opencv2/imgcodecs.hpp>
#include <random>

#include "geometry/error.h"
#include "sensor/image.h"
#include "sensor/test_files.h"

namespace mv {
namespace {
using testing_files::catch_input_error;

using testing_files::ScratchDir;
constexpr float kNoReturn = std::numeric_limits<float>::quiet_NaN();
// Paper §3.2: 1074 ft at 0.3048 m per foot.
constexpr double kMaxRangeM = 327.3552;
constexpr double kMetresPerCount = kMaxRangeM / 4095.0;

void write_counts(const std::string& path, const cv::Mat& counts) { ASSERT_TRUE(cv::imwrite(path, counts)); }

TEST(RangeUnits, RawCountsFollowSection32) {
  const RangeUnits units;
  EXPECT_NEAR(units.max_range_m, kMaxRangeM, 1e-12);
  EXPECT_EQ(units.max_raw, 4095);
  EXPECT_NEAR(raw_to_range(4095, units), kMaxRangeM, 1e-12);
  EXPECT_EQ(range_to_raw(kMaxRangeM, units), 4095);
  // 1000 counts = 1000 * 1074 / 4095 ft = 262.271 ft = 79.9402 m.
  EXPECT_NEAR(raw_to_range(1000, units), 1000.0 * 1074.0 / 4095.0 * 0.3048, 1e-12);
  EXPECT_EQ(range_to_raw(1000.0 * kMetresPerCount, units), 1000);
  EXPECT_TRUE(std::isnan(raw_to_range(0, units)));
  EXPECT_EQ(range_to_raw(std::nan(""), units), 0);
  EXPECT_EQ(range_to_raw(0.0, units), 0);
  EXPECT_EQ(range_to_raw(kMaxRangeM + kMetresPerCount, units), 0);  // beyond the maximum: no return
  EXPECT_EQ(range_to_raw(std::numeric_limits<double>::infinity(), units), 0);
  EXPECT_EQ(range_to_raw(0.01, units), 1);  // a return stays a return
  EXPECT_THROW(raw_to_range(4096, units), InputError);
  EXPECT_THROW(range_to_raw(-1.0, units), InputError);
}

TEST(RangeUnits, MillimetresAndInvalidUnits) {
  RangeUnits mm;
  mm.encoding = RangeUnits::Encoding::millimetres;
  EXPECT_NEAR(raw_to_range(1234, mm), 1.234, 1e-12);
  EXPECT_EQ(range_to_raw(1.2344, mm), 1234);
  EXPECT_EQ(range_to_raw(65.5349, mm), 65535);
  EXPECT_EQ(range_to_raw(65.5356, mm), 0);
  EXPECT_EQ(range_to_raw(65.6, mm), 0);
  EXPECT_NEAR(raw_to_range(65535, mm), 65.535, 1e-12);

  RangeUnits bad;
  bad.max_raw = 0;
  EXPECT_THROW(raw_to_range(1, bad), InputError);
  bad = RangeUnits{};
  bad.max_range_m = -3;
  EXPECT_THROW(range_to_raw(1, bad), InputError);
}

TEST(RangeImage, AccessorsAndNoReturns) {
  RangeImage r = RangeImage::no_returns(3, 2);
  ASSERT_EQ(r.range_m.size(), 6u);
  EXPECT_EQ(r.return_count(), 0u);
  r.range_m[1 * 3 + 2] = 42.5f;  // u = 2, v = 1
  EXPECT_EQ(r.at(2, 1), 42.5f);
  EXPECT_TRUE(r.has_return(2, 1));
  EXPECT_FALSE(r.has_return(1, 0));
  EXPECT_EQ(r.return_count(), 1u);
  EXPECT_THROW(r.at(3, 0), std::out_of_range);
  EXPECT_THROW(r.at(0, -1), std::out_of_range);
}

TEST(RangeImage, SaveLoadRoundTripWithinHalfACount) {
  ScratchDir dir;
  const std::string path = dir.file("ladar.png");
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> range(0.5, kMaxRangeM - 0.01);
  RangeImage r = RangeImage::no_returns(120, 24);
  for (float& x : r.range_m) x = static_cast<float>(range(rng));
  for (int i = 0; i < 120 * 24; i += 7) r.range_m[i] = kNoReturn;
  const std::size_t returns = r.return_count();
  save_range_image(path, r, RangeUnits{});

  const RangeImage back = load_range_image(path, RangeUnits{}, 120, 24);
  ASSERT_EQ(back.width, 120);
  ASSERT_EQ(back.height, 24);
  EXPECT_EQ(back.return_count(), returns);
  for (std::size_t i = 0; i < r.range_m.size(); ++i) {
    if (std::isnan(r.range_m[i])) {
      ASSERT_TRUE(std::isnan(back.range_m[i])) << i;
    } else {
      ASSERT_LE(std::abs(back.range_m[i] - r.range_m[i]), 0.5 * kMetresPerCount + 1e-4) << i;
    }
  }
  // The file holds raw counts, readable by anything: count = round(range / (1074 ft / 4095)).
  const cv::Mat counts = cv::imread(path, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(counts.type(), CV_16UC1);
  EXPECT_EQ(counts.at<std::uint16_t>(0, 1), static_cast<std::uint16_t>(std::lround(r.range_m[1] / kMetresPerCount)));
  EXPECT_EQ(counts.at<std::uint16_t>(0, 0), 0);  // index 0 was a no-return
}

TEST(RangeImage, MillimetreRoundTrip) {
  ScratchDir dir;
  RangeUnits mm;
  mm.encoding = RangeUnits::Encoding::millimetres;
  RangeImage r = RangeImage::no_returns(4, 1);
  r.range_m = {1.2344f, kNoReturn, 70.0f, 0.0f};
  save_range_image(dir.file("mm.png"), r, mm);
  const RangeImage back = load_range_image(dir.file("mm.png"), mm, 4, 1);
  EXPECT_NEAR(back.at(0, 0), 1.234, 1e-6);
  EXPECT_FALSE(back.has_return(1, 0));
  EXPECT_FALSE(back.has_return(2, 0));  // beyond 65.535 m
  EXPECT_FALSE(back.has_return(3, 0));
}

TEST(RangeImage, BadFilesThrowNamingTheFile) {
  ScratchDir dir;
  const RangeUnits units;

  const std::string good = dir.file("good.png");
  write_counts(good, cv::Mat(24, 120, CV_16UC1, cv::Scalar(100)));
  ASSERT_EQ(load_range_image(good, units, 120, 24).return_count(), 120u * 24u);
  InputError e = catch_input_error([&] { load_range_image(good, units, 128, 24); });
  EXPECT_EQ(e.file(), good);
  EXPECT_EQ(e.problem(), "image is 120x24 but the intrinsics say 128x24");

  const std::string eight = dir.file("eight.png");
  write_counts(eight, cv::Mat(24, 120, CV_8UC1, cv::Scalar(100)));
  e = catch_input_error([&] { load_range_image(eight, units, 120, 24); });
  EXPECT_EQ(e.file(), eight);
  EXPECT_NE(e.problem().find("16-bit"), std::string::npos);

  const std::string too_big = dir.file("too_big.png");
  cv::Mat counts(24, 120, CV_16UC1, cv::Scalar(100));
  counts.at<std::uint16_t>(5, 7) = 4200;
  write_counts(too_big, counts);
  e = catch_input_error([&] { load_range_image(too_big, units, 120, 24); });
  EXPECT_EQ(e.file(), too_big);
  EXPECT_EQ(e.problem(), "pixel (7, 5): count 4200 above max_raw 4095");

  const std::string cut = dir.file("cut.png");
  std::filesystem::copy_file(good, cut);
  testing_files::truncate_file(cut, 0.7);
  EXPECT_EQ(catch_input_error([&] { load_range_image(cut, units, 120, 24); }).file(), cut);

  const std::string missing = dir.file("missing.png");
  EXPECT_EQ(catch_input_error([&] { load_range_image(missing, units, 120, 24); }).file(), missing);
}

TEST(RangeImage, SaveRejectsInconsistentImages) {
  ScratchDir dir;
  RangeImage r = RangeImage::no_returns(3, 3);
  r.range_m.pop_back();
  EXPECT_THROW(save_range_image(dir.file("short.png"), r, RangeUnits{}), InputError);
  r = RangeImage::no_returns(3, 3);
  r.range_m[4] = -2.0f;
  const InputError e = catch_input_error([&] { save_range_image(dir.file("neg.png"), r, RangeUnits{}); });
  EXPECT_NE(e.problem().find("pixel (1, 1)"), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir.file("neg.png")));
  EXPECT_THROW(save_range_image(dir.file("empty.png"), RangeImage{}, RangeUnits{}), InputError);
}

TEST(RangeImage, RealDepthFileInMillimetres) {
  const std::string path = std::string(MODELVIEW_SHARED_DIR) + "/data/open3d-rgbd/RGBD/depth/00000.png";
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data absent";
  RangeUnits mm;
  mm.encoding = RangeUnits::Encoding::millimetres;
  const RangeImage r = load_range_image(path, mm, 640, 480);
  const cv::Mat raw = cv::imread(path, cv::IMREAD_UNCHANGED);
  ASSERT_EQ(raw.type(), CV_16UC1);
  EXPECT_EQ(r.return_count(), static_cast<std::size_t>(cv::countNonZero(raw)));
  EXPECT_GT(r.return_count(), 640u * 480u / 2);  // an indoor scene: most pixels return
  for (int v = 0; v < 480; v += 37)
    for (int u = 0; u < 640; u += 41) {
      const std::uint16_t mm_value = raw.at<std::uint16_t>(v, u);
      if (mm_value == 0) {
        EXPECT_FALSE(r.has_return(u, v));
      } else {
        EXPECT_NEAR(r.at(u, v), mm_value / 1000.0, 1e-5);
      }
    }
}

}  // namespace
}  // namespace mv
