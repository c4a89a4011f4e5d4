// bench_python_baseline: the C++ side of bench/bench_python.py (docs/python.md). The
// same calls the Python module makes, from C++, on a saved scene, timed the same way:
//   predict    FeaturePredictor::predict_edges for the colour camera at the scene's pose
//              (one workspace; the result reused, and a fresh result each call as the
//              module makes), and for a pose behind the camera (nothing to predict:
//              the call's own cost)
//   evaluate   one match-error evaluation (MatchError::evaluate) at the scene's pose
//   match      run_match from a perturbed start, seeds 1..M
// Prints one JSON object: per-call seconds (the median of `repeats` loops of n calls).
//   bench_python_baseline SCENE.yaml [n_predict] [n_evaluate] [matches] [repeats]
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "geometry/error.h"
#include "match/hypothesis.h"
#include "match/run_match.h"
#include "predict/features.h"
#include "scene/scene.h"

namespace {
using Clock = std::chrono::steady_clock;

template <typename F>
double median_per_call(int n, int repeats, F&& call) {
  std::vector<double> per_call;
  for (int r = 0; r < repeats; ++r) {
    const auto t0 = Clock::now();
    for (int i = 0; i < n; ++i) call(i);
    per_call.push_back(std::chrono::duration<double>(Clock::now() - t0).count() / n);
  }
  std::sort(per_call.begin(), per_call.end());
  return per_call[per_call.size() / 2];
}
}  // namespace

int main(int argc, char** argv) try {
  if (argc < 2) {
    std::fprintf(stderr, "usage: bench_python_baseline SCENE.yaml [n_predict] [n_evaluate] [matches] [repeats]\n");
    return 2;
  }
  const int n_predict = argc > 2 ? std::stoi(argv[2]) : 2000;
  const int n_evaluate = argc > 3 ? std::stoi(argv[3]) : 300;
  const int matches = argc > 4 ? std::stoi(argv[4]) : 3;
  const int repeats = argc > 5 ? std::stoi(argv[5]) : 5;
  const mv::Scene scene = mv::load_scene(argv[1]);
  const mv::SceneData data = mv::load_scene_data(scene);
  const mv::Rig rig = scene.rig();
  const std::size_t color = *rig.find_kind(mv::SensorKind::color);
  const mv::Pinhole& k = rig.sensor(color).pinhole();
  const mv::Rigid3 sensor_from_world = rig.sensor_from_world(color);
  const mv::Rigid3 world_from_model = scene.models.at(0).world_from_model;
  // Behind the camera: every edge skipped (behind_sensor), so the call costs itself only.
  const mv::Rigid3 behind = sensor_from_world.inverse() * mv::Rigid3::from_translation({0, 0, -1000});

  mv::FeaturePredictor predictor(data.models.at(0));
  mv::PredictionWorkspace workspace;
  mv::PredictedEdges out;
  const double predict_s = median_per_call(n_predict, repeats, [&](int) {
    predictor.predict_edges(k, sensor_from_world, world_from_model, {}, workspace, out);
  });
  const std::size_t edges = out.edges.size();
  // A fresh result each call, as the module makes (Python may keep the previous one).
  const double predict_fresh_s = median_per_call(n_predict, repeats, [&](int) {
    mv::PredictedEdges fresh;
    predictor.predict_edges(k, sensor_from_world, world_from_model, {}, workspace, fresh);
  });
  const double predict_empty_s = median_per_call(n_predict * 10, repeats, [&](int) {
    predictor.predict_edges(k, sensor_from_world, behind, {}, workspace, out);
  });

  // The match error as the module's MatchErrorFunction builds it.
  const mv::MatchOptions options;
  const mv::MatchInputs inputs = mv::match_inputs(scene, data, 0);
  const mv::Hypothesis start = mv::Hypothesis::from_rig(inputs.rig, inputs.world_from_model);
  const mv::FeaturePredictor matched = mv::matched_predictor(data.models.at(0), start, options);
  const mv::MatchError error(matched, start, inputs.data, options.error);
  double sink = 0;
  const double evaluate_s = median_per_call(n_evaluate, repeats, [&](int i) {
    mv::MatchParams p{};
    p[mv::kDx] = 0.001 * (i % 7);  // a different pose each call, as a search makes
    sink += error.evaluate(p).total;
  });

  std::vector<double> match_s;
  for (int seed = 1; seed <= matches; ++seed) {
    mv::MatchOptions o;
    o.init = mv::MatchInit::perturb;
    o.seed = static_cast<std::uint64_t>(seed);
    const auto t0 = Clock::now();
    const mv::MatchResult r = mv::run_match(scene, data, o);
    match_s.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    sink += r.search.terms.total;
  }
  std::printf("{\"predict_s\": %.9g, \"predict_fresh_s\": %.9g, \"predict_empty_s\": %.9g, \"edges\": %zu, "
              "\"evaluate_s\": %.9g, \"match_s\": [",
              predict_s, predict_fresh_s, predict_empty_s, edges, evaluate_s);
  for (std::size_t i = 0; i < match_s.size(); ++i) std::printf("%s%.9g", i ? ", " : "", match_s[i]);
  std::printf("], \"checksum\": %.6g}\n", sink);
  return 0;
} catch (const mv::InputError& e) {
  std::fprintf(stderr, "error: %s\n", e.what());
  return 2;
}
