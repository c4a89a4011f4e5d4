// fuzz/fuzz_ms2.cc: MS2's calibration dump (io/ms2_scene.h) on arbitrary text, read as
// the calibration of a frame whose images (a 16 x 8 colour, an 8 x 4 16-bit thermal)
// exist, so a good dump writes a scene.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>

#include <opencv2/core/mat.hpp>

#include "fuzz/fuzz_support.h"
#include "io/ms2_scene.h"
#include "sensor/image.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string dir = mv_fuzz::temp_dir();
  static const bool files = [&] {
    std::filesystem::create_directories(dir + "/left");
    mv::save_image(dir + "/left/000000_rgb.png", cv::Mat(8, 16, CV_8UC3, cv::Scalar(90, 120, 150)));
    mv::save_image(dir + "/left/000000_thr.png", cv::Mat(4, 8, CV_16UC1, cv::Scalar(4000)));
    return true;
  }();
  (void)files;
  const std::string calib = mv_fuzz::write_input(data, size, "calib.txt");
  try {
    (void)mv::import_ms2_frame(mv::Ms2Frame{dir, "000000", "left", calib}, dir + "/scene.yaml");
    mv_fuzz::accepted("ms2");
  } catch (const mv::InputError& e) {
    mv_fuzz::rejected(e);
  }
  return 0;
}
