// Frames per second of the headless renderer for a 250,000-pixel range display
// (500 x 500 LADAR pixels as 3-D rectangles, eq 16) at 1280 x 720, outline and filled,
// and the cost of building that display on the CPU.
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>

#include "geometry/error.h"
#include "geometry/range_projection.h"
#include "gl/renderer.h"

namespace {

mv::Display range_display(mv::QuadStyle style) {
  mv::Pinhole k{700, 700, 249.5, 249.5, 500, 500, {}};
  mv::Display d;
  d.title = "bench";
  d.width = 1280;
  d.height = 720;
  mv::OrbitCamera cam;
  cam.point_of_interest = {0, 0, 100};
  cam.azimuth = 0.5;
  cam.elevation = 0.3;
  cam.distance = 60;
  d.camera = cam;
  mv::Quads& q = d.scene.quads.emplace_back();
  q.style = style;
  q.reserve(500 * 500);
  for (int v = 0; v < 500; ++v)
    for (int u = 0; u < 500; ++u) {
      // A wavy surface about 100 m out, so depths vary as in real range data.
      const double range = 100 + 3 * std::sin(0.05 * u) * std::cos(0.04 * v);
      const auto c = mv::range_pixel_corners(k, u, v, range);
      const float shade = static_cast<float>((range - 97) / 6);
      q.add(c[0].cast<float>(), c[1].cast<float>(), c[2].cast<float>(), c[3].cast<float>(),
            {shade, 0.3f, 1 - shade, 1});
    }
  return d;
}

void run(benchmark::State& state, mv::QuadStyle style) {
  std::unique_ptr<mv::HeadlessRenderer> renderer;
  try {
    renderer = std::make_unique<mv::HeadlessRenderer>(static_cast<int>(state.range(0)));
  } catch (const mv::InputError& e) {
    state.SkipWithError(e.what());
    return;
  }
  const mv::Display d = range_display(style);
  renderer->draw_only(d, 1280, 720);  // warm-up: shader compile, buffer allocation
  for (auto _ : state) renderer->draw_only(d, 1280, 720);
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["quads"] = 250000;
}

void BM_RangeQuadsOutline(benchmark::State& state) { run(state, mv::QuadStyle::outline); }
void BM_RangeQuadsFilled(benchmark::State& state) { run(state, mv::QuadStyle::filled); }

void BM_BuildRangeDisplay(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(range_display(mv::QuadStyle::outline));
}

}  // namespace

// Argument: MSAA samples.
BENCHMARK(BM_RangeQuadsOutline)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_RangeQuadsFilled)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_BuildRangeDisplay)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
