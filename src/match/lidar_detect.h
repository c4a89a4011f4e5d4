// match/lidar_detect.h
// Vehicle candidates from a lidar sweep, with no pose given (issue 16, "detection from
// range data"): the ground estimated robustly, the returns above it clustered, each
// cluster of a vehicle's size kept with its position, extent and heading hypotheses.
//
// Frames: the world W of the lidar fits (match/lidar_fit.h): metres, +y up, the ground
// plane x-z; a heading is the nose's angle about +y, as a model's (+x nose): 0 along
// +x, pi/2 along -z.
//
//  1. The ground: the lowest return of every ground_cell_m square (x-z); a cell's ground
//     height is a low quantile (ground_quantile) of those lowest returns over its 5 x 5 neighbourhood, so a
//     cell a vehicle covers (its lowest return the vehicle's underside or nothing) takes
//     its neighbours' ground, and a slope is followed cell by cell.
//  2. Returns between min_height_m and max_height_m above the ground mark cell_m cells;
//     8-connected marked cells form a cluster (connected over more cells where the
//     sensor's returns lie farther apart than a cell: angular_spacing_rad).
//  3. A cluster is kept when its returns number at least min_points, its highest
//     return (any height) lies between min_top_m and max_top_m above the ground, its
//     footprint (the smallest-area rectangle around its returns, directions every 0.5
//     deg) lies within the length and width bounds, and its low returns span most of
//     the returns' principal extent (a vehicle's side, not a tree's trunk).
//  4. Its hypotheses: the rectangle's long side's heading and that turned by pi (a
//     lidar does not tell front from back); when the footprint is nearly square (width
//     > 0.6 x length) or short (< 3.5 m: a front or back seen with little side) also
//     the two across it.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace mv {

struct LidarDetectOptions {
  double ground_cell_m = 2.0;
  // A cell's ground: this quantile of the lowest returns of the 5 x 5 cells around it
  // (0.5: the median; 0.2 made a simulated KITTI frame's trees pass as vehicles).
  double ground_quantile = 0.5;
  double cell_m = 0.25;
  double min_height_m = 0.3, max_height_m = 3.0;  // the returns that mark a cell, above the ground
  double max_top_m = 4.5;                          // a cluster's highest return at most this above the ground
  double min_top_m = 1.2;                          // and at least this (rocks, kerbs and bushes are lower)
  // The cluster's returns below low_band_m must span at least min_low_fraction of its
  // length: a vehicle's side reaches down to the ground along its length, a tree's
  // lowest returns are its trunk. (A spinning lidar's top beam, 2 deg up at 1.73 m, sees
  // no higher than 2.4 m at 20 m, so a tree's canopy looks as low as a truck.)
  double low_band_m = 1.0, min_low_fraction = 0.5;
  double min_length_m = 2.0, max_length_m = 14.0;  // footprint along its principal axis
  // and across it: a vehicle seen square-on shows one side, a footprint 0.2-0.6 m wide
  // (KITTI-format frames, seed 2: an APC at 26 m, 3.1 x 0.6 m); a tank with its gun
  // across its hull is 4.1 m wide.
  double min_width_m = 0.2, max_width_m = 4.5;
  int min_points = 20;
  // The sensor's angular spacing between neighbouring returns (radians; 0: unknown).
  // Returns farther apart than a cell do not mark neighbouring cells: the paper's LADAR
  // (2.3 mrad) spaces them 0.45 m at 200 m. A cell at range r then joins the marked
  // cells within ceil(1.5 r spacing / cell_m) cells of it, not only its 8 neighbours.
  double angular_spacing_rad = 0;
  // Returns farther from the lidar (horizontally) are left out: beyond 60 m a tree's
  // trunk is one or two beams of a 64-beam lidar and the low-band test no longer tells
  // it from a vehicle's side (simulated KITTI frame: four tree candidates at 70-78 m).
  double max_range_m = 60.0;
  // Throws InputError("<lidar detect>", key, ...) for a value out of range.
  void validate() const;
};

struct LidarDetection {
  // The footprint's centre on the ground, W: of the returns, so of the sides the lidar
  // sees, 1-1.2 m nearer the lidar than a large vehicle's true centre (an APC at 12 m,
  // a tank at 30 m); the lidar fit (match/lidar_fit.h) starts from +-1 m.
  Eigen::Vector3d centre = Eigen::Vector3d::Zero();
  double length_m = 0, width_m = 0, height_m = 0;    // extent along, across, and the top above the ground
  double heading_rad = 0;                            // of the footprint's long side, in [0, pi)
  std::vector<double> heading_hypotheses;            // radians (2, or 4 for a square or short footprint)
  int points = 0;                                    // returns in the cluster
  double ground_y = 0;                               // the ground's height there, W
};

// A cluster that was not kept, and the test it failed (for diagnosis: bench_recognize
// --diag prints those near a missed vehicle).
struct LidarRejection {
  LidarDetection cluster;  // as far as it was described (centre and points always)
  std::string reason;      // "points", "top", "footprint", "low band"
};

// Candidates (above) among `cloud_in_world`, seen from `lidar_in_world`; nearest first.
// `rejected` (optional) receives every cluster of at least 5 returns that was not kept.
std::vector<LidarDetection> detect_vehicles_in_lidar(const std::vector<Eigen::Vector3f>& cloud_in_world,
                                                     const Eigen::Vector3d& lidar_in_world, const LidarDetectOptions& options = {},
                                                     std::vector<LidarRejection>* rejected = nullptr);

}  // namespace mv
