// cad/csg_tubes.cc: tubes (a tgc minus a coaxial tgc of the same extent) recognised in
// a region's expression DAG and made bored leaves (cad/csg_expr.h).
#include <algorithm>
#include <optional>
#include <variant>

#include "cad/csg_expr.h"

namespace mv::brlcad::detail {
namespace {

using Eigen::Vector3d;

constexpr double kShapeTolerance = 1e-6;  // relative to the solid's size

// A right circular tgc (cylinder or truncated cone) in the object frame: base centre,
// height vector, radii at the base and top (mm).
struct RightCone {
  Vector3d v, h;
  double r0 = 0, r1 = 0;
  double size() const { return std::max({r0, r1, h.norm()}); }
};

std::optional<RightCone> right_circular(const LeafInstance& leaf) {
  if (!leaf.solid || leaf.bore) return std::nullopt;
  const Tgc* g = std::get_if<Tgc>(&leaf.solid->shape);
  if (!g) return std::nullopt;
  const Eigen::Matrix3d linear = leaf.object_from_solid.topLeftCorner<3, 3>();
  const Vector3d v = (leaf.object_from_solid * g->v.homogeneous()).head<3>();
  const Vector3d h = linear * g->h, a = linear * g->a, b = linear * g->b, c = linear * g->c, d = linear * g->d;
  const double ra = a.norm(), rb = b.norm(), rc = c.norm(), rd = d.norm(), height = h.norm();
  // Relative 1e-6: the sample databases carry single-precision values (radii of one
  // circle differ in the 7th digit).
  const double eps = kShapeTolerance * std::max({ra, rb, rc, rd, height});
  if (!(ra > eps && rc > eps && height > eps)) return std::nullopt;
  if (std::abs(ra - rb) > eps || std::abs(rc - rd) > eps || std::abs(a.dot(b)) > eps * ra) return std::nullopt;
  if ((c / rc - a / ra).norm() > kShapeTolerance || (d / rd - b / rb).norm() > kShapeTolerance) return std::nullopt;
  if (h.cross(a.cross(b)).norm() > eps * ra * rb) return std::nullopt;  // oblique
  return RightCone{v, h, ra, rc};
}

bool same_axis_and_extent(const RightCone& p, const RightCone& q) {
  const double eps = kShapeTolerance * std::max(p.size(), q.size());
  return (p.v - q.v).norm() <= eps && (p.h - q.h).norm() <= eps;
}

}  // namespace

void hollow_coaxial_tubes(RegionProgram& program) {
  const std::size_t count = program.nodes.size();
  for (std::size_t i = 0; i < count; ++i) {
    if (program.nodes[i].kind != Expr::Kind::difference || program.nodes[i].children.size() < 2) continue;
    const std::vector<std::size_t> children = program.nodes[i].children;
    const Expr& base_node = program.nodes[children[0]];
    if (base_node.kind != Expr::Kind::leaf) continue;
    const std::optional<RightCone> outer = right_circular(program.leaves[base_node.leaf]);
    if (!outer) continue;
    // The coaxial cutters, and among them the widest (which must contain the others).
    std::vector<std::pair<std::size_t, RightCone>> coaxial;
    for (std::size_t k = 1; k < children.size(); ++k) {
      const Expr& c = program.nodes[children[k]];
      if (c.kind != Expr::Kind::leaf) continue;
      if (auto inner = right_circular(program.leaves[c.leaf]); inner && same_axis_and_extent(*outer, *inner))
        coaxial.emplace_back(children[k], *inner);
    }
    if (coaxial.empty()) continue;
    const RightCone widest =
        std::max_element(coaxial.begin(), coaxial.end(), [](const auto& x, const auto& y) {
          return x.second.r0 + x.second.r1 < y.second.r0 + y.second.r1;
        })->second;
    const double eps = kShapeTolerance * outer->size();
    const double f0 = widest.r0 / outer->r0, f1 = widest.r1 / outer->r1;
    const bool removes_all = widest.r0 >= outer->r0 - eps && widest.r1 >= outer->r1 - eps;
    const bool leaves_a_wall = f0 < 1 - 1e-6 && f1 < 1 - 1e-6;
    if (!removes_all && !leaves_a_wall) continue;  // the bore breaks through one end: a boolean
    std::vector<std::size_t> kept;
    for (std::size_t k = 1; k < children.size(); ++k) {
      const auto it = std::find_if(coaxial.begin(), coaxial.end(), [&](const auto& x) { return x.first == children[k]; });
      const bool inside_widest =
          it != coaxial.end() && it->second.r0 <= widest.r0 + eps && it->second.r1 <= widest.r1 + eps;
      if (!inside_widest) kept.push_back(children[k]);
    }
    LeafInstance tube = program.leaves[base_node.leaf];
    if (removes_all)
      tube.solid = nullptr;  // the empty set
    else
      tube.bore = std::array<double, 2>{f0, f1};
    program.leaves.push_back(tube);
    program.nodes.push_back(Expr{Expr::Kind::leaf, program.leaves.size() - 1, {}});
    std::vector<std::size_t> rewritten{program.nodes.size() - 1};
    rewritten.insert(rewritten.end(), kept.begin(), kept.end());
    program.nodes[i].children = std::move(rewritten);
  }
}

}  // namespace mv::brlcad::detail
