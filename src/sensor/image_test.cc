#include "sensor/image.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "geometry/error.h"
#include "sensor/test_files.h"

namespace mv {
namespace {
using testing_files::catch_input_error;

using testing_files::ScratchDir;

// An RGB test card whose every pixel differs: R = 4u, G = 3v, B = u + v.
cv::Mat rgb_card(int w, int h) {
  cv::Mat m(h, w, CV_8UC3);
  for (int v = 0; v < h; ++v)
    for (int u = 0; u < w; ++u) m.at<cv::Vec3b>(v, u) = cv::Vec3b(4 * u, 3 * v, u + v);
  return m;
}

TEST(Image, ColorRoundTripKeepsRgbAndWritesBgrOnDisk) {
  ScratchDir dir;
  const std::string path = dir.file("card.png");
  const cv::Mat card = rgb_card(40, 30);
  save_image(path, card);
  const cv::Mat back = load_image(path, SensorKind::color, 40, 30);
  ASSERT_EQ(back.type(), CV_8UC3);
  EXPECT_EQ(cv::norm(back, card, cv::NORM_INF), 0.0);
  // Other programs read the file as a normal PNG: pixel (10, 5) is R 40, G 15, B 15.
  const cv::Mat bgr = cv::imread(path, cv::IMREAD_COLOR);
  EXPECT_EQ(bgr.at<cv::Vec3b>(5, 10), cv::Vec3b(15, 15, 40));
}

TEST(Image, GreyFileLoadedAsColorIsExpandedToRgb) {
  ScratchDir dir;
  cv::Mat grey(8, 6, CV_8UC1);
  for (int v = 0; v < 8; ++v)
    for (int u = 0; u < 6; ++u) grey.at<std::uint8_t>(v, u) = static_cast<std::uint8_t>(10 * u + v);
  save_image(dir.file("g.png"), grey);
  const cv::Mat rgb = load_image(dir.file("g.png"), SensorKind::color, 6, 8);
  ASSERT_EQ(rgb.type(), CV_8UC3);
  EXPECT_EQ(rgb.at<cv::Vec3b>(3, 4), cv::Vec3b(43, 43, 43));
}

TEST(Image, ColorFileLoadedAsThermalBecomesLuma) {
  ScratchDir dir;
  cv::Mat rgb(2, 2, CV_8UC3, cv::Scalar(200, 100, 50));  // R, G, B
  save_image(dir.file("c.png"), rgb);
  const cv::Mat grey = load_image(dir.file("c.png"), SensorKind::thermal, 2, 2);
  ASSERT_EQ(grey.type(), CV_8UC1);
  // ITU-R 601: 0.299 * 200 + 0.587 * 100 + 0.114 * 50 = 124.2.
  EXPECT_EQ(grey.at<std::uint8_t>(1, 1), 124);
}

TEST(Image, SixteenBitThermalIsKept) {
  ScratchDir dir;
  cv::Mat t(3, 5, CV_16UC1);
  for (int i = 0; i < 15; ++i) t.at<std::uint16_t>(i / 5, i % 5) = static_cast<std::uint16_t>(4000 * i + 7);
  save_image(dir.file("t.png"), t);
  const cv::Mat back = load_image(dir.file("t.png"), SensorKind::thermal, 5, 3);
  ASSERT_EQ(back.type(), CV_16UC1);
  EXPECT_EQ(cv::norm(back, t, cv::NORM_INF), 0.0);
}

TEST(Image, SixteenBitColorIsScaledToEightBits) {
  ScratchDir dir;
  cv::Mat c(1, 2, CV_16UC3);
  c.at<cv::Vec3w>(0, 0) = cv::Vec3w(65535, 257 * 100, 0);
  c.at<cv::Vec3w>(0, 1) = cv::Vec3w(257 * 7, 257 * 8, 257 * 9);
  save_image(dir.file("c16.png"), c);
  const cv::Mat back = load_image(dir.file("c16.png"), SensorKind::color, 2, 1);
  ASSERT_EQ(back.type(), CV_8UC3);
  EXPECT_EQ(back.at<cv::Vec3b>(0, 0), cv::Vec3b(255, 100, 0));
  EXPECT_EQ(back.at<cv::Vec3b>(0, 1), cv::Vec3b(7, 8, 9));
}

TEST(Image, WrongSizeNamesBothSizes) {
  ScratchDir dir;
  const std::string path = dir.file("small.png");
  save_image(path, rgb_card(640, 480));
  const InputError e = catch_input_error([&] { load_image(path, SensorKind::color, 720, 480); });
  EXPECT_EQ(e.file(), path);
  EXPECT_EQ(e.problem(), "image is 640x480 but the intrinsics say 720x480");
}

TEST(Image, BadFilesThrowNamingTheFile) {
  ScratchDir dir;
  const std::string missing = dir.file("missing.png");
  EXPECT_EQ(catch_input_error([&] { load_image(missing, SensorKind::color, 1, 1); }).file(), missing);

  const std::string folder = dir.file("folder.png");
  std::filesystem::create_directory(folder);
  EXPECT_EQ(catch_input_error([&] { load_image(folder, SensorKind::color, 1, 1); }).file(), folder);

  const std::string empty = dir.file("empty.png");
  testing_files::write_bytes(empty, "");
  EXPECT_EQ(catch_input_error([&] { load_image(empty, SensorKind::color, 1, 1); }).file(), empty);

  const std::string garbage = dir.file("garbage.png");
  testing_files::write_bytes(garbage, "this is not an image at all");
  EXPECT_EQ(catch_input_error([&] { load_image(garbage, SensorKind::thermal, 1, 1); }).file(), garbage);
}

TEST(Image, TruncatedPngAndJpegAreRejected) {
  ScratchDir dir;
  for (const char* name : {"cut.png", "cut.jpg"}) {
    const std::string path = dir.file(name);
    save_image(path, rgb_card(64, 48));
    ASSERT_NO_THROW(load_image(path, SensorKind::color, 64, 48));
    for (double fraction : {0.95, 0.6, 0.2}) {
      const std::string cut = dir.file(std::string("f") + std::to_string(fraction) + name);
      std::filesystem::copy_file(path, cut);
      testing_files::truncate_file(cut, fraction);
      const InputError e = catch_input_error([&] { load_image(cut, SensorKind::color, 64, 48); });
      EXPECT_EQ(e.file(), cut);
    }
  }
}

TEST(Image, SaveRejectsWhatItCannotWrite) {
  ScratchDir dir;
  EXPECT_THROW(save_image(dir.file("empty.png"), cv::Mat()), InputError);
  EXPECT_THROW(save_image(dir.file("card.xyz"), rgb_card(4, 4)), InputError);
  EXPECT_THROW(save_image(dir.file("deep.jpg"), cv::Mat(4, 4, CV_16UC1, cv::Scalar(1000))), InputError);
  EXPECT_THROW(save_image(dir.file("float.png"), cv::Mat(4, 4, CV_32FC1, cv::Scalar(1.0))), InputError);
  EXPECT_THROW(save_image(dir.file("no_such_dir/card.png"), rgb_card(4, 4)), InputError);
  EXPECT_FALSE(std::filesystem::exists(dir.file("deep.jpg")));
}

TEST(Image, FailedSaveLeavesTheOldFile) {
  ScratchDir dir;
  const std::string path = dir.file("keep.tif");
  save_image(path, rgb_card(5, 5));
  const std::string before = testing_files::bytes_of(path);
  EXPECT_THROW(save_image(path, cv::Mat(5, 5, CV_8UC2)), InputError);
  EXPECT_EQ(testing_files::bytes_of(path), before);
}

TEST(Image, RealThermalAndColorFilesFromSharedData) {
  const std::filesystem::path shared(MODELVIEW_SHARED_DIR);
  const std::string lwir = (shared / "data/tno-vis-ir/tank/LWIR.tif").string();
  const std::string rgb = (shared / "data/open3d-rgbd/RGBD/color/00000.jpg").string();
  if (!std::filesystem::exists(lwir) || !std::filesystem::exists(rgb)) GTEST_SKIP() << "shared data absent";
  // TNO's thermal frame is stored as 472x354 RGB; as thermal it becomes its grey.
  const cv::Mat thermal = load_image(lwir, SensorKind::thermal, 472, 354);
  ASSERT_EQ(thermal.type(), CV_8UC1);
  const cv::Mat reference = cv::imread(lwir, cv::IMREAD_GRAYSCALE);
  EXPECT_LE(cv::norm(thermal, reference, cv::NORM_INF), 1.0);
  EXPECT_GT(cv::norm(thermal, cv::NORM_INF), 50.0);  // a real picture, not a flat field

  const cv::Mat color = load_image(rgb, SensorKind::color, 640, 480);
  ASSERT_EQ(color.type(), CV_8UC3);
  cv::Mat bgr = cv::imread(rgb, cv::IMREAD_COLOR), expected;
  cv::cvtColor(bgr, expected, cv::COLOR_BGR2RGB);
  EXPECT_EQ(cv::norm(color, expected, cv::NORM_INF), 0.0);
  EXPECT_THROW(load_image(rgb, SensorKind::color, 720, 480), InputError);
}

}  // namespace
}  // namespace mv

namespace mv {
namespace {
using testing_files::catch_input_error;
using testing_files::ScratchDir;

// Every format the header reader knows, encoded by OpenCV (an independent writer):
// the header gives the size the image was made with, without decoding.
TEST(ImageHeader, GivesTheSizeOfEveryKnownFormatWithoutDecoding) {
  for (const char* ext : {".png", ".jpg", ".bmp", ".pgm", ".ppm", ".tif"}) {
    SCOPED_TRACE(ext);
    const bool grey = std::string(ext) == ".pgm";
    const cv::Mat image(23, 37, grey ? CV_8UC1 : CV_8UC3, cv::Scalar::all(90));
    std::vector<unsigned char> bytes;
    ASSERT_TRUE(cv::imencode(ext, image, bytes));
    const auto size = image_header_size(std::string_view(reinterpret_cast<const char*>(bytes.data()), bytes.size()));
    ASSERT_TRUE(size.has_value());
    EXPECT_EQ(size->width, 37);
    EXPECT_EQ(size->height, 23);
  }
  EXPECT_FALSE(image_header_size("GIF89a....").has_value());
  EXPECT_FALSE(image_header_size("\x89PNG\r\n\x1a\n\0\0").has_value());  // cut short
  // PNM with a comment between the tokens (Netpbm allows it).
  const auto pnm = image_header_size("P5\n# made by hand\n640 480\n255\n");
  ASSERT_TRUE(pnm.has_value());
  EXPECT_EQ(pnm->width, 640);
  EXPECT_EQ(pnm->height, 480);
}

// A file that declares 32768 x 32768 (a 4.3 GB decode) but holds a few bytes is refused
// from its header: the message gives the declared size, and nothing is decoded.
TEST(ImageHeader, AnImageBombIsRefusedBeforeDecoding) {
  ScratchDir dir;
  std::string png = "\x89PNG\r\n\x1a\n";
  png += std::string("\0\0\0\x0dIHDR\0\0\x80\0\0\0\x80\0\x08\x06\0\0\0\0\0\0\0", 25);
  png += std::string("\0\0\0\0IEND\xae\x42\x60\x82", 12);
  const std::string path = dir.file("bomb.png");
  std::ofstream(path, std::ios::binary) << png;
  const InputError expected_size = catch_input_error([&] { load_image(path, SensorKind::color, 720, 480); });
  EXPECT_EQ(expected_size.problem(), "image is 32768x32768 but the intrinsics say 720x480");
  const InputError too_large = catch_input_error([&] { read_image_file(path); });
  EXPECT_NE(too_large.problem().find("larger than this reader accepts"), std::string::npos) << too_large.problem();
}

}  // namespace
}  // namespace mv
