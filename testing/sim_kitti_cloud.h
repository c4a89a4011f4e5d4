// testing/sim_kitti_cloud.h (tests only)
// A simulated KITTI-format frame of built-in vehicles (sim/kitti_frame.h), its written
// sweep brought to the importer's world frame W (io/kitti_scene.h world_from_velo()):
// what the detector and recognition tests run on. A 0.18 deg azimuth step and one ray
// per return keep it quick.
#pragma once

#include <utility>
#include <vector>

#include "io/kitti_scene.h"
#include "sim/kitti_frame.h"

namespace mv {

struct SimulatedKittiCloud {
  KittiSimFrame frame;
  std::vector<Eigen::Vector3f> cloud;  // W
};

inline SimulatedKittiCloud simulate_kitti_cloud(const std::vector<std::pair<const char*, KittiPlacement>>& vehicles, std::uint64_t seed) {
  KittiSimOptions o;
  o.sim.seed = seed;
  o.lidar.azimuth_step_deg = 0.18;
  o.lidar.footprint_rays = 1;
  o.sim.vehicles.clear();
  o.placements.clear();
  for (const auto& [name, place] : vehicles) {
    SimVehicle v;
    v.builtin = name;
    o.sim.vehicles.push_back(v);
    o.placements.push_back(place);
  }
  SimulatedKittiCloud f{simulate_kitti_frame(o, load_vehicle_models(o.sim)), {}};
  for (const Eigen::Vector3f& p : f.frame.cloud.points) f.cloud.push_back((world_from_velo() * p.cast<double>()).cast<float>());
  return f;
}

}  // namespace mv
