// bench_import: importing the shared vehicle meshes (testing/shared_meshes.h: the Chrono
// OBJ bodies and the glTF milk truck, each with its axes) into BREP models — the checks,
// assimp's parse, the coplanar-face merge and the edge table — against the named
// baseline, assimp's bare ReadFile of the same file (no post-processing): the least any
// importer built on assimp does. The ratio is ModelView's cost over assimp's. Figures:
// docs/benchmarks.md.
#include <benchmark/benchmark.h>

#include <assimp/Importer.hpp>
#include <assimp/scene.h>
#include <string>
#include <vector>

#include "model/import.h"
#include "testing/shared_meshes.h"

namespace {

void BM_ImportModel(benchmark::State& state, const mv::testing_meshes::SharedMesh& m) {
  for (auto _ : state) benchmark::DoNotOptimize(mv::import_model(m.path, m.import).faces.size());
}

void BM_AssimpReadFileBaseline(benchmark::State& state, const mv::testing_meshes::SharedMesh& m) {
  for (auto _ : state) {
    Assimp::Importer importer;
    const aiScene* s = importer.ReadFile(m.path, 0);
    if (!s) state.SkipWithError("assimp could not read the file");
    benchmark::DoNotOptimize(s);
  }
}

}  // namespace

int main(int argc, char** argv) {
  for (const mv::testing_meshes::SharedMesh& m : mv::testing_meshes::shared_vehicle_meshes(MODELVIEW_SHARED_DIR)) {
    benchmark::RegisterBenchmark(("BM_ImportModel/" + m.name).c_str(), BM_ImportModel, m)->Unit(benchmark::kMillisecond);
    benchmark::RegisterBenchmark(("BM_AssimpReadFileBaseline/" + m.name).c_str(), BM_AssimpReadFileBaseline, m)
        ->Unit(benchmark::kMillisecond);
  }
  benchmark::Initialize(&argc, argv);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
