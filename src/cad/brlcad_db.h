// cad/brlcad_db.h
// A BRL-CAD database as read from its ASCII dump (`g2asc` output, `.asc`): the solids
// (primitives), the combinations and regions with their boolean trees and placement
// matrices, and the region attributes. Both dump formats are read:
//  - v4, the line format ("I ..." ident, "S" solid, "C" combination followed by its "M"
//    member records and shader lines, "m" colour table), and
//  - v5, the Tcl format ("title", "units", "put {name} <kind> ...", "attr set ...").
// Every length here is in millimetres in the database's own frame (BRL-CAD: +z up),
// whatever the file's `units` line says: g2asc always writes millimetres.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace mv::brlcad {

// ARB8: eight vertices in BRL-CAD's order (1-4 one face, 5-8 the opposite one, i and
// i+4 joined by an edge). The degenerate ARB4-ARB7 forms repeat vertices.
struct Arb8 {
  std::array<Eigen::Vector3d, 8> vertices;
};
// Truncated general cone: base centre v, height vector h, base semi-axes a and b, top
// semi-axes c and d (parallel to a and b). rcc, rec, trc, tec are special cases.
struct Tgc {
  Eigen::Vector3d v, h, a, b, c, d;
};
// Ellipsoid: centre v and three mutually perpendicular semi-axes a, b, c (sph: equal).
struct Ell {
  Eigen::Vector3d v, a, b, c;
};
// Torus: centre v, unit normal h, major radius r_a, minor (tube) radius r_h.
struct Tor {
  Eigen::Vector3d v, h;
  double r_a = 0, r_h = 0;
};
// One control point of a pipe: position, outer and inner diameter, bend radius (of the
// pipe's centre line at this point; the ends' bend radius is unused).
struct PipePoint {
  Eigen::Vector3d position;
  double outer_diameter = 0, inner_diameter = 0, bend_radius = 0;
};
struct Pipe {
  std::vector<PipePoint> points;
};
// Convex polyhedron: the intersection of half-spaces n . x <= d (n unit, outward).
struct Arbn {
  std::vector<Eigen::Vector4d> planes;  // (n_x, n_y, n_z, d)
};
// Half-space: the points with n . x <= d (n unit, pointing out of the solid). Infinite:
// it is only evaluated against the finite solids of its tree.
struct HalfSpace {
  Eigen::Vector3d normal;
  double distance = 0;
};

using Shape = std::variant<Arb8, Tgc, Ell, Tor, Pipe, Arbn, HalfSpace>;
// "arb8", "tgc", "ell", "tor", "pipe", "arbn", "half".
const char* kind_name(const Shape& shape);

struct Solid {
  std::string name;
  Shape shape;
  int line = 0;  // 1-based line of the file it was read from
};

enum class BoolOp { union_op, subtract, intersect };

// A boolean tree: a leaf names a solid or combination placed by `matrix`
// (x_in_parent = matrix * x_in_child, millimetres; BRL-CAD's 4x4 with any homogeneous
// scale in (3,3) already divided out), or an operation on two subtrees.
struct Tree {
  // leaf
  std::string name;
  Eigen::Matrix4d matrix = Eigen::Matrix4d::Identity();
  // operation (left and right both set)
  BoolOp op = BoolOp::union_op;
  std::unique_ptr<Tree> left, right;
  bool is_leaf() const { return !left; }

  Tree() = default;
  Tree(Tree&&) noexcept = default;
  Tree& operator=(Tree&&) noexcept = default;
  // Tears the subtrees down iteratively: the default (recursive) destructor of a deep
  // chain of unique_ptrs, as a hostile file can build, would overflow the stack.
  ~Tree();
};

struct Combination {
  std::string name;
  bool region = false;
  int region_id = 0, material_id = 0, los = 0;  // BRL-CAD's region attributes (0 when absent)
  int aircode = 0;  // non-zero: an air region (a space, e.g. a crew compartment), not material
  std::optional<std::array<unsigned char, 3>> rgb;  // the combination's own colour, if set
  std::string shader;                               // e.g. "plastic", "glass", "mirror"
  std::unique_ptr<Tree> tree;                       // null for an empty combination
  int line = 0;
};

// v4's colour table ("m" records): regions whose region_id is in [low, high] get rgb.
struct ColourRange {
  int low = 0, high = 0;
  std::array<unsigned char, 3> rgb{};
};

struct Database {
  std::string title;
  int format_version = 0;  // 4 or 5
  std::map<std::string, Solid> solids;
  std::map<std::string, Combination> combinations;
  std::vector<ColourRange> colour_table;
  // The objects no combination refers to, sorted by name (BRL-CAD's `tops`).
  std::vector<std::string> tops() const;
  // The colour a region is drawn with: its own rgb, else the colour table's entry for
  // its region_id (the last entry holding it; for regions only), else none.
  std::optional<std::array<unsigned char, 3>> colour_of(const Combination& region) const;
};

// parse_asc refuses a combination whose own tree is deeper than this many levels (a
// v5 tree nested that deep, or a v4 run of `-`/`+` members that long), so that walking
// one tree need not be guarded further; nesting across combinations is not limited here.
inline constexpr std::size_t kMaxTreeDepth = 10000;
// ... and a file whose trees hold more nodes than this in all (members and operations;
// a few hundred MB of Tree): some 100 times the largest sample vehicle (havoc).
inline constexpr std::size_t kMaxTreeNodes = 2000000;

// Parses `text` (the whole file); `path` names it in errors. Throws
// InputError(path, "line N", ...) for a malformed line, an unknown primitive kind, a
// wrong number of values, non-finite numbers, a duplicate name, a member naming an
// object that does not exist, or a combination tree that refers to itself (a cycle).
Database parse_asc(std::string_view text, const std::string& path);
// Reads the file (size-checked like every reader: geometry/file_io.h) and parses it.
Database read_asc(const std::string& path);

}  // namespace mv::brlcad
