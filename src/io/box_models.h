// io/box_models.h
// A labelled 3-D box as a model file: what the importers write for each labelled
// vehicle, so every display and `match` have a model of the labelled size.
#pragma once

#include <string>
#include <vector>

#include "scene/scene.h"

namespace mv {

// Writes a closed box mesh (OBJ, metres): length along +x, height along +y, width along
// +z, centred on the origin, faces wound outward. Atomically; refuses (InputError) to
// replace any of `inputs`.
void write_box_model(const std::string& path, double length, double height, double width,
                     const std::vector<std::string>& inputs);

// The scene's entry for a box written by write_box_model: `source` relative to the
// scene's folder, axes as written (+y up, +x the nose), origin the box's centre, at
// `world_from_model` (metres).
ModelEntry box_model_entry(const std::string& name, const std::string& source, const Rigid3& world_from_model);

// The model standing for a labelled vehicle of class `vehicle_class` (any case: car,
// van, truck, bus, tram, trailer, construction_vehicle): the library entry named after
// the class in lower case, else the entry named "vehicle", a mesh fitted to the box
// (ImportOptions::fit_size_m = length, height, width; built-ins and BRL-CAD databases
// keep their true size), its origin the bounding box centre, which is the box's
// centre; with neither, or no library, a box OBJ written to
// `out_dir`/boxes/<name>.obj (its path in box_file). Placed at world_from_box (metres).
struct VehicleModel {
  ModelEntry entry;
  std::string box_file;  // empty when a library mesh stands for the vehicle
};
VehicleModel vehicle_model(const std::string& name, const std::string& vehicle_class, double length, double height,
                           double width, const Rigid3& world_from_box, const std::vector<ModelEntry>* library,
                           const std::string& out_dir, const std::vector<std::string>& inputs);

// Throws InputError(path, "is an input of the import ...") when `path` names one of
// `inputs` (the same file, through any path).
void require_not_an_input(const std::string& path, const std::vector<std::string>& inputs);

}  // namespace mv
