// sim/clutter.h
// Distractors scattered by seed on the terrain: trees (conifers and round
// broadleaves), bushes and rocks, plus a tree line across the view beyond the
// vehicles so the skyline is not clean. Built in the site frame S (sim/terrain.h).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "raycast/ray_scene.h"
#include "sim/terrain.h"

namespace mv {

// Surface ids of the clutter mesh (TriangleMesh::surface_ids).
enum class ClutterSurface : int { foliage = 0, bark = 1, rock = 2, bush = 3 };

struct ClutterOptions {
  int trees = 30;    // scattered trees
  int bushes = 150;
  int rocks = 100;
  bool tree_line = true;
  double tree_line_distance_m = 120;  // beyond the primary vehicle, along the line of sight
};

// A capsule in the site x-z plane that clutter keeps out of (the view corridor
// from the sensor to a vehicle, a vehicle's own footprint).
struct KeepOut {
  Eigen::Vector2d a = Eigen::Vector2d::Zero(), b = Eigen::Vector2d::Zero();  // site x, z (metres)
  double radius_m = 0;
};

// Clutter in the site frame (object id 0). Items are scattered in the sector the
// sensor sees (20 m to 400 m from `sensor_xz`, within 30 degrees of the direction
// to `target_xz`), standing on `terrain`, outside every keep-out capsule and inside
// the terrain. The tree line runs across the line of sight tree_line_distance_m
// beyond target_xz, wide enough to fill the colour camera's field of view.
TriangleMesh make_clutter(std::uint64_t seed, const Terrain& terrain, const Eigen::Vector2d& sensor_xz,
                          const Eigen::Vector2d& target_xz, const std::vector<KeepOut>& keep_outs,
                          const ClutterOptions& options);

// The mesh with every vertex mapped by b_from_a (e.g. world_from_site).
TriangleMesh transformed(TriangleMesh mesh, const Rigid3& b_from_a);

}  // namespace mv
