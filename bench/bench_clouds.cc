// bench_clouds: reading the shared real point clouds (KITTI HDL-64E sweeps, the
// nuScenes HDL-32E sweep, PJLab's ascii and LZF-compressed PCD) and importing a whole
// KITTI frame as a scene (calibration, labels, image, sweep; the scene and box files
// written), against the named baseline: reading the same file's bytes into memory, the
// least any reader does. The ratio is the parse's cost over the read's. Target (issue
// 14): a 120k-point sweep imported with its scene in <= 100 ms. Figures: docs/recordings.md.
#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>
#include <vector>

#include "geometry/file_io.h"
#include "io/kitti_scene.h"
#include "sensor/point_cloud_io.h"

namespace {
namespace fs = std::filesystem;

void BM_ReadCloud(benchmark::State& state, const std::string& path) {
  for (auto _ : state) benchmark::DoNotOptimize(mv::read_point_cloud(path).size());
}

void BM_ReadBytesBaseline(benchmark::State& state, const std::string& path) {
  for (auto _ : state) benchmark::DoNotOptimize(mv::read_file(path, std::uintmax_t{2} << 30).size());
}

void BM_ImportKittiFrame(benchmark::State& state, const std::string& dir, const std::string& frame) {
  const fs::path out = fs::temp_directory_path() / "mv_bench_kitti" / frame / "scene.yaml";
  fs::create_directories(out.parent_path());
  for (auto _ : state) benchmark::DoNotOptimize(mv::import_kitti_frame(dir, frame, out.string()).models.size());
  fs::remove_all(out.parent_path());
}

}  // namespace

int main(int argc, char** argv) {
  const fs::path data = fs::path(MODELVIEW_SHARED_DIR) / "data";
  std::vector<std::string> clouds;
  for (const char* f : {"kitti-object-vis/training/velodyne/000000.bin", "kitti-object-vis/training/velodyne/000001.bin",
                        "kitti-object-vis/training/velodyne/000002.bin", "lidar-camera-pjlab/manual_calib/0.pcd",
                        "lidar-camera-pjlab/auto_calib/calib.pcd"})
    if (fs::exists(data / f)) clouds.push_back((data / f).string());
  if (fs::exists(data / "nuscenes-sample"))
    for (const auto& e : fs::directory_iterator(data / "nuscenes-sample"))
      if (e.path().string().ends_with(".pcd.bin")) clouds.push_back(e.path().string());
  for (const std::string& c : clouds) {
    const std::string name = fs::path(c).parent_path().filename().string() + "/" + fs::path(c).filename().string();
    benchmark::RegisterBenchmark(("BM_ReadCloud/" + name).c_str(), BM_ReadCloud, c)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("BM_ReadBytesBaseline/" + name).c_str(), BM_ReadBytesBaseline, c)
        ->Unit(benchmark::kMillisecond);
  }
  if (fs::exists(data / "kitti-object-vis"))
    for (const char* frame : {"000000", "000001", "000002"})
      benchmark::RegisterBenchmark((std::string("BM_ImportKittiFrame/") + frame).c_str(), BM_ImportKittiFrame,
                                   (data / "kitti-object-vis").string(), std::string(frame))
          ->Unit(benchmark::kMillisecond);
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
