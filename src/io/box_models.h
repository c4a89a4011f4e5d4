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

// Throws InputError(path, "is an input of the import ...") when `path` names one of
// `inputs` (the same file, through any path).
void require_not_an_input(const std::string& path, const std::vector<std::string>& inputs);

}  // namespace mv
