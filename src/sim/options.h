// sim/options.h
// What to simulate: the vehicles and their placement, the view (range, heading,
// compass bearing, mast height), time of day, the world's clutter and each sensor's
// noise. Frames: the world frame W is the primary vehicle's model frame (paper §5.2:
// world = model; +y up, +x the vehicle's nose, metres); angles are radians.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "model/import.h"
#include "model/model.h"
#include "sim/clutter.h"
#include "sim/terrain.h"

namespace mv {

struct SimVehicle {
  std::string builtin = "apc";  // a built-in model (model/builtin.h); used when model_path is empty
  std::string model_path;       // a mesh file to import instead (model/import.h)
  ImportOptions import;         // axes and units of model_path
  // Where the vehicle stands, for every vehicle after the first (the first one's model
  // frame *is* W): its centre's x and z in W (metres) and its heading about W's +y.
  double x_m = 0, z_m = 0, heading_rad = 0;
  // Height of the vehicle's lowest point above the ground (metres): 0 = resting on
  // the terrain; negative values (below the terrain) are rejected.
  double height_above_ground_m = 0;
};

struct SimOptions {
  std::uint64_t seed = 1;
  std::vector<SimVehicle> vehicles{SimVehicle{}};  // at least one; vehicles[0] defines W

  // View (sensor/rig.h standoff_platform_from_world): the colour camera (the platform
  // origin) is range_m from the primary vehicle's centre, which it sees at heading_rad
  // (0: the vehicle's right side faces the sensor, nose to the image's right). The
  // depression follows from the terrain so the platform is mast_height_m above the
  // ground beneath it, level otherwise.
  double range_m = 100;
  double heading_rad = 0.5235987755982988;  // 30 degrees
  double mast_height_m = 2.5;
  // Compass bearing of the line of sight from the sensor to the vehicle (0 = looking
  // north, pi/2 = east): with the time of day it decides where the sun is.
  double bearing_rad = 0.6;

  // Sun (sim/sun.h): local solar time in hours [0, 24), day of year, latitude.
  double time_hours = 12;
  int day_of_year = 319;  // 15 November, as the Fort Carson collection (November 1993)
  double latitude_rad = 0.6754424205218055;  // 38.7 degrees N (Fort Carson)

  TerrainOptions terrain;
  ClutterOptions clutter;

  // Sensors.
  int color_edge_samples = 8;       // extra jittered rays per colour/FLIR edge pixel (0 = no antialiasing)
  double color_noise_dn = 1.5;      // Gaussian noise, 8-bit digital numbers
  int thermal_bits = 8;             // 8 or 16
  double thermal_netd_k = 0.08;     // noise-equivalent temperature difference, kelvin
  double thermal_blur_px = 0.7;     // Gaussian blur sigma (optics), pixels; 0 = none
  int ladar_samples_per_axis = 3;   // the range pixel footprint is sampled n x n
  double ladar_sigma_m = 0.3048;    // range noise, metres (1 ft, paper §3.2)
  double ladar_dropout = 0.002;     // probability that a pixel returns nothing
};

// Throws InputError(source, key, problem) for a value out of range: key is the
// option's name ("range", "time", "vehicles[1].x", ...). Checks here need no model:
// the range must be within the LADAR's 1074 ft (327.36 m) and at least 5 m, the time
// in [0, 24), the day in 1..366, heights and noise non-negative, thermal_bits 8 or 16,
// a known built-in name when no model path is given, a vehicle not below the terrain.
void validate(const SimOptions& options, const std::string& source = "<simulate>");

// Loads each vehicle's model (built-in or imported), recentred in its model frame.
// Throws InputError for an unknown built-in name or an unreadable model file
// (key "vehicles[i].model" or "vehicles[i].builtin").
std::vector<Model> load_vehicle_models(const SimOptions& options, const std::string& source = "<simulate>");

// The options of frame `index` of a dataset built from `base`: the seed, vehicle
// (cycling through the built-ins unless base names a model file), heading (any),
// range (80-150 m, as Fort Carson), bearing and time of day (07:00-17:00) vary by
// hash of (base.seed, index); everything else is base's. Throws InputError for a
// negative index.
SimOptions dataset_frame_options(const SimOptions& base, int index);

}  // namespace mv
