// io/opencalib_scene.h
// A point cloud and a camera image with their calibration in OpenCalib's JSON files
// (PJLab's SensorsCalibration: `<camera>-intrinsic.json` with cam_K and cam_dist, and
// `<lidar>-to-<camera>-extrinsic.json` with the 4x4 camera_from_lidar) as a scene:
// the camera and the lidar in a full rig (docs/recordings.md, "A cloud and a camera").
//
// The lidar's model is estimated from the cloud, which records no beam table: with
// ring indices, one row per ring, evenly between the rings' median elevations; without,
// 64 rows over the 1st-99th percentile of the points' elevations; 2048 columns.
#pragma once

#include <string>

#include "scene/scene.h"

namespace mv {

struct CloudCameraFiles {
  std::string cloud, image, intrinsics_json, extrinsic_json;
  // The cloud as a spinning lidar's sweep (its beams estimated, below) or as unordered
  // points (a fused, solid-state or stereo cloud: no scan order), their resolution the
  // median angle from a point to its nearest neighbour in the spherical image.
  bool unordered = false;
};

struct CloudImportReport {
  std::size_t points = 0;
  int image_width = 0, image_height = 0;
  std::string note;  // e.g. the intrinsics file's image size disagreeing with the image's
};

// Writes `scene_path` and returns the scene. Throws InputError naming the file and
// key for anything missing or malformed.
Scene import_cloud_with_camera(const CloudCameraFiles& files, const std::string& scene_path,
                               CloudImportReport* report = nullptr);

// The beam table and grid estimated from a cloud (see above).
SpinningLidar estimated_lidar(const PointCloud& cloud);
// Unordered points for a cloud: the resolution, the median over a sample of points of
// the angle to the angularly nearest other point, clamped to UnorderedPoints'
// bounds; the range limit the cloud's farthest point (at least 1 m).
UnorderedPoints estimated_points(const PointCloud& cloud);

}  // namespace mv
