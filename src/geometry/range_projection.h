// geometry/range_projection.h
// The range sensor's inverse mapping D (paper eq 13-16): a pixel (u, v) with a
// measured range D (metres, along the ray: D = |P|) back to the 3-D point in the
// range sensor's frame (+Z forward, +X right, +Y down).
//
//   alpha = (u - tu) / su,  beta = (v - tv) / sv,  gamma = D / sqrt(alpha^2 + beta^2 + 1)
//   D(u, v, D) = (alpha gamma, beta gamma, gamma)                      (eq 14-15)
//
// Distortion is ignored here, as in the paper: range sensors are modelled as ideal
// pinholes (use pixel_to_ray for a distorted optical camera).
#pragma once

#include <Eigen/Core>
#include <array>

#include "geometry/pinhole.h"

namespace mv {

// Eq 14-15. `range` in metres; the result satisfies eq 13 exactly.
Eigen::Vector3d back_project_range(const Pinhole& k, double u, double v, double range);

// Eq 16: the four corners of a range pixel's footprint at its range, in the order
// (u-1/2, v-1/2), (u+1/2, v-1/2), (u+1/2, v+1/2), (u-1/2, v+1/2) — a loop around the
// rectangle (clockwise on screen, as v points down).
std::array<Eigen::Vector3d, 4> range_pixel_corners(const Pinhole& k, double u, double v, double range);

}  // namespace mv
