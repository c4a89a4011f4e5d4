// bench_import: importing the shared Chrono vehicle meshes (../shared/data/chrono-vehicle-
// meshes, OBJ) into BREP models — the checks, assimp's parse, the coplanar-face merge and
// the edge table — against the named baseline, assimp's bare ReadFile of the same file
// (no post-processing): the least any importer built on assimp does. The ratio is
// ModelView's cost over assimp's. Figures: docs/benchmarks.md.
#include <benchmark/benchmark.h>

#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#include <filesystem>
#include <string>
#include <vector>

#include "model/import.h"

namespace {

namespace fs = std::filesystem;

struct Mesh {
  std::string name, path;
};

std::vector<Mesh> chrono_meshes() {
  const fs::path dir = fs::path(MODELVIEW_SHARED_DIR) / "data" / "chrono-vehicle-meshes";
  const std::vector<Mesh> wanted = {
      {"hmmwv", "hmmwv/hmmwv_chassis_simple.obj"}, {"m113", "M113/meshes/Chassis.obj"},
      {"suv", "Nissan_Patrol/suv_chassis.obj"},    {"van", "VW_microbus/van_chassis.obj"},
      {"gclass", "gclass/gd250_Chassis.obj"},      {"sedan", "sedan/sedan_chassis_vis.obj"}};
  std::vector<Mesh> found;
  for (const Mesh& m : wanted)
    if (fs::exists(dir / m.path)) found.push_back({m.name, (dir / m.path).string()});
  return found;
}

void BM_ImportModel(benchmark::State& state, const std::string& path) {
  mv::ImportOptions o;
  o.up = mv::Axis::pos_z;
  o.forward = mv::Axis::pos_x;
  for (auto _ : state) benchmark::DoNotOptimize(mv::import_model(path, o).faces.size());
}

void BM_AssimpReadFileBaseline(benchmark::State& state, const std::string& path) {
  for (auto _ : state) {
    Assimp::Importer importer;
    const aiScene* s = importer.ReadFile(path, 0);
    if (!s) state.SkipWithError("assimp could not read the file");
    benchmark::DoNotOptimize(s);
  }
}

}  // namespace

int main(int argc, char** argv) {
  for (const Mesh& m : chrono_meshes()) {
    benchmark::RegisterBenchmark(("BM_ImportModel/" + m.name).c_str(), BM_ImportModel, m.path)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("BM_AssimpReadFileBaseline/" + m.name).c_str(), BM_AssimpReadFileBaseline, m.path)
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
