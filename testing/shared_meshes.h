// testing/shared_meshes.h (tests and benchmarks only)
// The vehicle meshes users bring, as the benchmark and the truth-start tests use them:
// the shared Project Chrono OBJ bodies and the glTF milk truck (../shared/data, each
// folder's SOURCE.md), with the axes and units their sources document. Only the files
// present are returned, so callers skip cleanly when ../shared is absent.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

#include "model/import.h"

namespace mv::testing_meshes {

struct SharedMesh {
  std::string name;     // short name for tables: "hmmwv", "m113", ...
  std::string path;     // absolute path of the mesh file
  ImportOptions import; // axes and units of the file
};

// `shared_dir`: the ../shared folder (MODELVIEW_SHARED_DIR in tests and benchmarks).
inline std::vector<SharedMesh> shared_vehicle_meshes(const std::filesystem::path& shared_dir) {
  ImportOptions chrono;  // Chrono/ISO vehicle frame: x forward, y left, z up, metres
  chrono.up = Axis::pos_z;
  chrono.forward = Axis::pos_x;
  ImportOptions gltf;  // glTF 2.0: +y up, metres; the milk truck drives along +x
  gltf.up = Axis::pos_y;
  gltf.forward = Axis::pos_x;
  const std::filesystem::path c = shared_dir / "data" / "chrono-vehicle-meshes";
  const std::filesystem::path g = shared_dir / "data" / "gltf-vehicles";
  const std::vector<SharedMesh> all = {
      {"m113", (c / "M113/meshes/Chassis.obj").string(), chrono},
      {"hmmwv", (c / "hmmwv/hmmwv_chassis_simple.obj").string(), chrono},
      {"mtv", (c / "mtv/meshes/m1078_front.obj").string(), chrono},
      {"sedan", (c / "sedan/sedan_chassis_vis.obj").string(), chrono},
      {"van", (c / "VW_microbus/van_chassis.obj").string(), chrono},
      {"suv", (c / "Nissan_Patrol/suv_chassis.obj").string(), chrono},
      {"gclass", (c / "gclass/gd250_Chassis.obj").string(), chrono},
      {"man", (c / "MAN_Kat1/meshes/MAN_5t_chassis.obj").string(), chrono},
      {"milktruck", (g / "CesiumMilkTruck/CesiumMilkTruck.gltf").string(), gltf},
  };
  std::vector<SharedMesh> found;
  for (const SharedMesh& m : all)
    if (std::filesystem::exists(m.path)) found.push_back(m);
  return found;
}

}  // namespace mv::testing_meshes
