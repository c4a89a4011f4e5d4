// geometry/unordered_points.h
// A range sensor whose returns keep no scan order: a solid-state or flash lidar, a
// cloud fused from several sweeps, stereo or photogrammetry points. All that is known
// is where the points were seen from, the sensor frame's origin, and how finely they
// sample the scene (resolution_rad: the angle between neighbouring points).
//
// Frame as a lidar's: +x forward, +y left, +z up, metres. Its image is the spherical
// one of a full turn at that resolution: column u = (pi - azimuth) / resolution
// (starting behind the sensor, turning clockwise, so +x is the middle column, as
// SpinningLidar::full_turn), row v = (pi/2 - elevation) / resolution (row 0 straight
// up). Azimuth = atan2(y, x), elevation from the x-y plane towards +z.
#pragma once

#include <Eigen/Core>
#include <optional>

#include "geometry/spinning_lidar.h"

namespace mv {

struct UnorderedPoints {
  double resolution_rad = 0.2 * 3.14159265358979323846 / 180;  // angle between neighbouring points
  double max_range_m = 200;

  // Throws InputError("<points>", "resolution_deg" | "max_range_m", ...) unless the
  // resolution is within [0.005, 10] degrees and the range positive, finite and at most
  // 1e5 m.
  void validate() const;
  int cols() const;  // one turn: ceil(2 pi / resolution)
  int rows() const;  // pole to pole: ceil(pi / resolution) + 1

  // The pixel (column, row; fractional) of a point in the sensor frame; nullopt at the
  // origin, beyond max_range_m or not finite.
  std::optional<Eigen::Vector2d> project(const Eigen::Vector3d& p_in_sensor) const;
  // The unit direction through a pixel.
  Eigen::Vector3d ray(const Eigen::Vector2d& pixel) const;
};

// The same spherical image as a spinning lidar's grid (one "beam" a row, from +90 to
// -90 degrees, a full turn of cols() columns), for what works on beam grids (the
// spherical range image).
SpinningLidar spherical_grid(const UnorderedPoints& points);

}  // namespace mv
