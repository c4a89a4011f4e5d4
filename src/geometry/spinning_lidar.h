// geometry/spinning_lidar.h
// A spinning (multi-beam, rotating) lidar such as the Velodyne HDL-64E of KITTI or the
// HDL-32E of nuScenes: a fan of beams at fixed elevations turned about the sensor's
// vertical axis. Its natural image is the spherical range image: one row per beam,
// one column per azimuth step.
//
// Lidar frame (KITTI's velodyne and nuScenes' LIDAR_TOP alike): +x forward, +y left,
// +z up, metres. Azimuth is measured from +x towards +y (counter-clockwise seen from
// above), elevation from the x-y plane towards +z, both in radians.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

namespace mv {

struct SpinningLidar {
  // One entry per beam, in row order: row 0 is the highest beam (elevations strictly
  // decreasing), radians.
  std::vector<double> beam_elevation_rad;
  // Column c looks along azimuth_start_rad + c * azimuth_step_rad, turning clockwise
  // (decreasing azimuth: the way a Velodyne spins seen from above) or not.
  double azimuth_start_rad = 0;
  double azimuth_step_rad = 0;
  int azimuth_count = 0;
  bool clockwise = true;
  double max_range_m = 120;

  // Throws InputError("<lidar>", "<field>", ...) for an empty or unsorted beam table,
  // a step that is not positive and finite, or a count that does not fit one turn.
  void validate() const;
  int rows() const { return static_cast<int>(beam_elevation_rad.size()); }
  int cols() const { return azimuth_count; }

  // The beam table of `rows` beams evenly spaced from top_deg down to bottom_deg
  // (e.g. KITTI's HDL-64E without its per-unit calibration: 64 rows, +2.0 to -24.9).
  static std::vector<double> even_beams(int rows, double top_deg, double bottom_deg);
  // A full turn of `cols` columns starting behind the sensor (azimuth pi) and turning
  // clockwise, so the forward direction (+x) is the middle column, as range-image
  // papers draw a sweep.
  static SpinningLidar full_turn(std::vector<double> beam_elevation_rad, int cols, double max_range_m = 120);

  // The cell of a point (lidar frame, metres): the beam nearest its elevation and the
  // azimuth step it falls in. Nullopt at the origin, outside the beams' fan by more
  // than half a beam spacing, or outside the azimuth span.
  struct Cell {
    int row = 0, col = 0;
    double range_m = 0;
  };
  std::optional<Cell> cell_of(const Eigen::Vector3d& p_in_lidar) const;
  // The column an azimuth (radians) falls in, or nullopt outside the azimuth span.
  std::optional<int> col_of_azimuth(double azimuth_rad) const;
  // The unit direction (lidar frame) of the ray at a cell's centre; a fractional
  // row interpolates between neighbouring beams.
  Eigen::Vector3d ray(double row, double col) const;
  // The azimuth (radians) of column col's centre.
  double azimuth_of_col(double col) const;
};

}  // namespace mv
