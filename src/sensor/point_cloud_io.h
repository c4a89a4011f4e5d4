// sensor/point_cloud_io.h
// Point cloud files into sensor/point_cloud.h's PointCloud:
//  - PCD (Point Cloud Library) v0.7: DATA ascii, binary and binary_compressed (LZF,
//    through Debian's liblzf); fields x y z required, intensity (or i, reflectance),
//    ring and timestamp (or time, t) read when present, other fields skipped;
//  - KITTI velodyne .bin: float32 x y z reflectance per point; its 64 rings recovered
//    from the order the points are stored in when that order is laser by laser
//    (sensor/point_cloud.h recover_rings_from_scan_order), else none;
//  - nuScenes .pcd.bin: float32 x y z intensity ring per point;
//  - PLY (ascii, binary little or big endian) vertices: x y z, and intensity (or
//    reflectance, scalar_intensity) when present; faces, if any, are ignored. Read by
//    model/ply_structure.h's checked reader (at most kMaxPlyVertices points).
// Coordinates as the file has them (metres, the sensor's frame). Points with a NaN or
// infinite coordinate (an organised PCD's holes) are left out and counted.
// Every problem is an InputError naming the file and the line or point.
#pragma once

#include <cstddef>
#include <string>
#include <string_view>

#include "sensor/point_cloud.h"

namespace mv {

enum class CloudFormat { pcd, kitti_bin, nuscenes_bin, ply };

struct CloudReadOptions {
  // Refuse clouds of more points than this (a hostile header cannot allocate
  // gigabytes): 20 M is over 150 sweeps of a 128-beam lidar.
  std::size_t max_points = 20'000'000;
  void validate() const;  // throws InputError("<options>", "max_points", ...)
};

// By the file's name: ".pcd.bin" nuScenes, ".bin" KITTI, ".pcd" PCD, ".ply" PLY;
// nullopt otherwise.
std::optional<CloudFormat> cloud_format_of(const std::string& path);

// Reads `path` in `format`, or the format its name says (InputError when it says none).
PointCloud read_point_cloud(const std::string& path, const CloudReadOptions& options = {});
PointCloud read_point_cloud(const std::string& path, CloudFormat format, const CloudReadOptions& options = {});

// The parsers, on a file's bytes; `name` is used in errors.
PointCloud parse_pcd(std::string_view bytes, const std::string& name, const CloudReadOptions& options = {});
PointCloud parse_float_records(std::string_view bytes, const std::string& name, CloudFormat format,
                               const CloudReadOptions& options = {});
PointCloud parse_ply_points(std::string_view bytes, const std::string& name, const CloudReadOptions& options = {});

// A KITTI velodyne .bin's bytes: x y z reflectance as little-endian float32 per point,
// in the cloud's order (write laser by laser, each in increasing azimuth, for the
// reader to recover the rings); reflectance 0 when the cloud has no intensities.
// Throws InputError("<cloud>", ...) when a per-point field's length is wrong.
std::string format_kitti_bin(const PointCloud& cloud);
// format_kitti_bin written atomically (geometry/file_io.h write_file_atomically).
void write_kitti_bin(const std::string& path, const PointCloud& cloud);

}  // namespace mv
