// testing/brute_force_ray.h (tests only)
// A ray against every triangle of a placed model, by hand (Moller-Trumbore), so tests of
// the Embree casts (simulator, lidar) compare against something independent of Embree.
#pragma once

#include <Eigen/Core>
#include <cmath>
#include <optional>

#include "geometry/rigid3.h"
#include "model/model.h"

namespace mv::testing_rays {

// Distance along the unit ray o + t d (world frame, metres) to the nearest triangle of
// `m` placed by world_from_model; empty when it meets none.
inline std::optional<double> brute_force_range(const Model& m, const Rigid3& world_from_model, const Eigen::Vector3d& o,
                                               const Eigen::Vector3d& d) {
  std::optional<double> best;
  for (const auto& f : m.faces)
    for (const auto& t : f.triangles) {
      const Eigen::Vector3d a = world_from_model * m.vertices[t[0]], b = world_from_model * m.vertices[t[1]],
                            c = world_from_model * m.vertices[t[2]];
      const Eigen::Vector3d e1 = b - a, e2 = c - a, pv = d.cross(e2);
      const double det = e1.dot(pv);
      if (std::abs(det) < 1e-12) continue;
      const Eigen::Vector3d tv = o - a;
      const double u = tv.dot(pv) / det;
      if (u < 0 || u > 1) continue;
      const Eigen::Vector3d qv = tv.cross(e1);
      const double v = d.dot(qv) / det;
      if (v < 0 || u + v > 1) continue;
      const double dist = e2.dot(qv) / det;
      if (dist > 0 && (!best || dist < *best)) best = dist;
    }
  return best;
}

}  // namespace mv::testing_rays
