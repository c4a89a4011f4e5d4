// sensor/point_cloud.h
// A recorded point cloud (a lidar sweep, or any unordered points) and its spherical
// range image: one row per beam of a spinning lidar (geometry/spinning_lidar.h), one
// column per azimuth step.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/rigid3.h"
#include "geometry/spinning_lidar.h"

namespace mv {

// Points in the cloud's own frame (for a sweep, the lidar frame: +x forward, +y left,
// +z up), metres. Per-point fields are either empty or one per point.
struct PointCloud {
  std::vector<Eigen::Vector3f> points;
  std::vector<float> intensity;  // as recorded (KITTI: reflectance 0-1; nuScenes, PCD: 0-255)
  std::vector<int> ring;         // the beam (laser) index as recorded, when the file has one
  std::vector<double> time_s;    // per-point time as recorded, when the file has one
  // Where the sensor stood, in the cloud's frame (PCD's VIEWPOINT; identity otherwise).
  Rigid3 cloud_from_sensor;
  std::size_t dropped_non_finite = 0;  // points the reader left out (NaN or infinite)

  std::size_t size() const { return points.size(); }
  // Throws InputError(name, ...) when a per-point field's length is not 0 or size().
  void check_fields(const std::string& name) const;
};

// Gives a sweep stored laser after laser (KITTI's velodyne files: each laser's turn in
// azimuth order, one after another, no ring field) its ring indices: a new ring each
// time the azimuth, unwrapped from the first point, completes another turn (with 2
// degrees of slack for the seam). Kept only when that makes exactly `rings` rings
// whose median elevations fall from each to the next (the points really were stored
// that way); returns whether it was kept. Leaves a cloud that has rings alone.
bool recover_rings_from_scan_order(PointCloud& cloud, int rings);

// A sweep on a spinning lidar's grid: range in metres per cell (0: no return), and
// which point of the cloud it came from (-1: none).
struct SphericalRangeImage {
  SpinningLidar lidar;
  std::vector<float> range_m;     // rows x cols, row-major
  std::vector<std::int32_t> point;  // rows x cols: index into the cloud, -1 for none

  float range_at(int row, int col) const { return range_m[static_cast<std::size_t>(row) * lidar.cols() + col]; }
};

// The cloud on `lidar`'s grid (points in the lidar frame): each point goes to the
// cell of its elevation and azimuth (SpinningLidar::cell_of), the nearest point
// winning a cell (the first return). Points past max_range_m or outside the fan are
// left out. When `use_ring` and the cloud has ring indices, the row comes from the
// ring instead of the nearest beam's elevation: the rings ranked by their mean
// elevation, highest first (recorders number beams differently: nuScenes' ring 0 is
// not its top beam), so a beam table that is only approximate still puts each laser
// on its own row.
struct SphericalProjectionReport {
  std::size_t placed = 0, outside = 0, occluded = 0;  // occluded: lost a cell to a nearer point
};
SphericalRangeImage to_spherical_image(const PointCloud& cloud, const SpinningLidar& lidar, bool use_ring = false,
                                       SphericalProjectionReport* report = nullptr);

// Back to points: each cell with a return at its range along the cell's centre ray
// (lidar frame, metres), in row-major order; intensity copied from `source` when
// given and it has intensities.
PointCloud from_spherical_image(const SphericalRangeImage& image, const PointCloud* source = nullptr);

}  // namespace mv
