#include "sim/options.h"

#include <cmath>
#include <sstream>

#include "cad/brlcad_model.h"
#include "geometry/error.h"
#include "geometry/fort_carson.h"
#include "model/builtin.h"
#include "sim/random.h"

namespace mv {
namespace {

std::string num(double x) {
  std::ostringstream s;
  s << x;
  return s.str();
}

void require(bool ok, const std::string& source, const std::string& key, const std::string& what) {
  if (!ok) throw InputError(source, key, what);
}

bool finite(double x) { return std::isfinite(x); }

}  // namespace

void validate(const SimOptions& o, const std::string& source) {
  const double max_range = fort_carson::kLadarMaxRangeFt * fort_carson::kMetresPerFoot;
  require(finite(o.range_m), source, "range", "range must be a finite number of metres");
  require(o.range_m <= max_range, source, "range",
          "range " + num(o.range_m) + " m is beyond the LADAR's maximum range of " + num(max_range) + " m (1074 ft)");
  require(o.range_m >= 5, source, "range", "range " + num(o.range_m) + " m is too short (at least 5 m)");
  require(finite(o.heading_rad), source, "heading", "heading must be finite");
  require(finite(o.bearing_rad), source, "bearing", "bearing must be finite");
  require(finite(o.time_hours) && o.time_hours >= 0 && o.time_hours < 24, source, "time",
          "time of day " + num(o.time_hours) + " h is outside [0, 24)");
  require(o.day_of_year >= 1 && o.day_of_year <= 366, source, "day_of_year",
          "day of year " + std::to_string(o.day_of_year) + " is outside 1..366");
  require(finite(o.latitude_rad) && std::abs(o.latitude_rad) <= M_PI / 2, source, "latitude", "latitude must be within +-90 degrees");
  require(finite(o.mast_height_m) && o.mast_height_m >= 0.5 && o.mast_height_m <= 20, source, "mast_height",
          "mast height " + num(o.mast_height_m) + " m is outside [0.5, 20]");
  require(finite(o.terrain.half_size_m) && o.terrain.half_size_m >= o.range_m + 20 && o.terrain.half_size_m <= 2000, source,
          "terrain.half_size", "terrain half size " + num(o.terrain.half_size_m) + " m must be in [range + 20, 2000]");
  require(finite(o.terrain.spacing_m) && o.terrain.spacing_m >= 0.25 && o.terrain.spacing_m <= 20, source,
          "terrain.spacing", "terrain spacing " + num(o.terrain.spacing_m) + " m is outside [0.25, 20]");
  require(2 * o.terrain.half_size_m / o.terrain.spacing_m <= 4000, source, "terrain.spacing",
          "terrain grid would exceed 4000 x 4000 cells");
  require(finite(o.terrain.relief_m) && o.terrain.relief_m >= 0 && o.terrain.relief_m <= 20, source, "terrain.relief",
          "terrain relief " + num(o.terrain.relief_m) + " m is outside [0, 20]");
  require(o.clutter.trees >= 0 && o.clutter.bushes >= 0 && o.clutter.rocks >= 0 && o.clutter.trees <= 10000 &&
              o.clutter.bushes <= 10000 && o.clutter.rocks <= 10000,
          source, "clutter", "clutter counts must be in [0, 10000]");
  require(finite(o.clutter.tree_line_distance_m) && o.clutter.tree_line_distance_m >= 10, source,
          "clutter.tree_line_distance", "tree line distance must be at least 10 m");
  require(o.color_edge_samples >= 0 && o.color_edge_samples <= 64, source, "color_edge_samples",
          "edge samples must be in [0, 64]");
  require(finite(o.color_noise_dn) && o.color_noise_dn >= 0, source, "color_noise", "colour noise must be >= 0");
  require(o.thermal_bits == 8 || o.thermal_bits == 16, source, "thermal_bits",
          "thermal images are 8 or 16 bits, not " + std::to_string(o.thermal_bits));
  require(finite(o.thermal_netd_k) && o.thermal_netd_k >= 0, source, "thermal_netd", "thermal noise must be >= 0");
  require(finite(o.thermal_blur_px) && o.thermal_blur_px >= 0 && o.thermal_blur_px <= 10, source, "thermal_blur",
          "thermal blur must be in [0, 10] pixels");
  require(o.ladar_samples_per_axis >= 1 && o.ladar_samples_per_axis <= 8, source, "ladar_samples",
          "LADAR footprint samples per axis must be in [1, 8]");
  require(finite(o.ladar_sigma_m) && o.ladar_sigma_m >= 0, source, "ladar_sigma", "LADAR noise must be >= 0");
  require(finite(o.ladar_dropout) && o.ladar_dropout >= 0 && o.ladar_dropout <= 1, source, "ladar_dropout",
          "LADAR dropout probability must be in [0, 1]");
  require(!o.vehicles.empty(), source, "vehicles", "at least one vehicle is needed");
  const auto names = builtin_model_names();
  for (std::size_t i = 0; i < o.vehicles.size(); ++i) {
    const auto& v = o.vehicles[i];
    const std::string key = "vehicles[" + std::to_string(i) + "]";
    if (v.model_path.empty()) {
      bool known = false;
      std::string list;
      for (const auto& n : names) {
        known = known || n == v.builtin;
        list += (list.empty() ? "" : ", ") + n;
      }
      require(known, source, key + ".builtin", "unknown vehicle '" + v.builtin + "'; known: " + list);
    }
    require(finite(v.x_m) && finite(v.z_m) && finite(v.heading_rad), source, key + ".x", "vehicle pose must be finite");
    require(finite(v.height_above_ground_m), source, key + ".height_above_ground", "must be finite");
    require(v.height_above_ground_m >= 0, source, key + ".height_above_ground",
            "vehicle below terrain: its lowest point would be " + num(-v.height_above_ground_m) + " m under the ground");
    require(v.height_above_ground_m <= 10, source, key + ".height_above_ground",
            "vehicle floats " + num(v.height_above_ground_m) + " m above the ground (at most 10 m)");
  }
}

std::vector<Model> load_vehicle_models(const SimOptions& options, const std::string& source) {
  validate(options, source);
  std::vector<Model> models;
  for (std::size_t i = 0; i < options.vehicles.size(); ++i) {
    const auto& v = options.vehicles[i];
    const std::string key = "vehicles[" + std::to_string(i) + "]";
    try {
      if (v.model_path.empty()) {
        models.push_back(builtin_model(v.builtin));
      } else {
        Model m = load_model_file(v.model_path, v.import);
        recentre(m);  // W is the model frame with its origin at the box centre (model.h)
        models.push_back(std::move(m));
      }
    } catch (const InputError& e) {
      // Keep the file the problem is in (the model file), and say which vehicle it was.
      if (e.key().empty()) throw InputError(e.file(), key, e.problem());
      throw InputError(e.file(), e.key(), e.problem() + " (" + key + ")");
    }
  }
  return models;
}

SimOptions dataset_frame_options(const SimOptions& base, int index) {
  if (index < 0) throw InputError("<dataset>", "index", "frame index must be >= 0");
  SimOptions o = base;
  sim::CounterRng rng(base.seed, sim::Stream::dataset, static_cast<std::uint64_t>(index));
  o.seed = sim::hash_key(base.seed, sim::Stream::dataset, static_cast<std::uint64_t>(index), 0xf00d);
  if (o.vehicles.empty()) o.vehicles.push_back(SimVehicle{});
  if (o.vehicles[0].model_path.empty()) {
    const auto names = builtin_model_names();
    o.vehicles[0].builtin = names[static_cast<std::size_t>(index) % names.size()];
  }
  o.heading_rad = rng.uniform(0, 2 * M_PI);
  o.range_m = rng.uniform(80, 150);
  o.bearing_rad = rng.uniform(0, 2 * M_PI);
  o.time_hours = rng.uniform(7, 17);
  return o;
}

}  // namespace mv
