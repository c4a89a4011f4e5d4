// fuzz/fuzz_opencalib.cc: the OpenCalib calibration readers (io/opencalib_scene.h) on an
// arbitrary JSON file. The first byte picks which file it stands for (even: the camera
// intrinsics, odd: the lidar-to-camera extrinsic); the other is a good one, beside a
// one-point KITTI sweep and a 16 x 8 image, so a good input writes a scene.
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <string>

#include <opencv2/core/mat.hpp>

#include "fuzz/fuzz_support.h"
#include "io/opencalib_scene.h"
#include "sensor/image.h"

namespace {
const char* kIntrinsics =
    R"({"cam-intrinsic": {"param": {"img_dist_w": 16, "img_dist_h": 8,)"
    R"( "cam_K": {"rows": 3, "cols": 3, "data": [[20, 0, 7.5], [0, 20, 3.5], [0, 0, 1]]},)"
    R"( "cam_dist": {"rows": 1, "cols": 4, "data": [[-0.1, 0.01, 0.001, -0.002]]}}}})";
const char* kExtrinsic =
    R"({"lidar-to-cam-extrinsic": {"param": {"sensor_calib": {"rows": 4, "cols": 4,)"
    R"( "data": [[0, -1, 0, 0], [0, 0, -1, -0.3], [1, 0, 0, -0.5], [0, 0, 0, 1]]}}}})";
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const std::string dir = mv_fuzz::temp_dir();
  static const bool files = [&] {
    const float point[4] = {5, 0.5f, -0.2f, 0.3f};
    std::ofstream(dir + "/sweep.bin", std::ios::binary).write(reinterpret_cast<const char*>(point), sizeof point);
    mv::save_image(dir + "/cam.png", cv::Mat(8, 16, CV_8UC3, cv::Scalar(90, 120, 150)));
    std::ofstream(dir + "/intrinsics.json") << kIntrinsics;
    std::ofstream(dir + "/extrinsic.json") << kExtrinsic;
    return true;
  }();
  (void)files;
  const bool intrinsics = data[0] % 2 == 0;
  const std::string input = mv_fuzz::write_input(data + 1, size - 1, "input.json");
  mv::CloudCameraFiles f{dir + "/sweep.bin", dir + "/cam.png", intrinsics ? input : dir + "/intrinsics.json",
                         intrinsics ? dir + "/extrinsic.json" : input};
  try {
    (void)mv::import_cloud_with_camera(f, dir + "/scene.yaml");
    mv_fuzz::accepted("opencalib");
  } catch (const mv::InputError& e) {
    mv_fuzz::rejected(e);
  }
  return 0;
}
