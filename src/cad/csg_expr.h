// cad/csg_expr.h (internal to cad/)
// A region's solid as an expression DAG over leaf instances (solid, placement), as
// cad/csg.cc evaluates it. Written so evaluation is cheap on real descriptions:
//  - nested unions are flattened into one n-ary union (merged pairwise, balanced,
//    instead of a left-deep chain whose every step re-corefines everything so far);
//  - a subtraction chain ((A - B1) - B2) - ... is A - (B1 u B2 u ...), the cutters
//    that miss A dropped before any corefinement;
//  - a combination instanced twice at the same placement in one region (a hull
//    subtracted from several fillers) is one node, evaluated once.
// Lengths in millimetres, in the frame of the object evaluated.
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <cstddef>
#include <string>
#include <vector>

#include "cad/brlcad_db.h"
#include "cad/csg.h"

namespace mv::brlcad::detail {

struct LeafInstance {
  const Solid* solid = nullptr;  // null: an empty combination (the empty set)
  Eigen::Matrix4d object_from_solid = Eigen::Matrix4d::Identity();
  // Set by hollow_coaxial_tubes: this tgc minus a coaxial bore of the same extent, the
  // bore's radius as fractions of the tgc's at its base and top (tessellate_bored).
  std::optional<std::array<double, 2>> bore;
};

struct Expr {
  enum class Kind { leaf, union_all, difference, intersection };
  Kind kind = Kind::leaf;
  std::size_t leaf = 0;               // index into RegionProgram::leaves (leaf)
  std::vector<std::size_t> children;  // node indices; difference: [0] the base, then the cutters
};

struct RegionProgram {
  std::string name;
  std::string path;  // names from the object down to the region, '/'-separated
  const Combination* region = nullptr;  // null: a bare solid above region level
  std::vector<LeafInstance> leaves;
  std::vector<Expr> nodes;  // a DAG over these indices, in no particular order; evaluation starts at root
  std::size_t root = 0;
};

// Walks `object` down to its regions (csg.h gives the semantics). Throws
// InputError(path, ...) for unknown names and past the limits of `options`.
std::vector<RegionProgram> region_programs(const Database& db, const std::string& object, const CsgOptions& options,
                                           const std::string& path);

// Rewrites `tgc - inner - ...`, where inner is a right circular tgc on the same axis with
// the same base and height (a tube, a rim, a bushing: the commonest idiom of vehicle
// descriptions) into one bored leaf, so the tube is tessellated directly rather than
// corefined: corefining the coincident end caps in exact arithmetic is what costs
// (0.3-0.5 s a tube). Several such cutters nested inside the widest one are absorbed
// by it; cutters of any other kind stay booleans. Exact in the result: the bore's
// surface is the same set of points.
void hollow_coaxial_tubes(RegionProgram& program);

}  // namespace mv::brlcad::detail
