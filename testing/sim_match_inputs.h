// testing/sim_match_inputs.h (tests and benchmarks only)
// A simulated frame (sim/simulate.h) as matcher inputs: the true rig is both the
// "pose" start and the truth. Outside src/ because it spans layers: match/ takes
// loaded data and knows no simulator; the tests and the benchmark join the two.
#pragma once

#include "match/run_match.h"
#include "sim/simulate.h"

namespace mv {

inline MatchInputs match_inputs_from_sim(const SimFrame& f, std::size_t vehicle = 0) {
  MatchInputs in;
  in.rig = f.rig;
  in.truth = f.rig;
  in.world_from_model = f.world_from_model.at(vehicle);
  in.data.color = f.color.rgb;
  in.data.thermal = f.thermal.image;
  in.data.range = f.range.measured;
  in.source = "<simulated frame>";
  return in;
}

// The same frame as a scene in memory: the default scene's sensors (color, flir, ladar)
// at the frame's platform pose, no truth, and its images, range image and `model`, as
// run_match(Scene, SceneData) and MatchJob take them.
struct SimScene {
  Scene scene;
  SceneData data;
};
inline SimScene scene_from_sim(const SimFrame& f, const Model& model) {
  SimScene s{default_scene(), {}};
  s.scene.platform_from_world = f.rig.platform_from_world();
  s.data.models.push_back(model);
  s.data.images["color"] = f.color.rgb;
  s.data.images["flir"] = f.thermal.image;
  s.data.ranges["ladar"] = f.range.measured;
  return s;
}

// A simulated frame of one built-in vehicle with the matcher's view of it: `vehicle`
// at range_m (metres), time_hours, heading 0.4 + 0.7 seed rad, the simulator's `seed`.
struct SimMatchFrame {
  SimOptions options;
  SimFrame sim;
  Model model;
  MatchInputs inputs;
  Hypothesis truth;  // at the true rig

  static SimOptions options_for(const char* vehicle, double range_m, double time_hours, std::uint64_t seed) {
    SimOptions o;
    o.seed = seed;
    o.vehicles[0].builtin = vehicle;
    o.range_m = range_m;
    o.time_hours = time_hours;
    o.heading_rad = 0.4 + 0.7 * static_cast<double>(seed);
    return o;
  }
  SimMatchFrame(const char* vehicle, double range_m, double time_hours, std::uint64_t seed)
      : options(options_for(vehicle, range_m, time_hours, seed)),
        sim(simulate_frame(options)),
        model(load_vehicle_models(options)[0]),
        inputs(match_inputs_from_sim(sim)),
        truth(Hypothesis::from_rig(*inputs.truth, inputs.world_from_model)) {}
};

}  // namespace mv
