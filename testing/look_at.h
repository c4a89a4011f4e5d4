// testing/look_at.h (tests only)
// A sensor pose by hand: sensor_from_world for a sensor at `eye` looking at `target`
// (world frame, metres), image +Y (down) as close to world -y as possible. Rows of R
// are the sensor axes in the world: Z = forward, X = down x Z (right), Y = Z x X.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "geometry/rigid3.h"

namespace mv::testing_poses {

inline Rigid3 look_at(const Eigen::Vector3d& eye, const Eigen::Vector3d& target) {
  const Eigen::Vector3d z = (target - eye).normalized();
  const Eigen::Vector3d x = Eigen::Vector3d(0, -1, 0).cross(z).normalized();
  const Eigen::Vector3d y = z.cross(x);
  Eigen::Matrix3d r;
  r.row(0) = x;
  r.row(1) = y;
  r.row(2) = z;
  return {r, -(r * eye)};
}

}  // namespace mv::testing_poses
