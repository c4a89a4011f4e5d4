// bench_predict: visible-feature prediction for one pose of the built-in APC at 100 m
// with the Fort Carson rig (paper §3.3, §6.1.1): colour-camera edges plus LADAR
// surface samples, each part alone, and the named baseline — re-projecting every
// model vertex into the colour image (the least any model-over-image display does).
// Each runs as the library does by default (RayScene's oneTBB splitting on the
// global arena) and inside a one-thread task arena ("/1thread": the one-core figure).
#include <benchmark/benchmark.h>
#include <tbb/task_arena.h>

#include <vector>

#include "geometry/pinhole.h"
#include "model/builtin.h"
#include "predict/features.h"
#include "sensor/rig.h"

namespace {

struct Fixture {
  mv::Model apc = mv::builtin_model("apc");
  mv::Rig rig = mv::fort_carson_rig();
  mv::FeaturePredictor predictor{apc};
  mv::PredictionWorkspace workspace;
  mv::PredictedEdges edges;
  mv::SampledSurface samples;
  mv::Rigid3 color_from_world, ladar_from_world;
  mv::Pinhole color, ladar;

  Fixture() {
    rig.set_platform_from_world(mv::standoff_platform_from_world(100.0, 0.5, 0.05));
    color_from_world = rig.sensor_from_world(0);
    ladar_from_world = rig.sensor_from_world(2);
    color = rig.sensor(0).pinhole();
    ladar = rig.sensor(2).pinhole();
  }
  void predict_edges() {
    predictor.predict_edges(color, color_from_world, mv::Rigid3::identity(), {}, workspace, edges);
  }
  void sample_surface() {
    predictor.sample_surface(ladar, ladar_from_world, mv::Rigid3::identity(), {}, workspace, samples);
  }
};

Fixture& fixture() {
  static Fixture f;  // built once: the BVH build is not what is timed
  return f;
}

template <class Body>
void run(benchmark::State& state, bool one_thread, Body body) {
  Fixture& f = fixture();
  tbb::task_arena arena(1);
  for (auto _ : state) {
    if (one_thread)
      arena.execute([&] { body(f); });
    else
      body(f);
    benchmark::DoNotOptimize(f.edges.edges.data());
    benchmark::DoNotOptimize(f.samples.samples.data());
  }
  state.counters["edge_runs"] = static_cast<double>(f.edges.edges.size());
  state.counters["samples"] = static_cast<double>(f.samples.samples.size());
  state.counters["edge_rays"] = static_cast<double>(f.edges.rays_cast);
  state.counters["pixel_rays"] = static_cast<double>(f.samples.rays_cast);
}

void BM_EdgesAndSamples(benchmark::State& state) {
  run(state, state.range(0) == 1, [](Fixture& f) {
    f.predict_edges();
    f.sample_surface();
  });
}
void BM_EdgesOnly(benchmark::State& state) {
  run(state, state.range(0) == 1, [](Fixture& f) { f.predict_edges(); });
}
void BM_SamplesOnly(benchmark::State& state) {
  run(state, state.range(0) == 1, [](Fixture& f) { f.sample_surface(); });
}

// The baseline: every model vertex through eq 8 into the colour image.
void BM_ReprojectVerticesBaseline(benchmark::State& state) {
  Fixture& f = fixture();
  std::vector<Eigen::Vector2d> pixels(f.apc.vertices.size());
  for (auto _ : state) {
    for (std::size_t i = 0; i < f.apc.vertices.size(); ++i) {
      const auto p = mv::project(f.color, f.color_from_world * f.apc.vertices[i]);
      pixels[i] = p ? *p : Eigen::Vector2d::Zero();
    }
    benchmark::DoNotOptimize(pixels.data());
    benchmark::ClobberMemory();
  }
  state.counters["vertices"] = static_cast<double>(f.apc.vertices.size());
}

// Argument: 0 = default TBB splitting, 1 = inside a one-thread arena.
BENCHMARK(BM_EdgesAndSamples)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_EdgesOnly)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_SamplesOnly)->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_ReprojectVerticesBaseline)->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
