// sim/lidar.h
// A spinning lidar (an HDL-64E-like Velodyne by default) cast into a simulated
// world's ray scene: one beam per (row, column) cell of a geometry/spinning_lidar.h
// SpinningLidar, each beam a cone of `divergence_mrad` sampled by a few sub-rays, with
// first and last returns, range- and incidence-dependent Gaussian range noise,
// dropouts and an intensity from the incidence angle and the surface's reflectance.
//
// The model (docs/simulation.md, "Spinning lidar"):
//  - beams: `beams` rows evenly from top_deg down to bottom_deg (the KITTI importer's
//    table: 64 from +2.0 to -24.9 degrees), columns a full turn of azimuth_step_deg,
//    starting behind the sensor and turning clockwise (SpinningLidar::full_turn).
//  - footprint: the beam's centre ray plus footprint_rays - 1 rays evenly on the
//    circle of half the divergence around it. Every sub-ray's closest hit within
//    [min_range_m, max_range_m] whose incidence is at most max_incidence_deg is an
//    echo candidate; a sub-ray that hits farther, more obliquely or nothing gives none.
//  - first return: the nearest candidate. Last return: the farthest candidate that is
//    a different surface from the first, i.e. more than echo_separation_m off the
//    first hit's tangent plane (a silhouette with something behind it); when there
//    is none, the last return is the first. On any one smooth surface (a flank, the
//    flat ground, even at grazing incidence) the two are the same return.
//  - a return's point is the exact surface point its sub-ray hit (so the truth lies
//    on the surface); its direction is within half the divergence of the beam centre
//    (well inside a cell for the defaults).
//  - noise: measured range = true range + sigma N(0, 1) along the sub-ray, with
//    sigma = (sigma_m + sigma_range_fraction range) / max(cos(incidence), min_cos_incidence).
//  - dropouts: a beam returns nothing with probability `dropout` (both returns), and
//    a return whose noisy range passes max_range_m is lost.
//  - intensity (KITTI reflectance, 0..1): reflectance x cos(incidence), reflectance
//    from the surface (vehicles: the part's mean albedo + 0.1; terrain and clutter by
//    type, near-infrared values: vegetation brighter than in the visible).
//
// Every random number is a hash of (seed, cell, return) (sim/random.h): byte-identical
// output for a seed on any thread count.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "geometry/rigid3.h"
#include "geometry/spinning_lidar.h"
#include "sensor/point_cloud.h"
#include "sim/world.h"

namespace mv {

enum class LidarReturn { first, last };
const char* to_string(LidarReturn r);

struct LidarOptions {
  int beams = 64;
  double top_deg = 2.0, bottom_deg = -24.9;
  // 0.09 degrees: 4000 columns a turn, the HDL-64E's resolution at 10 Hz.
  double azimuth_step_deg = 0.09;
  double min_range_m = 0.9, max_range_m = 120;
  double divergence_mrad = 2.0;  // full cone angle of a beam
  int footprint_rays = 5;        // 1 = the centre ray only (first and last always equal)
  double echo_separation_m = 0.3;
  double sigma_m = 0.02;               // range noise at normal incidence, near...
  double sigma_range_fraction = 0.001; // ... plus this fraction of the range
  double min_cos_incidence = 0.25;     // the incidence factor 1 / cos is clipped at 4
  double max_incidence_deg = 88.5;     // more oblique hits return nothing
  double dropout = 0.01;               // probability that a beam returns nothing

  // Throws InputError(source, "lidar.<field>", ...) for a value out of range.
  void validate(const std::string& source = "<lidar>") const;
  // The beam table and azimuth grid (columns a full turn: round(360 / step)).
  SpinningLidar lidar() const;
  // The noise sigma (metres) for a return at range_m with cos(incidence) cos_incidence.
  double sigma_at(double range_m, double cos_incidence) const;
};

struct LidarEcho {
  static constexpr float kNone = std::numeric_limits<float>::quiet_NaN();
  float range_m = kNone;     // noise-free range along `direction`; NaN = no return
  float measured_m = kNone;  // with noise; NaN = none (no return, dropout, or noise past max range)
  float intensity = 0;       // 0..1
  float cos_incidence = 0;   // |cos| of the angle between the sub-ray and the surface normal
  Eigen::Vector3f direction = Eigen::Vector3f::UnitX();  // unit, lidar frame: the sub-ray that returned
  int object_id = -1;        // the mesh's object id (0 background, i + 1 vehicle i); -1 none
  int mesh = -1;             // index into the world's scene
  bool has_return() const { return !std::isnan(range_m); }
  bool measured() const { return !std::isnan(measured_m); }
  // The point in the lidar frame, noise-free or measured (has_return() / measured() first).
  Eigen::Vector3f truth_point() const { return range_m * direction; }
  Eigen::Vector3f measured_point() const { return measured_m * direction; }
};

struct LidarRender {
  SpinningLidar lidar;
  std::vector<LidarEcho> first, last;  // rows x cols, row-major (row 0 the top beam)
  std::size_t rays = 0;                // sub-rays cast
  std::size_t dropped = 0;             // beams with a return lost to the random dropout
  const LidarEcho& echo(LidarReturn r, int row, int col) const {
    return (r == LidarReturn::first ? first : last)[static_cast<std::size_t>(row) * lidar.cols() + col];
  }
};

// Casts every beam from the lidar at world_from_lidar (lidar frame: +x forward, +y
// left, +z up) into world.scene. Reflectance by mesh: world.vehicle_surfaces for
// vehicles, world.terrain's type for the terrain, the clutter surface id for clutter.
LidarRender render_spinning_lidar(const SimWorld& world, const Rigid3& world_from_lidar, const LidarOptions& options,
                                  std::uint64_t seed);

// The returns as a cloud in the lidar frame, in KITTI's storage order: beam by beam
// from the top, each beam in increasing azimuth (what sensor/point_cloud.h
// recover_rings_from_scan_order expects); ring = the row. `truth`: noise-free points
// of every return (dropouts included) instead of the measured ones. object_ids (when
// given) gets each point's object id.
PointCloud lidar_cloud(const LidarRender& render, LidarReturn which, bool truth = false,
                       std::vector<int>* object_ids = nullptr);

}  // namespace mv
