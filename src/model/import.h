// model/import.h
// Loading CAD meshes (OBJ, PLY, STL, OFF, glTF, ... through assimp) into the BREP
// of model/model.h, converting units and axes into the model frame (+y up, +x
// forward, origin at the model centre, metres) and merging adjacent coplanar
// triangles into single faces so internal triangle edges are not model edges.
#pragma once

#include <optional>
#include <string>
#include <string_view>

#include "model/model.h"

namespace mv {

// A signed axis of the source file's coordinates: "+x", "-x", "+y", "-y", "+z", "-z".
enum class Axis { pos_x, neg_x, pos_y, neg_y, pos_z, neg_z };
const char* to_string(Axis a);
// Parses "+x" / "x" / "-z" ...; empty optional when not an axis.
std::optional<Axis> axis_from_string(std::string_view s);

struct ImportOptions {
  Axis up = Axis::pos_y;       // the source's up axis (Chrono meshes: +z)
  Axis forward = Axis::pos_x;  // the source's forward axis (Chrono meshes: +x)
  double metres_per_unit = 1.0;  // unit conversion: 0.0254 for inches, 0.001 for mm
  // Adjacent triangles whose normals differ by less than this merge into one face
  // when they are also coplanar within `coplanar_tolerance_m`.
  double merge_angle_deg = 1.0;
  double coplanar_tolerance_m = 1e-3;
  // Vertices closer than this are welded into one before building edges.
  double weld_tolerance_m = 1e-5;
  bool operator==(const ImportOptions&) const = default;
};

// What an import did, for the user and for tests.
struct ImportReport {
  std::size_t source_triangles = 0;
  std::size_t degenerate_triangles_dropped = 0;
  std::size_t merged_faces = 0;
  std::size_t edges = 0;
};
// Throws InputError(path, ...) when the file is missing, a directory, empty,
// truncated or otherwise unreadable by assimp, or has no non-degenerate triangles.
// Degenerate (zero-area) triangles are dropped and counted in the report.
// Every material/mesh of the source becomes one Surface named after it.
Model import_model(const std::string& path, const ImportOptions& options = {}, ImportReport* report = nullptr);

// Builds the BREP from a triangle soup already in the model frame (metres):
// welds vertices, drops degenerate triangles, merges coplanar neighbours of the
// same surface into faces, and derives edges (creases and boundaries only).
// triangle_surface[i] is the surface index of triangle i.
Model build_brep(std::string name, const std::vector<Eigen::Vector3d>& positions,
                 const std::vector<std::array<int, 3>>& triangles, const std::vector<int>& triangle_surface,
                 std::vector<Surface> surfaces, const ImportOptions& options = {}, ImportReport* report = nullptr);

// Translates the model so its origin is the centre of its bounding box (model.h).
void recentre(Model& model);

}  // namespace mv
