// Benchmarks of the ModelView displays (not tests). Run: build/bench/bench_render
//   BM_RenderDisplay/<name>   build + offscreen render of each display of a simulated
//                             Fort Carson frame at 1280x720 on Mesa llvmpipe (fps = items/s)
//   BM_HsvFusion/<mode>       ModelView's HSV fusion of one 720x480 frame (eq 19 constant-
//                             depth mapping + eq 20 value / eq 21 saturation), one core;
//                             value_flir16: the same with the FLIR as 16-bit
//   BM_HsvFusionPerPixelMap/<mode> fuse_hsv alone with the per-pixel (range-depth) map
//   BM_HsvFusionOpenCvBaseline the obvious way: the eq 19 map as cv::remap tables, FLIR
//                             warped, cvtColor RGB -> HSV, blend V, cvtColor back
#include <benchmark/benchmark.h>

#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <unistd.h>

#include "fusion/hsv_fusion.h"
#include "fusion/pixel_mapping.h"
#include "fusion/range_texture.h"
#include "gl/renderer.h"
#include "sim/frame_directory.h"
#include "sim/simulate.h"
#include "view/scene_views.h"

namespace mv {
namespace {
namespace fs = std::filesystem;

struct Fixture {
  fs::path dir;
  std::unique_ptr<SceneViews> views;
  SimFrame frame;
  Fixture() {
    dir = fs::temp_directory_path() / ("mv_bench_render_" + std::to_string(::getpid()));
    frame = simulate_frame(SimOptions{});
    write_frame_directory(frame, dir.string());
    views = std::make_unique<SceneViews>(load_scene((dir / "scene.yaml").string()));
  }
  ~Fixture() {
    std::error_code ec;
    fs::remove_all(dir, ec);
  }
};
Fixture& fixture() {
  static Fixture f;
  return f;
}

void BM_RenderDisplay(benchmark::State& state, const std::string& name) {
  Fixture& f = fixture();
  static HeadlessRenderer renderer(4);
  ViewOptions o;
  const Display d = f.views->build(name, o);
  const bool image_only = d.scene.empty();
  const int w = image_only ? d.width : 1280, h = image_only ? d.height : 720;
  for (auto _ : state) renderer.draw_only(d, w, h);
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(std::to_string(w) + "x" + std::to_string(h) + " frames/s = items_per_second");
}

void BM_BuildDisplay(benchmark::State& state, const std::string& name) {
  Fixture& f = fixture();
  for (auto _ : state) benchmark::DoNotOptimize(f.views->build(name));
  state.SetItemsProcessed(state.iterations());
}

struct FusionInputs {
  Pinhole c, f;
  Rigid3 flir_from_color;
  cv::Mat color, flir;
  double depth;
};
const FusionInputs& fusion_inputs() {
  static const FusionInputs in = [] {
    Fixture& fx = fixture();
    const Rig& rig = fx.frame.rig;
    FusionInputs i;
    i.c = rig.sensor(fx.frame.color_sensor).pinhole();
    i.f = rig.sensor(fx.frame.thermal_sensor).pinhole();
    i.flir_from_color = rig.sensor_from_sensor(fx.frame.thermal_sensor, fx.frame.color_sensor);
    i.color = fx.frame.color.rgb;
    i.flir = fx.frame.thermal.image;
    i.depth = fx.views->model_depth();
    return i;
  }();
  return in;
}

// The eq 19 constant-depth map is built per frame (it is cheap and depends on D).
void BM_HsvFusion(benchmark::State& state, HsvMode mode, bool flir16) {
  const FusionInputs& in = fusion_inputs();
  cv::Mat flir = in.flir;
  if (flir16) in.flir.convertTo(flir, CV_16U, 257);  // the same scene as a 16-bit FLIR
  for (auto _ : state) {
    const PixelMap map = constant_depth_map(in.c, in.f, in.flir_from_color, in.depth);
    benchmark::DoNotOptimize(fuse_hsv(in.color, flir, map, mode, 0.4));
  }
  state.SetItemsProcessed(state.iterations());
}

// The per-pixel map from the range image (eq 19 at each pixel's own depth), built once
// outside the loop as a range frame's map would be: this times fuse_hsv alone.
void BM_HsvFusionPerPixelMap(benchmark::State& state, HsvMode mode) {
  const FusionInputs& in = fusion_inputs();
  const Fixture& fx = fixture();
  const Rig& rig = fx.frame.rig;
  const std::size_t range = fx.frame.range_sensor;
  const PixelMap map = per_pixel_depth_map(
      in.c, in.f, in.flir_from_color,
      optical_depth_from_range(fx.frame.range.measured, rig.sensor(range).pinhole(),
                               rig.sensor_from_sensor(fx.frame.color_sensor, range), in.c),
      in.depth);
  for (auto _ : state) benchmark::DoNotOptimize(fuse_hsv(in.color, in.flir, map, mode, 0.4));
  state.SetItemsProcessed(state.iterations());
  state.SetLabel("map prebuilt, " + std::to_string(map.outside_count()) + " px outside the FLIR");
}

void BM_HsvFusionOpenCvBaseline(benchmark::State& state) {
  const FusionInputs& in = fusion_inputs();
  for (auto _ : state) {
    // The same eq 19 mapping, as remap tables.
    cv::Mat map_u(in.c.height, in.c.width, CV_32F), map_v(in.c.height, in.c.width, CV_32F);
    for (int v = 0; v < in.c.height; ++v)
      for (int u = 0; u < in.c.width; ++u) {
        const auto p = map_pixel(in.c, in.f, in.flir_from_color, {u, v}, in.depth);
        map_u.at<float>(v, u) = static_cast<float>(p->x());
        map_v.at<float>(v, u) = static_cast<float>(p->y());
      }
    cv::Mat flir_in_color, flir_norm, hsv, out;
    cv::normalize(in.flir, flir_norm, 0, 255, cv::NORM_MINMAX, CV_8U);
    cv::remap(flir_norm, flir_in_color, map_u, map_v, cv::INTER_NEAREST, cv::BORDER_CONSTANT, 0);
    cv::cvtColor(in.color, hsv, cv::COLOR_RGB2HSV);
    std::vector<cv::Mat> ch;
    cv::split(hsv, ch);
    cv::addWeighted(flir_in_color, 0.4, ch[2], 0.6, 0, ch[2]);
    cv::merge(ch, hsv);
    cv::cvtColor(hsv, out, cv::COLOR_HSV2RGB);
    benchmark::DoNotOptimize(out);
  }
  state.SetItemsProcessed(state.iterations());
}

BENCHMARK_CAPTURE(BM_HsvFusion, value, HsvMode::value, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_HsvFusion, saturation, HsvMode::saturation, false)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_HsvFusion, value_flir16, HsvMode::value, true)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_HsvFusionPerPixelMap, value, HsvMode::value)->Unit(benchmark::kMicrosecond);
BENCHMARK_CAPTURE(BM_HsvFusionPerPixelMap, saturation, HsvMode::saturation)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_HsvFusionOpenCvBaseline)->Unit(benchmark::kMicrosecond);

const bool registered = [] {
  for (const std::string& name : SceneViews::names()) {
    benchmark::RegisterBenchmark(("BM_RenderDisplay/" + name).c_str(), BM_RenderDisplay, name)->Unit(benchmark::kMillisecond)->UseRealTime();
    benchmark::RegisterBenchmark(("BM_BuildDisplay/" + name).c_str(), BM_BuildDisplay, name)->Unit(benchmark::kMillisecond)->UseRealTime();
  }
  return true;
}();

}  // namespace
}  // namespace mv

BENCHMARK_MAIN();
