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
#include <cstddef>
#include <string>
#include <vector>

#include "cad/brlcad_db.h"
#include "cad/csg.h"

namespace mv::brlcad::detail {

struct LeafInstance {
  const Solid* solid = nullptr;  // null: an empty combination (the empty set)
  Eigen::Matrix4d object_from_solid = Eigen::Matrix4d::Identity();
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

}  // namespace mv::brlcad::detail
