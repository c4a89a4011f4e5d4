#include "sim/world.h"

#include <cmath>
#include <string>

#include "geometry/error.h"
#include "geometry/fort_carson.h"
#include "sim/clutter.h"

namespace mv {

double air_temperature_k(double hours) { return 276.0 + 7.0 * std::cos(2 * M_PI * (hours - 15.0) / 24.0); }

namespace {

// Radius of the vehicle's footprint in the ground plane (half the x-z diagonal of its box).
double footprint_radius(const Model& m) {
  const Eigen::Vector3d s = m.size();
  return 0.5 * std::hypot(s.x(), s.z());
}

Eigen::Vector2d xz(const Eigen::Vector3d& p) { return {p.x(), p.z()}; }

}  // namespace

SimWorld build_world(const SimOptions& options, const std::vector<Model>& models, const std::string& source) {
  validate(options, source);
  if (models.size() != options.vehicles.size())
    throw InputError(source, "vehicles", "got " + std::to_string(models.size()) + " models for " +
                                             std::to_string(options.vehicles.size()) + " vehicles");
  SimWorld w;
  const Model& primary = models[0];
  // The model frame's origin is the box centre (model/model.h); the bounding sphere
  // must clear the sensor, or the camera would sit inside or touch the vehicle.
  const double bound = 0.5 * primary.size().norm();
  if (options.range_m < bound + 2.0)
    throw InputError(source, "range",
                     "range " + std::to_string(options.range_m) + " m is too short for '" + primary.name +
                         "' (needs at least " + std::to_string(bound + 2.0) + " m)");

  // Orientation of W in the site: turn about +y so the horizontal line of sight
  // (sensor -> vehicle) points along the compass bearing.
  const Rigid3 level = standoff_platform_from_world(options.range_m, options.heading_rad, 0.0);
  Eigen::Vector3d los_w = level.inverse().rotate(Eigen::Vector3d::UnitZ());
  los_w.y() = 0;
  los_w.normalize();
  const Eigen::Vector3d los_s(std::sin(options.bearing_rad), 0, -std::cos(options.bearing_rad));
  const double psi = std::atan2(los_w.cross(los_s).y(), los_w.dot(los_s));
  const Eigen::Quaterniond site_rot(Eigen::AngleAxisd(psi, Eigen::Vector3d::UnitY()));
  // The primary's flat patch is at site height 0, its lowest point on it (or above by
  // height_above_ground_m).
  const double centre_height = -primary.bbox_min().y() + options.vehicles[0].height_above_ground_m;
  w.site_from_world = Rigid3(site_rot, Eigen::Vector3d(0, centre_height, 0));

  // Vehicles' ground positions and flat patches.
  std::vector<FlatPatch> patches;
  std::vector<Eigen::Vector2d> vehicle_xz;
  for (std::size_t i = 0; i < models.size(); ++i) {
    const auto& v = options.vehicles[i];
    const Eigen::Vector3d c_w = i == 0 ? Eigen::Vector3d::Zero() : Eigen::Vector3d(v.x_m, 0, v.z_m);
    const Eigen::Vector2d c_s = xz(w.site_from_world * c_w);
    FlatPatch p;
    p.centre_xz = c_s;
    // Level out to a grid-cell diagonal beyond the footprint: cells that straddle the
    // patch's rim are not flat.
    p.radius_m = footprint_radius(models[i]) + 1.0 + std::sqrt(2.0) * options.terrain.spacing_m;
    patches.push_back(p);
    vehicle_xz.push_back(c_s);
    const std::string key = "vehicles[" + std::to_string(i) + "]";
    if (std::abs(c_s.x()) > options.terrain.half_size_m - 20 - p.radius_m ||
        std::abs(c_s.y()) > options.terrain.half_size_m - 20 - p.radius_m)
      throw InputError(source, key + ".x", "vehicle stands outside the terrain (half size " +
                                               std::to_string(options.terrain.half_size_m) + " m)");
    for (std::size_t j = 0; j < i; ++j)
      if ((c_s - vehicle_xz[j]).norm() < footprint_radius(models[i]) + footprint_radius(models[j]))
        throw InputError(source, key + ".x", "vehicle overlaps vehicle " + std::to_string(j));
  }
  w.terrain = std::make_unique<Terrain>(options.seed, options.terrain, patches);
  const Terrain& terrain = *w.terrain;

  // Depression: the platform (colour camera) must stand mast_height_m above the ground
  // below it; the ground there depends on where the depression puts it, so iterate
  // (it converges in a few steps because the ground is nearly flat).
  double depression = 0;
  Eigen::Vector3d sensor_s = Eigen::Vector3d::Zero();
  for (int it = 0; it < 6; ++it) {
    const Rigid3 pfw = standoff_platform_from_world(options.range_m, options.heading_rad, depression);
    sensor_s = w.site_from_world * pfw.inverse().translation;
    const double want = terrain.height(sensor_s.x(), sensor_s.z()) + options.mast_height_m - centre_height;
    depression = std::asin(std::clamp(want / options.range_m, -0.5, 0.5));
  }
  w.depression_rad = depression;
  w.rig = fort_carson_rig();
  w.rig.set_platform_from_world(standoff_platform_from_world(options.range_m, options.heading_rad, depression));
  sensor_s = w.site_from_world * w.rig.platform_from_world().inverse().translation;

  // Vehicles in W, each level and resting on its patch.
  const Rigid3 world_from_site = w.site_from_world.inverse();
  for (std::size_t i = 0; i < models.size(); ++i) {
    if (i == 0) {
      w.world_from_model.push_back(Rigid3::identity());
    } else {
      const auto& v = options.vehicles[i];
      const double ground = terrain.height(vehicle_xz[i].x(), vehicle_xz[i].y());
      const double y_s = ground - models[i].bbox_min().y() + v.height_above_ground_m;
      const double y_w = y_s - centre_height;  // W differs from S by a turn about y and this shift
      w.world_from_model.emplace_back(rotation_from_heading_pitch_roll(v.heading_rad, 0, 0),
                                      Eigen::Vector3d(v.x_m, y_w, v.z_m));
    }
    w.vehicle_surfaces.push_back(models[i].surfaces);
  }

  // Clutter keeps out of each vehicle's footprint and of the corridor from the sensor
  // to it, so distractors surround the vehicles but never hide them.
  std::vector<KeepOut> keep_outs;
  const Eigen::Vector2d sensor_xz = xz(sensor_s);
  keep_outs.push_back({sensor_xz, sensor_xz, 12.0});
  for (std::size_t i = 0; i < models.size(); ++i) {
    const double r = footprint_radius(models[i]);
    keep_outs.push_back({vehicle_xz[i], vehicle_xz[i], r + 3.0});
    keep_outs.push_back({sensor_xz, vehicle_xz[i], r + 2.0});
  }
  std::vector<TriangleMesh> meshes;
  meshes.push_back(terrain.mesh(world_from_site));
  meshes.push_back(transformed(make_clutter(options.seed, terrain, sensor_xz, vehicle_xz[0], keep_outs, options.clutter),
                               world_from_site));
  for (std::size_t i = 0; i < models.size(); ++i)
    meshes.push_back(mesh_from_model(models[i], w.world_from_model[i], static_cast<int>(i) + 1));
  w.scene = std::make_unique<RayScene>(std::move(meshes));

  w.sun = sun_position(options.time_hours, options.day_of_year, options.latitude_rad);
  w.sun_in_world = world_from_site.rotate(w.sun.direction_in_site);
  w.air_temperature_k = air_temperature_k(options.time_hours);
  return w;
}

}  // namespace mv
