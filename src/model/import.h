// model/import.h
// Loading CAD meshes (OBJ, PLY, STL, OFF, glTF, ... through assimp) into the BREP
// of model/model.h, converting units and axes into the model frame (+y up, +x
// forward, metres; the origin the file's own unless ImportOptions::recentre) and merging adjacent coplanar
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

// Axis conversion: the source axis `forward` becomes the model's +x, `up` its +y,
// and forward x up its +z (right-handed, so a rotation, never a mirror):
//   p_in_model = metres_per_unit * R * (node transform * p_in_source),
//   R = [forward; up; forward x up] (rows, as source unit vectors); then, with
//   `recentre`, the origin moved to the bounding box centre.
// Chrono meshes (x forward, y left, z up): up = +z, forward = +x -> model z = -y = right.
// "<home>/.cache/modelview/brlcad", home from the user's passwd entry; empty when
// there is none (then nothing is cached).
std::string default_cache_dir();

struct ImportOptions {
  Axis up = Axis::pos_y;       // the source's up axis (Chrono meshes: +z)
  Axis forward = Axis::pos_x;  // the source's forward axis (Chrono meshes: +x); must differ from +-up
  double metres_per_unit = 1.0;  // unit conversion: 0.0254 for inches, 0.001 for mm
  // Adjacent triangles of the same surface whose normals differ by less than this
  // merge into one face when each is also within `coplanar_tolerance_m` of the
  // growing face's (area-weighted) plane — so a finely tessellated curve does not
  // creep into one non-planar "face". Range [0, 90) degrees; 0 disables merging.
  double merge_angle_deg = 1.0;
  double coplanar_tolerance_m = 1e-3;  // metres, >= 0
  // Vertices closer than this (metres, >= 0) are welded into the first one seen
  // before building edges; triangles whose twice-area is below its square, or
  // that are collinear to rounding, are degenerate and dropped.
  double weld_tolerance_m = 1e-5;
  // Whether the model frame is the file's own (false: a pose refers to the frame the
  // user's file has, only axes and units converted) or has its origin moved to the
  // bounding box centre (true: recentre()).
  bool recentre = false;
  // Meshes only: when set, each model axis is scaled (about the bounding box centre,
  // after the axis rule and metres_per_unit) so the bounding box is this size:
  // length along +x, height along +y, width along +z (metres, each in (0, 1000]) — a
  // library mesh standing in for a labelled box (io/box_models.h). Triangles keep
  // their winding (the scales are positive). Unset: no fitting.
  std::optional<Eigen::Vector3d> fit_size_m;
  // BRL-CAD databases only (cad/brlcad_model.h): the object to import; empty for
  // every top-level object. A mesh import refuses a non-empty one.
  std::string object;
  // BRL-CAD databases only: where evaluated regions are kept (cad/csg_cache.h), so the
  // booleans run once per file, object and tolerance. Default: default_cache_dir();
  // empty: no cache.
  std::string brlcad_cache_dir = default_cache_dir();
  // BRL-CAD databases only: the tessellation tolerance of the primitives (as
  // cad/primitives.h TessellationTolerance; 0 = unset, at least one set, each set one
  // met): a chord's distance from the surface relative to the object's size (the
  // diagonal of its bounding box), in millimetres, relative to the curve's own radius,
  // and the angle between neighbouring facets in degrees.
  double brlcad_tolerance_object_relative = 5e-5;
  double brlcad_tolerance_absolute_mm = 0.0;
  double brlcad_tolerance_relative = 0.0;
  double brlcad_tolerance_normal_deg = 0.0;
  bool operator==(const ImportOptions&) const = default;
};

inline constexpr double kMaxFitSizeM = 1000;  // ImportOptions::fit_size_m's bound, metres

// The options a file's format implies before the user says more: a BRL-CAD database
// (extension .asc) is in millimetres, +z up, +x forward (BRL-CAD's convention:
// metres_per_unit 0.001, up +z, forward +x); every other file ImportOptions{}.
ImportOptions import_defaults_for(const std::string& path);
// Whether the file is a BRL-CAD ASCII database (by its extension, .asc in any case).
bool is_brlcad_database(const std::string& path);

// The linear map p_model = M p_source of `options` (the axis rule above, times
// metres_per_unit). Throws InputError(path, "metres_per_unit" | "up/forward", ...).
Eigen::Matrix3d model_from_source(const std::string& path, const ImportOptions& options);

// What an import did, for the user and for tests.
struct ImportReport {
  std::size_t source_triangles = 0;
  std::size_t degenerate_triangles_dropped = 0;
  std::size_t merged_faces = 0;
  std::size_t edges = 0;
};
// Throws InputError(path, ...) when the file is missing, a directory, empty,
// truncated or otherwise unreadable by assimp, or has no non-degenerate triangles,
// and InputError(path, "up/forward" | "metres_per_unit" | <option name>, ...) for
// bad options. Points and lines in the file are ignored. Node transforms are
// applied (a mirroring one has its triangles re-wound). Degenerate (zero-area)
// triangles are dropped and counted in the report.
// Surfaces: one per named material (named after it, albedo = its diffuse or base
// colour clamped to [0, 1]); meshes with no named material (assimp's
// "DefaultMaterial") get one surface per mesh name ("mesh_<i>" when unnamed) and
// the default Material. The model is named after the file's stem.
Model import_model(const std::string& path, const ImportOptions& options = {}, ImportReport* report = nullptr);

// Builds the BREP from a triangle soup already in the model frame (metres):
// welds vertices, drops degenerate triangles, merges coplanar neighbours of the
// same surface into faces, and derives edges (creases and boundaries only).
// triangle_surface[i] is the surface index of triangle i; triangles should be
// counter-clockwise seen from outside. Does not recentre.
// - Model::vertices holds only the welded vertices some triangle uses, in order of
//   first use; faces are ordered by their first triangle.
// - Face: normal = normalised sum of triangle cross products (area weighted),
//   offset = normal . area-weighted centroid, area = sum of triangle areas,
//   boundary_vertices = the longest (by perimeter) loop of the face's boundary
//   sides, counter-clockwise seen from outside when the input is consistently wound.
// - Edge: one per triangle side between two different faces (a crease; face_a is
//   the lower face index and v0 -> v1 runs counter-clockwise around face_a), or on
//   one face only (a boundary). A model edge split by a vertex is two Edges.
// - A side shared by more than two triangles (solids touching along an edge,
//   fins, duplicated triangles) is paired greedily, best first: opposite winding,
//   then the same surface, then the most nearly parallel normals; leftover sides
//   are boundary edges. So separate closed solids that touch keep their own creases.
// Throws InputError(name, key, ...) for out-of-range vertex or surface indices
// ("triangles[i]", "triangle_surface[i]"), a size mismatch, non-finite positions
// ("positions[i]"), bad options, or when no non-degenerate triangle remains.
Model build_brep(std::string name, const std::vector<Eigen::Vector3d>& positions,
                 const std::vector<std::array<int, 3>>& triangles, const std::vector<int>& triangle_surface,
                 std::vector<Surface> surfaces, const ImportOptions& options = {}, ImportReport* report = nullptr);

// Translates the model so its origin is the centre of its bounding box (model.h);
// face offsets move with it. An empty model is left as it is.
void recentre(Model& model);

}  // namespace mv
