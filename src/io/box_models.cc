#include "io/box_models.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>

#include "geometry/error.h"
#include "geometry/file_io.h"

namespace mv {
namespace fs = std::filesystem;

void require_not_an_input(const std::string& path, const std::vector<std::string>& inputs) {
  std::error_code ec;
  for (const std::string& in : inputs)
    if (!in.empty() && fs::exists(path, ec) && fs::equivalent(path, in, ec))
      throw InputError(path, "is an input of the import: give another --out");
}

ModelEntry box_model_entry(const std::string& name, const std::string& source, const Rigid3& world_from_model) {
  ModelEntry m;
  m.name = name;
  m.source = source;
  m.import.up = Axis::pos_y;
  m.import.forward = Axis::pos_x;
  m.import.recentre = true;
  m.world_from_model = world_from_model;
  return m;
}

void write_box_model(const std::string& path, double length, double height, double width,
                     const std::vector<std::string>& inputs) {
  require_not_an_input(path, inputs);
  std::string out = "# a labelled 3-D box (modelview import)\n";
  for (int i = 0; i < 8; ++i)
    out += "v " + std::to_string((i & 1 ? 0.5 : -0.5) * length) + " " + std::to_string((i & 2 ? 0.5 : -0.5) * height) +
           " " + std::to_string((i & 4 ? 0.5 : -0.5) * width) + "\n";
  // Counter-clockwise seen from outside (1-based vertex numbers).
  out += "f 1 5 7 3\nf 2 4 8 6\nf 1 2 6 5\nf 3 7 8 4\nf 1 3 4 2\nf 5 6 8 7\n";
  fs::create_directories(fs::path(path).parent_path());
  write_atomically(path, [&](const std::string& tmp) { std::ofstream(tmp, std::ios::binary) << out; });
}

VehicleModel vehicle_model(const std::string& name, const std::string& vehicle_class, double length, double height,
                           double width, const Rigid3& world_from_box, const std::vector<ModelEntry>* library,
                           const std::string& out_dir, const std::vector<std::string>& inputs) {
  std::string key = vehicle_class;
  for (char& c : key) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  const ModelEntry* from_library = nullptr;
  if (library)
    for (const std::string& wanted : {key, std::string("vehicle")}) {
      const auto it = std::find_if(library->begin(), library->end(), [&](const ModelEntry& e) { return e.name == wanted; });
      if (it != library->end()) {
        from_library = &*it;
        break;
      }
    }
  VehicleModel out;
  if (from_library) {
    out.entry = *from_library;
    out.entry.name = name;
    // Built-in models and BRL-CAD databases keep their own (true) size; meshes are fitted.
    const bool mesh = !out.entry.source.starts_with("builtin:") && !is_brlcad_database(out.entry.source);
    if (mesh) out.entry.import.fit_size_m = Eigen::Vector3d(length, height, width);
    out.entry.import.recentre = true;
    out.entry.world_from_model = world_from_box;
    return out;
  }
  const std::string relative = "boxes/" + name + ".obj";
  out.box_file = (fs::path(out_dir) / relative).string();
  write_box_model(out.box_file, length, height, width, inputs);
  out.entry = box_model_entry(name, relative, world_from_box);
  return out;
}

}  // namespace mv
