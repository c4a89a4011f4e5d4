// fuzz/fuzz_nuscenes.cc: the nuScenes sample info reader (io/nuscenes_scene.h) on an
// arbitrary info file, beside a one-point sweep (sweep.pcd.bin) and a 16 x 8 image
// (cam.png) that an info file may name, so a well-formed one goes all the way to a
// written scene.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <opencv2/core/mat.hpp>

#include "fuzz/fuzz_support.h"
#include "io/nuscenes_scene.h"
#include "sensor/image.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string dir = mv_fuzz::temp_dir();
  static const bool files = [&] {
    const float point[5] = {5, 1, 0.5f, 30, 7};
    std::ofstream(dir + "/sweep.pcd.bin", std::ios::binary).write(reinterpret_cast<const char*>(point), sizeof point);
    mv::save_image(dir + "/cam.png", cv::Mat(8, 16, CV_8UC3, cv::Scalar(90, 120, 150)));
    std::filesystem::create_directories(dir + "/out");
    return true;
  }();
  (void)files;
  const std::string info = mv_fuzz::write_input(data, size, "info.json");
  try {
    (void)mv::nuscenes_boxes(info);
    (void)mv::import_nuscenes_sample(info, dir + "/out/scene.yaml");
    mv_fuzz::accepted("nuscenes");
  } catch (const mv::InputError& e) {
    mv_fuzz::rejected(e);
  }
  return 0;
}
