// Benchmarks of the sensor simulator (not tests). Run: build/bench/bench_sim
//   BM_RenderFrame      all three Fort Carson sensors for a built world (the rendering)
//   BM_BuildWorld       terrain + clutter + vehicle and the Embree BVH over them
//   BM_EncodeFrame      PNG encoding of everything a frame directory holds, in memory
//   BM_Cast/...         the same rays cast in 16-ray packets and one at a time, on the
//                       full world and on the vehicle alone (Embree's limit here)
//   BM_Dataset          `--count 100`: 100 varied frames simulated and written
#include <benchmark/benchmark.h>

#include <ctime>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>

#include "model/builtin.h"
#include "raycast/pinhole_rays.h"
#include "sim/frame_directory.h"
#include "sim/simulate.h"

namespace mv {
namespace {

struct Fixture {
  SimOptions options;
  std::vector<Model> models;
  SimWorld world;
  Fixture() {
    options.seed = 1;
    options.vehicles[0].builtin = "tank";
    models = load_vehicle_models(options);
    world = build_world(options, models);
  }
};
const Fixture& fixture() {
  static const Fixture f;
  return f;
}

// CPU time of the whole process (all threads), seconds: on a shared, loaded machine
// wall time overstates the work, so report both (ideal 2-core time = cpu / 2).
double process_cpu_s() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }

void BM_RenderFrame(benchmark::State& state) {
  const Fixture& f = fixture();
  std::size_t rays = 0;
  const double cpu0 = process_cpu_s();
  for (auto _ : state) {
    SimFrame frame = render_frame(f.world, f.options, f.models);
    rays += frame.color.rays + frame.thermal.rays + frame.range.rays;
    benchmark::DoNotOptimize(frame.color.rgb.data);
  }
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
  state.counters["rays_per_frame"] = static_cast<double>(rays) / state.iterations();
  state.counters["frames_per_s"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["triangles"] = static_cast<double>(f.world.scene->triangle_count());
  state.counters["all_threads_cpu_ms"] = 1e3 * (process_cpu_s() - cpu0) / state.iterations();
}
BENCHMARK(BM_RenderFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

// Each sensor alone: arg 0 colour, 1 FLIR, 2 LADAR.
void BM_RenderSensor(benchmark::State& state) {
  const Fixture& f = fixture();
  std::size_t rays = 0;
  const double cpu0 = process_cpu_s();
  for (auto _ : state) {
    if (state.range(0) == 0) rays += render_color(f.world, 0, f.options).rays;
    if (state.range(0) == 1) rays += render_thermal(f.world, 1, f.options).rays;
    if (state.range(0) == 2) rays += render_range(f.world, 2, f.options).rays;
  }
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(rays), benchmark::Counter::kIsRate);
  state.counters["rays_per_frame"] = static_cast<double>(rays) / state.iterations();
  state.counters["all_threads_cpu_ms"] = 1e3 * (process_cpu_s() - cpu0) / state.iterations();
}
BENCHMARK(BM_RenderSensor)->DenseRange(0, 2)->ArgName("sensor")->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_BuildWorld(benchmark::State& state) {
  const Fixture& f = fixture();
  for (auto _ : state) {
    SimWorld w = build_world(f.options, f.models);
    benchmark::DoNotOptimize(w.scene.get());
  }
}
BENCHMARK(BM_BuildWorld)->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_EncodeFrame(benchmark::State& state) {
  const Fixture& f = fixture();
  const SimFrame frame = render_frame(f.world, f.options, f.models);
  std::vector<std::uint8_t> buf;
  std::size_t bytes = 0;
  for (auto _ : state) {
    for (const cv::Mat* m : {&frame.color.rgb, &frame.thermal.image, &frame.range.raw, &frame.color.mask,
                             &frame.thermal.mask, &frame.range.mask}) {
      cv::imencode(".png", *m, buf);
      bytes += buf.size();
    }
  }
  state.counters["png_bytes_per_frame"] = static_cast<double>(bytes) / state.iterations();
}
BENCHMARK(BM_EncodeFrame)->Unit(benchmark::kMillisecond)->UseRealTime();

// Casting baseline: arg 0 = full world / 1 = the tank alone (seen from 15 m so it fills
// the colour image); arg 1 = packet16 (0) or single (1).
void BM_Cast(benchmark::State& state) {
  const Fixture& f = fixture();
  const bool vehicle_only = state.range(0) == 1;
  const CastMode mode = state.range(1) == 0 ? CastMode::packet16 : CastMode::single;
  static const RayScene vehicle_scene = [] {
    std::vector<TriangleMesh> m;
    m.push_back(mesh_from_model(fixture().models[0], Rigid3::identity(), 1));
    return RayScene(std::move(m));
  }();
  const RayScene& scene = vehicle_only ? vehicle_scene : *f.world.scene;
  const Rigid3 pose = vehicle_only ? standoff_platform_from_world(15, 0.5, 0.1) : f.world.rig.sensor_from_world(0);
  const std::vector<Ray> rays = PinholeRays(f.world.rig.sensor(0).pinhole(), pose).centre_rays();
  std::size_t hits = 0;
  const double cpu0 = process_cpu_s();
  for (auto _ : state) {
    const auto h = scene.intersect(rays, mode);
    hits = 0;
    for (const auto& x : h) hits += x.has_value();
  }
  state.counters["rays_per_s"] = benchmark::Counter(static_cast<double>(rays.size() * state.iterations()),
                                                    benchmark::Counter::kIsRate);
  state.counters["hit_fraction"] = static_cast<double>(hits) / rays.size();
  // Rays per CPU-second per core: comparable with Embree's per-core figures.
  state.counters["rays_per_cpu_s"] = static_cast<double>(rays.size() * state.iterations()) / (process_cpu_s() - cpu0);
  state.counters["triangles"] = static_cast<double>(scene.triangle_count());
}
BENCHMARK(BM_Cast)->ArgsProduct({{0, 1}, {0, 1}})->ArgNames({"vehicle_only", "single"})
    ->Unit(benchmark::kMillisecond)->UseRealTime();

void BM_Dataset(benchmark::State& state) {
  const int count = static_cast<int>(state.range(0));
  const std::filesystem::path root = std::filesystem::temp_directory_path() / "mv_bench_dataset";
  for (auto _ : state) {
    std::filesystem::remove_all(root);
    for (int i = 0; i < count; ++i) {
      const SimOptions o = dataset_frame_options(SimOptions{}, i);
      const SimFrame frame = simulate_frame(o);
      char name[32];
      std::snprintf(name, sizeof name, "frame_%04d", i);
      write_frame_directory(frame, (root / name).string());
    }
  }
  std::filesystem::remove_all(root);
  state.counters["frames_per_s"] =
      benchmark::Counter(static_cast<double>(count) * state.iterations(), benchmark::Counter::kIsRate);
}
BENCHMARK(BM_Dataset)->Arg(100)->Iterations(1)->Unit(benchmark::kSecond)->UseRealTime();

}  // namespace
}  // namespace mv

BENCHMARK_MAIN();
