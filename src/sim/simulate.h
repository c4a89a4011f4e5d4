// sim/simulate.h
// One simulated frame, everything in memory: the three sensor images, object-id
// masks, true range, and the true poses. write_frame_directory (sim/frame_directory.h)
// puts it on disk with a scene file the rest of ModelView loads.
//
// Frames: W = the primary vehicle's model frame (metres, +y up); sensor frames +Z
// forward, +X right, +Y down; x_in_sensor = rig.sensor_from_world(i) * x_in_world.
#pragma once

#include <string>
#include <vector>

#include "model/model.h"
#include "sim/options.h"
#include "sim/render.h"
#include "sim/world.h"

namespace mv {

struct SimFrame {
  SimOptions options;                    // what was simulated (validated)
  std::vector<std::string> model_names;  // Model::name per vehicle
  Rig rig;                               // fort_carson_rig() at the true platform_from_world
  std::vector<Rigid3> world_from_model;  // true pose of each vehicle in W
  std::vector<Eigen::Vector3d> model_size;  // bounding-box size of each vehicle (metres)
  Rigid3 site_from_world;                // terrain frame (+x east, +y up, +z south) from W
  double depression_rad = 0;             // platform depression (standoff_platform_from_world)
  Sun sun;                               // site frame
  Eigen::Vector3d sun_in_world = Eigen::Vector3d::UnitY();
  double air_temperature_k = 0;
  std::size_t color_sensor = 0, thermal_sensor = 1, range_sensor = 2;  // indices into rig.sensors()
  ColorRender color;
  ThermalRender thermal;
  RangeRender range;
};

// Builds the world and renders all three sensors of the Fort Carson rig. `models`
// holds one model per options.vehicles entry (load_vehicle_models). Throws
// InputError(source, key, ...) for invalid options or vehicles that do not fit.
SimFrame simulate_frame(const SimOptions& options, const std::vector<Model>& models,
                        const std::string& source = "<simulate>");
// The same, loading the models named by the options.
SimFrame simulate_frame(const SimOptions& options, const std::string& source = "<simulate>");

// Renders the sensors of an already built world (what the benchmark times).
SimFrame render_frame(const SimWorld& world, const SimOptions& options, const std::vector<Model>& models);

}  // namespace mv
