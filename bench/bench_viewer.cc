// Frame time of the interactive viewer (apps/viewer) in a 1600 x 1000 GLFW window on
// the machine's GL (Mesa llvmpipe here), under the caller's DISPLAY or an Xvfb it
// starts itself:
//   * the Fort Carson frame (simulated) with every available panel open: at rest (the
//     panels' textures are reused), while the 3-D views orbit (LOD, no MSAA) and while
//     they orbit at full quality;
//   * a 1000 x 250 LADAR (250,000 range rectangles; the Fort Carson LADAR image
//     upsampled, same field of view) in the range-3d panel while the view orbits, with
//     and without level of detail, and the plain renderer drawing all 250,000 filled
//     rectangles headless at the same size (one vertex buffer, no viewer).
// Built with MV_OPEN3D_BASELINE (target bench_open3d_baseline, when libopen3d-dev is
// installed) the same file instead measures Open3D's visualizer drawing the same
// 250,000 points (range pixel centres, eq 14) at 1600 x 1000 while the view rotates.
#include <benchmark/benchmark.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <ctime>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <thread>

#ifdef MV_OPEN3D_BASELINE
#include <open3d/Open3D.h>

#include "geometry/range_projection.h"
#else
#include "apps/viewer/lod.h"
#include "apps/viewer/viewer_app.h"
#include "gl/renderer.h"
#endif
#include "geometry/error.h"
#include "sensor/range_image.h"
#include "sim/frame_directory.h"
#include "sim/simulate.h"
#include "io/kitti_scene.h"

namespace {
namespace fs = std::filesystem;
using namespace mv;

// An Xvfb of our own when there is no DISPLAY; stopped at exit.
struct DisplayServer {
  pid_t pid = -1;
  DisplayServer() {
    if (std::getenv("DISPLAY") || !fs::exists("/usr/bin/Xvfb")) return;
    for (int n = 170; n < 230; ++n) {
      const std::string sock = "/tmp/.X11-unix/X" + std::to_string(n);
      if (fs::exists(sock) || fs::exists("/tmp/.X" + std::to_string(n) + "-lock")) continue;
      const std::string disp = ":" + std::to_string(n);
      pid = ::fork();
      if (pid == 0) {
        ::execl("/usr/bin/Xvfb", "Xvfb", disp.c_str(), "-screen", "0", "1920x1200x24", "-nolisten", "tcp",
                static_cast<char*>(nullptr));
        ::_exit(127);
      }
      for (int i = 0; i < 100 && !fs::exists(sock); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(50));
      ::setenv("DISPLAY", disp.c_str(), 1);
      return;
    }
  }
  ~DisplayServer() {
    if (pid > 0) {
      ::kill(pid, SIGTERM);
      int st = 0;
      ::waitpid(pid, &st, 0);
    }
  }
};

const fs::path& work_dir() {
  static const fs::path d = fs::temp_directory_path() / ("mv_bench_viewer_" + std::to_string(::getpid()));
  return d;
}

// The simulated Fort Carson frame.
const std::string& fort_carson_scene() {
  static const std::string path = [] {
    const fs::path dir = work_dir() / "fort-carson";
    write_frame_directory(simulate_frame(SimOptions{}, "<bench>"), dir.string());
    return (dir / "scene.yaml").string();
  }();
  return path;
}

// The same scene with a 1000 x 250 LADAR of the same field of view: the real 120 x 24
// image upsampled (nearest pixel), no-returns filled at 200 m: 250,000 returns.
Scene big_range_scene() {
  Scene s = load_scene(fort_carson_scene());
  SceneData data = load_scene_data(s);
  for (SensorEntry& e : s.sensors) {
    if (e.sensor.kind != SensorKind::range) continue;
    const RangeImage& small = data.ranges.at(e.sensor.name);
    Pinhole& k = e.sensor.pinhole();
    const double fu = 1000.0 / k.width, fv = 250.0 / k.height;
    k.su *= fu, k.sv *= fv;
    k.tu = (k.tu + 0.5) * fu - 0.5, k.tv = (k.tv + 0.5) * fv - 0.5;
    k.width = 1000, k.height = 250;
    RangeImage big = RangeImage::no_returns(1000, 250);
    for (int v = 0; v < 250; ++v)
      for (int u = 0; u < 1000; ++u) {
        const float r = small.at(static_cast<int>(u / fu), static_cast<int>(v / fv));
        big.range_m[v * 1000 + u] = std::isfinite(r) ? r : 200.0f;
      }
    // 16-bit counts over the LADAR's 327 m (5 mm steps): millimetres would stop at 65 m.
    e.range_units = RangeUnits{RangeUnits::Encoding::raw_counts, 327.36, 65535};
    const std::string file = (work_dir() / "fort-carson" / "ladar_1000x250.png").string();
    save_range_image(file, big, e.range_units);
    e.data_file = file;
  }
  s.path = (work_dir() / "fort-carson" / "big.yaml").string();
  return s;
}

#ifdef MV_OPEN3D_BASELINE
// Open3D's legacy visualizer: one window, the 250,000 points (pixel centres of the
// 1000 x 250 LADAR in W, coloured by range), the view rotated a little every frame.
void BM_Open3DVisualizer250kRotating(benchmark::State& state) {
  const Scene s = big_range_scene();
  const SceneData data = load_scene_data(s);
  const Rig rig = s.rig();
  const std::size_t l = *rig.find_kind(SensorKind::range);
  const RangeImage& range = data.ranges.at(rig.sensor(l).name);
  const Pinhole& k = rig.sensor(l).pinhole();
  const Rigid3 world_from_range = rig.sensor_from_world(l).inverse();
  auto cloud = std::make_shared<open3d::geometry::PointCloud>();
  for (int v = 0; v < range.height; ++v)
    for (int u = 0; u < range.width; ++u) {
      const float r = range.at(u, v);
      if (!std::isfinite(r)) continue;
      cloud->points_.push_back(world_from_range * back_project_range(k, u, v, r));
      const double t = std::clamp((r - 80.0) / 40.0, 0.0, 1.0);
      cloud->colors_.emplace_back(t, 0.3, 1 - t);
    }
  open3d::visualization::Visualizer vis;
  if (!vis.CreateVisualizerWindow("Open3D baseline", 1600, 1000, 50, 50, true)) {
    state.SkipWithError("Open3D could not open a window");
    return;
  }
  vis.AddGeometry(cloud);
  for (int i = 0; i < 5; ++i) vis.PollEvents(), vis.UpdateRender();
  for (auto _ : state) {
    vis.GetViewControl().Rotate(5.0, 0.0);
    vis.PollEvents();
    vis.UpdateRender();
  }
  vis.DestroyVisualizerWindow();
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  state.counters["points"] = static_cast<double>(cloud->points_.size());
}
#else
using namespace mv::viewer;

struct Session {
  ViewerModel model;
  std::unique_ptr<ViewerApp> app;
  bool ok = false;
  Session(benchmark::State& state, bool big, bool all_panels, std::size_t lod_max_quads,
          const std::vector<std::string>& only = {}) {
    try {
      const bool opened = big ? model.open(big_range_scene(), "big") : model.open(fort_carson_scene());
      if (!opened) throw std::runtime_error(model.error());
      if (big) model.set_sensor_window(0, 400);
      ViewerAppOptions o;
      o.width = 1600, o.height = 1000;
      o.vsync = false;
      o.all_panels = all_panels;
      o.lod_max_quads = lod_max_quads;
      app = std::make_unique<ViewerApp>(model, o);
      if (!only.empty())
        for (const auto& p : app->panels()) app->set_panel_visible(p.name, std::find(only.begin(), only.end(), p.name) != only.end());
      for (int i = 0; i < 5; ++i) app->frame();  // layout, first renders, shader compiles
      ok = true;
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
    }
  }
};

// KITTI 000001 (its 120,268-point HDL-64E sweep over camera 2) in one panel; skipped
// without the shared data.
struct KittiSession {
  ViewerModel model;
  std::unique_ptr<ViewerApp> app;
  bool ok = false;
  KittiSession(benchmark::State& state, const std::string& panel) {
    const fs::path kitti = fs::path(MODELVIEW_SHARED_DIR) / "data/kitti-object-vis";
    if (!fs::exists(kitti)) {
      state.SkipWithError("shared data absent");
      return;
    }
    try {
      const std::string scene = (work_dir() / "kitti" / "scene.yaml").string();
      fs::create_directories(work_dir() / "kitti");
      import_kitti_frame(kitti.string(), "000001", scene);
      if (!model.open(scene)) throw std::runtime_error(model.error());
      ViewerAppOptions o;
      o.width = 1600, o.height = 1000;
      o.vsync = false;
      app = std::make_unique<ViewerApp>(model, o);
      for (const auto& p : app->panels()) app->set_panel_visible(p.name, p.name == panel);
      for (int i = 0; i < 5; ++i) app->frame();
      ok = true;
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
    }
  }
};

void orbit_step(ViewerModel& m) {
  OrbitCamera c = m.camera();
  c.azimuth += 0.02;
  m.set_camera(c);
}

// CPU seconds of the whole process (every thread: llvmpipe's rasterizer threads too).
double process_cpu_s() {
  timespec t{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// Per frame: process CPU milliseconds since cpu0 (the machine is shared: wall time alone
// depends on the load), and the offscreen panel renders.
void report(benchmark::State& state, Session& s, double cpu0, std::uint64_t renders0) {
  const double n = std::max<double>(1, static_cast<double>(state.iterations()));
  state.counters["proc_cpu_ms"] = 1e3 * (process_cpu_s() - cpu0) / n;
  std::uint64_t renders = 0;
  for (const auto& p : s.app->panels()) renders += p.renders;
  state.counters["renders"] = static_cast<double>(renders - renders0) / n;
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
  int open = 0;
  for (const auto& p : s.app->panels()) open += p.visible && p.error.empty();
  state.counters["panels"] = open;
}

// Fort Carson, every panel, nothing changes: textures reused.
void BM_FortCarsonAllPanelsAtRest(benchmark::State& state) {
  Session s(state, false, true, 60000);
  if (!s.ok) return;
  std::uint64_t renders0 = 0;
  for (const auto& p : s.app->panels()) renders0 += p.renders;
  const double cpu0 = process_cpu_s();
  for (auto _ : state) s.app->frame();
  report(state, s, cpu0, renders0);
}

// Fort Carson, every panel, the 3-D views orbit every frame (moving: no MSAA).
void BM_FortCarsonAllPanelsOrbiting(benchmark::State& state) {
  Session s(state, false, true, 60000);
  if (!s.ok) return;
  std::uint64_t renders0 = 0;
  for (const auto& p : s.app->panels()) renders0 += p.renders;
  const double cpu0 = process_cpu_s();
  s.app->set_moving(true);
  for (auto _ : state) {
    orbit_step(s.model);
    s.app->frame();
  }
  report(state, s, cpu0, renders0);
}

// The same at full quality (4x MSAA on every re-render).
void BM_FortCarsonAllPanelsOrbitingFullQuality(benchmark::State& state) {
  Session s(state, false, true, 60000);
  if (!s.ok) return;
  std::uint64_t renders0 = 0;
  for (const auto& p : s.app->panels()) renders0 += p.renders;
  const double cpu0 = process_cpu_s();
  s.app->set_moving(false);
  for (auto _ : state) {
    orbit_step(s.model);
    s.app->frame();
  }
  report(state, s, cpu0, renders0);
}

// 250,000 range rectangles in the range-3d panel, orbiting; state.range(0) = LOD limit.
void BM_Range250kOrbiting(benchmark::State& state) {
  Session s(state, true, false, static_cast<std::size_t>(state.range(0)), {"range-3d"});
  if (!s.ok) return;
  std::uint64_t renders0 = 0;
  for (const auto& p : s.app->panels()) renders0 += p.renders;
  const double cpu0 = process_cpu_s();
  s.app->set_moving(true);
  for (auto _ : state) {
    orbit_step(s.model);
    s.app->frame();
  }
  report(state, s, cpu0, renders0);
  state.counters["lod_max_quads"] = static_cast<double>(state.range(0));
}

// The same panel at rest: no re-render.
void BM_Range250kAtRest(benchmark::State& state) {
  Session s(state, true, false, 60000, {"range-3d"});
  if (!s.ok) return;
  std::uint64_t renders0 = 0;
  for (const auto& p : s.app->panels()) renders0 += p.renders;
  const double cpu0 = process_cpu_s();
  for (auto _ : state) s.app->frame();
  report(state, s, cpu0, renders0);
}

// Every panel open on the 250,000-rectangle scene, orbiting with LOD.
void BM_Range250kAllPanelsOrbiting(benchmark::State& state) {
  Session s(state, true, true, 60000);
  if (!s.ok) return;
  std::uint64_t renders0 = 0;
  for (const auto& p : s.app->panels()) renders0 += p.renders;
  const double cpu0 = process_cpu_s();
  s.app->set_moving(true);
  for (auto _ : state) {
    orbit_step(s.model);
    s.app->frame();
  }
  report(state, s, cpu0, renders0);
}

// 120,268 lidar points over camera 2 (lidar-over-color), redrawn every frame: the range
// window changes each frame, so the points are projected (distortion model, CPU) and
// the picture uploaded again.
void BM_Kitti120kOverImageRedrawn(benchmark::State& state) {
  KittiSession s(state, "lidar-over-color");
  if (!s.ok) return;
  std::uint64_t renders0 = 0;
  for (const auto& p : s.app->panels()) renders0 += p.renders;
  const double cpu0 = process_cpu_s();
  int i = 0;
  for (auto _ : state) {
    s.model.set_sensor_window(0, 60 + (i++ % 2));
    s.app->frame();
  }
  std::uint64_t renders = 0;
  for (const auto& p : s.app->panels()) renders += p.renders;
  state.counters["proc_cpu_ms"] = 1e3 * (process_cpu_s() - cpu0) / std::max<double>(1, static_cast<double>(state.iterations()));
  state.counters["renders"] = static_cast<double>(renders - renders0) / std::max<double>(1, static_cast<double>(state.iterations()));
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// The same panel at rest (its texture reused).
void BM_Kitti120kOverImageAtRest(benchmark::State& state) {
  KittiSession s(state, "lidar-over-color");
  if (!s.ok) return;
  for (auto _ : state) s.app->frame();
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// The sweep and the labelled boxes in 3-D (lidar-3d: GPU points), orbiting.
void BM_Kitti120kPoints3dOrbiting(benchmark::State& state) {
  KittiSession s(state, "lidar-3d");
  if (!s.ok) return;
  s.app->set_moving(true);
  for (auto _ : state) {
    orbit_step(s.model);
    s.app->frame();
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

// The plain renderer: the full 250,000-rectangle display, one buffer, headless, 1600 x 1000.
void BM_Range250kPlainRenderer(benchmark::State& state) {
  std::unique_ptr<HeadlessRenderer> r;
  try {
    r = std::make_unique<HeadlessRenderer>(1);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  ViewerModel m;
  if (!m.open(big_range_scene(), "big")) {
    state.SkipWithError(m.error().c_str());
    return;
  }
  m.set_sensor_window(0, 400);
  Display d = m.build("range-3d", 1600, 1000);
  state.counters["quads"] = static_cast<double>(quad_count(d));
  r->draw_only(d, 1600, 1000);
  for (auto _ : state) {
    OrbitCamera c = std::get<OrbitCamera>(d.camera);
    c.azimuth += 0.02;
    d.camera = c;
    r->draw_only(d, 1600, 1000);
  }
  state.counters["fps"] = benchmark::Counter(static_cast<double>(state.iterations()), benchmark::Counter::kIsRate);
}

#endif
}  // namespace

#ifdef MV_OPEN3D_BASELINE
BENCHMARK(BM_Open3DVisualizer250kRotating)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3);
#else
BENCHMARK(BM_FortCarsonAllPanelsAtRest)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3);
BENCHMARK(BM_FortCarsonAllPanelsOrbiting)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3);
BENCHMARK(BM_FortCarsonAllPanelsOrbitingFullQuality)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3);
BENCHMARK(BM_Range250kOrbiting)->Arg(60000)->Arg(1 << 30)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3);
BENCHMARK(BM_Range250kAtRest)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3);
BENCHMARK(BM_Range250kAllPanelsOrbiting)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3);
BENCHMARK(BM_Range250kPlainRenderer)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3);
BENCHMARK(BM_Kitti120kOverImageAtRest)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3);
BENCHMARK(BM_Kitti120kOverImageRedrawn)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3);
BENCHMARK(BM_Kitti120kPoints3dOrbiting)->Unit(benchmark::kMillisecond)->UseRealTime()->MinTime(3);
#endif

int main(int argc, char** argv) {
  DisplayServer server;  // before any window; stopped after the benchmarks
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  std::error_code ec;
  fs::remove_all(work_dir(), ec);
  return 0;
}
