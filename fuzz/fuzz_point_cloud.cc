// fuzz/fuzz_point_cloud.cc: the point cloud readers (sensor/point_cloud_io.h) on arbitrary
// bytes. The first byte picks the reader (PCD, KITTI .bin, nuScenes .pcd.bin, PLY); the rest
// is the file. A cloud it accepts must have per-point fields of its own length, and go
// onto a spherical range image.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "fuzz/fuzz_support.h"
#include "sensor/point_cloud_io.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  if (size == 0) return 0;
  const mv::CloudFormat formats[] = {mv::CloudFormat::pcd, mv::CloudFormat::kitti_bin, mv::CloudFormat::nuscenes_bin,
                                     mv::CloudFormat::ply};
  const mv::CloudFormat format = formats[data[0] % 4];
  const std::string_view bytes(reinterpret_cast<const char*>(data + 1), size - 1);
  mv::CloudReadOptions options;
  options.max_points = 1'000'000;  // within libFuzzer's memory limit
  try {
    const mv::PointCloud cloud = format == mv::CloudFormat::pcd   ? mv::parse_pcd(bytes, "fuzz.pcd", options)
                                 : format == mv::CloudFormat::ply ? mv::parse_ply_points(bytes, "fuzz.ply", options)
                                                                  : mv::parse_float_records(bytes, "fuzz.bin", format, options);
    cloud.check_fields("fuzz");
    const mv::SpinningLidar lidar = mv::SpinningLidar::full_turn(mv::SpinningLidar::even_beams(32, 10, -30), 64);
    (void)mv::to_spherical_image(cloud, lidar, true);
    mv_fuzz::accepted("point cloud");
  } catch (const mv::InputError& e) {
    mv_fuzz::rejected(e);
  }
  return 0;
}
