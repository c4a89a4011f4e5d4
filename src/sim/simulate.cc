#include "sim/simulate.h"

#include <tbb/parallel_invoke.h>

#include "geometry/error.h"

namespace mv {

SimFrame render_frame(const SimWorld& world, const SimOptions& options, const std::vector<Model>& models) {
  SimFrame f;
  f.options = options;
  for (const auto& m : models) {
    f.model_names.push_back(m.name);
    f.model_size.push_back(m.size());
  }
  f.rig = world.rig;
  f.world_from_model = world.world_from_model;
  f.site_from_world = world.site_from_world;
  f.depression_rad = world.depression_rad;
  f.sun = world.sun;
  f.sun_in_world = world.sun_in_world;
  f.air_temperature_k = world.air_temperature_k;
  const auto color = world.rig.find_kind(SensorKind::color);
  const auto thermal = world.rig.find_kind(SensorKind::thermal);
  const auto range = world.rig.find_kind(SensorKind::range);
  if (!color || !thermal || !range) throw InputError("<simulate>", "rig", "the rig needs a color, a thermal and a range sensor");
  f.color_sensor = *color;
  f.thermal_sensor = *thermal;
  f.range_sensor = *range;
  // The three sensors at once: each is parallel inside, and running them side by side
  // lets the serial steps of one (edge gathering, FLIR gain) overlap the others' rays.
  // Every random number is keyed by pixel, so the result does not depend on this.
  tbb::parallel_invoke([&] { f.color = render_color(world, *color, options); },
                       [&] { f.thermal = render_thermal(world, *thermal, options); },
                       [&] { f.range = render_range(world, *range, options); });
  return f;
}

SimFrame simulate_frame(const SimOptions& options, const std::vector<Model>& models, const std::string& source) {
  const SimWorld world = build_world(options, models, source);
  return render_frame(world, options, models);
}

SimFrame simulate_frame(const SimOptions& options, const std::string& source) {
  validate(options, source);
  return simulate_frame(options, load_vehicle_models(options, source), source);
}

}  // namespace mv
