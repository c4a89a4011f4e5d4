// sim/world.h
// The simulated world of one frame: terrain, clutter and vehicles in ONE ray-tracing
// scene shared by all sensors, the sun, the air temperature, and the rig with the
// true sensor poses. Each sensor casts from its own position in the rig, so the
// parallax between sensors is real (paper §5.1).
//
// Frames (metres):
//   W, the world = the primary vehicle's model frame (paper §5.2); +y up.
//   S, the site (terrain) frame: +x east, +y up, +z south; x_in_site = site_from_world * x_in_world.
// The vehicles stand level (no pitch or roll) on flat patches of the terrain, their
// lowest points on the ground: W's +y is the site's up, so the sensor platform,
// level in the site, sees the horizon level — the paper's Fort Carson set-up.
#pragma once

#include <memory>
#include <vector>

#include "model/model.h"
#include "raycast/ray_scene.h"
#include "sensor/rig.h"
#include "sim/options.h"
#include "sim/sun.h"
#include "sim/terrain.h"

namespace mv {

// Mesh indices in SimWorld::scene.
inline constexpr int kTerrainMesh = 0;
inline constexpr int kClutterMesh = 1;
inline constexpr int kFirstVehicleMesh = 2;  // vehicle i is mesh 2 + i with object id i + 1

struct SimWorld {
  Rig rig;                         // fort_carson_rig() at the true platform_from_world
  Rigid3 site_from_world;          // x_in_site = site_from_world * x_in_world
  double depression_rad = 0;       // of the platform (standoff_platform_from_world)
  std::unique_ptr<Terrain> terrain;                // site frame
  std::vector<Rigid3> world_from_model;            // per vehicle
  std::vector<std::vector<Surface>> vehicle_surfaces;  // per vehicle: its parts and materials
  Sun sun;                                         // site frame
  Eigen::Vector3d sun_in_world = Eigen::Vector3d::UnitY();  // unit, toward the sun
  double air_temperature_k = 280;
  std::unique_ptr<RayScene> scene;                 // world frame W; see the k*Mesh constants
};

// Builds the world for validated `options` and the vehicles' models (one per
// options.vehicles entry, model frame). Throws InputError("<simulate>", key, ...)
// when a vehicle does not fit: the range is too short for the vehicle's size, a
// vehicle lies outside the terrain or overlaps another.
SimWorld build_world(const SimOptions& options, const std::vector<Model>& models, const std::string& source = "<simulate>");

// Air temperature at local solar time `hours` (kelvin): a November day at Fort
// Carson, 276 K mean, +-7 K, warmest at 15:00.
double air_temperature_k(double hours);

}  // namespace mv
