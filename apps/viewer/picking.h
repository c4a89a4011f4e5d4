// apps/viewer/picking.h
// Picking a point of interest (paper §6.2): the world ray through a clicked pixel
// (view/orbit_camera.h ray_through_pixel) against what a display draws in 3-D —
// range rectangles, model faces, textured faces — nearest hit first. GPU-free.
#pragma once

#include <optional>
#include <string>

#include "view/drawables.h"
#include "view/orbit_camera.h"

namespace mv::viewer {

struct PickHit {
  Eigen::Vector3d point_in_world;  // metres
  double distance = 0;             // along the ray from its origin, metres
  std::string what;                // "model face", "rectangle" (a range pixel or an image texel on a face), "textured face"
};

// Nearest intersection of `ray` with the triangles, textured triangles and quads
// (filled or outline: both are picked as their surface) of `layer`; empty when the
// ray misses everything.
std::optional<PickHit> pick(const Layer3D& layer, const PickRay& ray);

// Möller-Trumbore: distance s >= 0 along the ray to triangle abc, or empty.
std::optional<double> ray_triangle(const PickRay& ray, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                   const Eigen::Vector3d& c);

}  // namespace mv::viewer
