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

}  // namespace mv
