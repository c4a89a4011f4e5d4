// cad/primitives.cc: tolerances, the mesh checks, and the polyhedral primitives (arb8,
// arbn, half-space) as convex hulls. The curved ones are in cad/primitives_curved.cc.
#include "cad/primitives.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <set>
#include <unordered_map>
#include <utility>

#include "cad/primitives_internal.h"
#include "geometry/error.h"
#include "geometry/text_words.h"

namespace mv::brlcad {

using detail::kPi;
using Eigen::Vector3d;

void TessellationTolerance::validate() const {
  const auto bad = [](const char* key, const char* what) {
    throw InputError("<options>", std::string("tolerance.") + key, what);
  };
  if (!(std::isfinite(object_relative) && object_relative >= 0)) bad("object_relative", "must be a finite ratio >= 0");
  if (!(std::isfinite(absolute_mm) && absolute_mm >= 0)) bad("absolute_mm", "must be a finite length >= 0 (mm)");
  if (!(std::isfinite(relative) && relative >= 0)) bad("relative", "must be a finite ratio >= 0");
  if (!(std::isfinite(normal_deg) && normal_deg >= 0)) bad("normal_deg", "must be a finite angle >= 0 (degrees)");
  if (object_relative == 0 && absolute_mm == 0 && relative == 0 && normal_deg == 0)
    bad("object_relative", "no tolerance set: one of object_relative, absolute_mm, relative, normal_deg must be > 0");
  if (min_segments < 3) bad("min_segments", "must be >= 3");
  if (max_segments < min_segments) bad("max_segments", "must be >= min_segments");
}

namespace {

// The fewest segments per turn whose sagitta, relative to the radius, is <= ratio:
// 1 - cos(pi / n) <= ratio. `cap` (> 3) is returned for anything at least that large.
int segments_for_sagitta(double ratio, int cap) {
  if (ratio >= 0.5) return 3;  // 1 - cos(pi / 3)
  const double estimate = kPi / std::acos(1 - ratio);
  if (!(estimate < cap)) return cap;  // also catches acos(1) = 0 for a tiny ratio
  int n = std::max(3, static_cast<int>(std::ceil(estimate)));
  // The estimate is exact up to rounding; settle it on the true smallest n.
  while (n > 3 && 1 - std::cos(kPi / (n - 1)) <= ratio) --n;
  while (n < cap && 1 - std::cos(kPi / n) > ratio) ++n;
  return n;
}

}  // namespace

TessellationTolerance TessellationTolerance::coarsest() {
  TessellationTolerance coarse;
  coarse.object_relative = 0;
  coarse.relative = 0.5;
  coarse.max_segments = coarse.min_segments;
  return coarse;
}

TessellationTolerance TessellationTolerance::resolved(double object_diagonal_mm) const {
  TessellationTolerance t = *this;
  if (object_relative > 0 && std::isfinite(object_diagonal_mm) && object_diagonal_mm > 0) {
    const double sagitta = object_relative * object_diagonal_mm;
    t.absolute_mm = absolute_mm > 0 ? std::min(absolute_mm, sagitta) : sagitta;
    t.object_relative = 0;
  }
  return t;
}

int TessellationTolerance::segments_for_radius(double r_mm) const {
  const int cap = std::max(max_segments, 3);
  int n = 3;
  if (absolute_mm > 0 && r_mm > 0 && std::isfinite(r_mm))
    n = std::max(n, segments_for_sagitta(absolute_mm / r_mm, cap));
  if (relative > 0) n = std::max(n, segments_for_sagitta(relative, cap));
  if (normal_deg > 0) {
    const double step = normal_deg * kPi / 180;
    const double estimate = 2 * kPi / step;
    int k = estimate < cap ? std::max(3, static_cast<int>(std::ceil(estimate))) : cap;
    while (k > 3 && 2 * kPi / (k - 1) <= step) --k;
    while (k < cap && 2 * kPi / k > step) ++k;
    n = std::max(n, k);
  }
  return std::clamp(n, min_segments, max_segments);
}

double mesh_volume(const TriangleMesh& mesh) {
  if (mesh.positions.empty()) return 0;
  // Tetrahedra from a point near the mesh rather than the origin: less cancellation
  // for a small part far from the origin.
  const Vector3d o = mesh.positions.front();
  double six_v = 0;
  for (const auto& t : mesh.triangles) {
    const Vector3d a = mesh.positions[t[0]] - o, b = mesh.positions[t[1]] - o, c = mesh.positions[t[2]] - o;
    six_v += a.dot(b.cross(c));
  }
  return six_v / 6;
}

bool is_closed_and_oriented(const TriangleMesh& mesh) {
  if (mesh.triangles.empty()) return false;
  const auto n = static_cast<std::int64_t>(mesh.positions.size());
  std::unordered_map<std::int64_t, int> directed;  // key u * n + v
  directed.reserve(mesh.triangles.size() * 3);
  for (const auto& t : mesh.triangles) {
    for (int k = 0; k < 3; ++k) {
      const std::int64_t u = t[k], v = t[(k + 1) % 3];
      if (u < 0 || u >= n || v < 0 || v >= n || u == v) return false;
      if (++directed[u * n + v] > 1) return false;
    }
  }
  for (const auto& [key, count] : directed)
    if (directed.find((key % n) * n + key / n) == directed.end()) return false;
  return true;
}

namespace detail {

namespace {
const char* kind_of(const Shape& shape) {
  static const char* const names[] = {"arb8", "tgc", "ell", "tor", "pipe", "arbn", "half"};
  return names[shape.index()];
}
}  // namespace

void fail(const Solid& solid, const std::string& what) {
  throw InputError(solid.name, solid.line > 0 ? "line " + std::to_string(solid.line) : std::string(),
                   std::string(kind_of(solid.shape)) + ": " + what);
}

Vector3d any_perpendicular(const Vector3d& t) {
  // The axis least aligned with t, made perpendicular to it.
  Eigen::Index axis;
  t.cwiseAbs().minCoeff(&axis);
  const Vector3d e = Vector3d::Unit(axis), n = t.normalized();
  return (e - e.dot(n) * n).normalized();
}

int add_vertex(TriangleMesh& mesh, const Vector3d& p) {
  mesh.positions.push_back(p);
  return static_cast<int>(mesh.positions.size()) - 1;
}

void add_triangle(TriangleMesh& mesh, int a, int b, int c) {
  if (a != b && b != c && c != a) mesh.triangles.push_back({a, b, c});
}

void flip(TriangleMesh& mesh) {
  for (auto& t : mesh.triangles) std::swap(t[1], t[2]);
}

}  // namespace detail

namespace {

using detail::fail;

// The convex hull of `input` as a closed, outward-oriented mesh; nullopt when the points
// span no volume. Points closer than 1e-6 of the cloud's size are merged first (the
// repeated vertices of ARB4-ARB7) and points within 1e-7 of the size of a face's plane
// count as on it, so coplanar points never make slivers: every new face stands on a
// point more than that far from the face it replaces. Incremental, O(n^2): fine for the
// tens of vertices of an ARB or arbn.
std::optional<TriangleMesh> convex_hull(const std::vector<Vector3d>& input) {
  Eigen::AlignedBox3d box;
  for (const auto& p : input) box.extend(p);
  const double size = input.empty() ? 0 : box.diagonal().norm();
  if (!(size > 0) || !std::isfinite(size)) return std::nullopt;
  const double merge = 1e-6 * size, on_plane = 1e-7 * size;

  std::vector<Vector3d> pts;
  for (const auto& p : input)
    if (std::none_of(pts.begin(), pts.end(), [&](const Vector3d& q) { return (p - q).norm() <= merge; }))
      pts.push_back(p);
  if (pts.size() < 4) return std::nullopt;

  // Initial tetrahedron: a far pair, the point farthest from their line, then from
  // their plane.
  const auto farthest = [&](auto&& distance) {
    std::size_t best = 0;
    double best_d = -1;
    for (std::size_t i = 0; i < pts.size(); ++i)
      if (const double d = distance(pts[i]); d > best_d) best = i, best_d = d;
    return std::pair{best, best_d};
  };
  const std::size_t i0 = 0;
  const auto [i1, d1] = farthest([&](const Vector3d& p) { return (p - pts[i0]).norm(); });
  const Vector3d axis = (pts[i1] - pts[i0]).normalized();
  const auto [i2, d2] = farthest([&](const Vector3d& p) { return (p - pts[i0]).cross(axis).norm(); });
  if (d2 <= on_plane) return std::nullopt;
  const Vector3d normal = (pts[i1] - pts[i0]).cross(pts[i2] - pts[i0]).normalized();
  const auto [i3, d3] = farthest([&](const Vector3d& p) { return std::abs((p - pts[i0]).dot(normal)); });
  if (d3 <= on_plane) return std::nullopt;

  const Vector3d inside = (pts[i0] + pts[i1] + pts[i2] + pts[i3]) / 4;
  const auto unit_normal = [&](const std::array<int, 3>& f) {
    return (pts[f[1]] - pts[f[0]]).cross(pts[f[2]] - pts[f[0]]).normalized();
  };
  std::vector<std::array<int, 3>> faces;
  const int s[4] = {int(i0), int(i1), int(i2), int(i3)};
  for (const auto& f : {std::array{s[0], s[1], s[2]}, std::array{s[0], s[1], s[3]}, std::array{s[0], s[2], s[3]},
                        std::array{s[1], s[2], s[3]}}) {
    auto g = f;
    if (unit_normal(g).dot(pts[g[0]] - inside) < 0) std::swap(g[1], g[2]);
    faces.push_back(g);
  }

  for (int p = 0; p < static_cast<int>(pts.size()); ++p) {
    if (p == s[0] || p == s[1] || p == s[2] || p == s[3]) continue;
    std::vector<std::array<int, 3>> kept;
    std::set<std::pair<int, int>> lit_edges;
    for (const auto& f : faces) {
      if (unit_normal(f).dot(pts[p] - pts[f[0]]) > on_plane) {
        for (int k = 0; k < 3; ++k) lit_edges.emplace(f[k], f[(k + 1) % 3]);
      } else {
        kept.push_back(f);
      }
    }
    if (lit_edges.empty()) continue;  // inside (or on) the hull so far
    // The horizon: edges of lit faces whose twin is on an unlit face. Each becomes a
    // new face with p, keeping the edge's direction (so orientation carries over).
    for (const auto& [u, v] : lit_edges)
      if (!lit_edges.count({v, u})) kept.push_back({u, v, p});
    faces = std::move(kept);
  }

  // Keep only the points on the hull, renumbered.
  TriangleMesh mesh;
  std::vector<int> index(pts.size(), -1);
  for (auto& f : faces)
    for (int& v : f) {
      if (index[v] < 0) index[v] = detail::add_vertex(mesh, pts[v]);
      v = index[v];
    }
  mesh.triangles = std::move(faces);
  return mesh;
}

// The hull of `pts` for `solid`; fails with `flat` when they span no volume.
TriangleMesh hull_or_fail(const Solid& solid, const std::vector<Vector3d>& pts, const char* flat) {
  auto hull = convex_hull(pts);
  if (!hull) fail(solid, flat);
  // Only near-degenerate input (faces within the plane tolerance of each other) could
  // leave the horizon ill-formed; say so rather than hand on a broken mesh.
  if (!is_closed_and_oriented(*hull)) fail(solid, "nearly degenerate: its convex hull could not be closed");
  return std::move(*hull);
}

// ARB8 (and ARB4-ARB7, which repeat vertices): BRL-CAD requires ARBs to be convex, so
// the solid is the convex hull of its distinct vertices. This also sidesteps the file's
// vertex handedness, collapsed faces and the choice of diagonal on twisted quads.
TriangleMesh tessellate_arb8(const Solid& solid, const Arb8& arb) {
  std::vector<Vector3d> pts(arb.vertices.begin(), arb.vertices.end());
  for (const auto& p : pts)
    if (!p.allFinite()) fail(solid, "a vertex is not finite");
  return hull_or_fail(solid, pts, "its vertices are coincident, collinear or coplanar (encloses no volume)");
}

// ARBN: the vertices are the feasible intersections of three planes; the solid is their
// hull, provided every hull face lies on one of the planes (otherwise the planes leave
// the region open and the hull is only part of it).
TriangleMesh tessellate_arbn(const Solid& solid, const Arbn& arbn) {
  std::vector<Vector3d> n;
  std::vector<double> d;
  double scale = 1;  // mm: the planes' distances set the size of tolerances
  for (const auto& plane : arbn.planes) {
    const double len = plane.head<3>().norm();
    if (!plane.allFinite() || !(len > 0)) fail(solid, "a plane has a zero or non-finite normal");
    n.push_back(plane.head<3>() / len);
    d.push_back(plane[3] / len);
    scale = std::max(scale, std::abs(d.back()));
  }
  const double eps = 1e-9 * scale;
  const std::size_t m = n.size();
  std::vector<Vector3d> vertices;
  for (std::size_t i = 0; i < m; ++i)
    for (std::size_t j = i + 1; j < m; ++j)
      for (std::size_t k = j + 1; k < m; ++k) {
        Eigen::Matrix3d a;
        a << n[i].transpose(), n[j].transpose(), n[k].transpose();
        if (std::abs(a.determinant()) < 1e-9) continue;  // two of them (nearly) parallel
        const Vector3d x = a.partialPivLu().solve(Vector3d(d[i], d[j], d[k]));
        bool feasible = x.allFinite();
        for (std::size_t q = 0; q < m && feasible; ++q) feasible = n[q].dot(x) <= d[q] + eps;
        if (feasible) vertices.push_back(x);
      }
  const char* open = "its planes bound no finite volume";
  TriangleMesh hull = hull_or_fail(solid, vertices, open);
  for (const auto& t : hull.triangles) {
    const Vector3d& a = hull.positions[t[0]];
    const Vector3d normal = (hull.positions[t[1]] - a).cross(hull.positions[t[2]] - a).normalized();
    bool on_a_plane = false;
    for (std::size_t q = 0; q < m && !on_a_plane; ++q)
      on_a_plane = n[q].dot(normal) > 1 - 1e-6 && std::abs(n[q].dot(a) - d[q]) <= 1e-6 * scale;
    if (!on_a_plane) fail(solid, open);
  }
  return hull;
}

// Half-space n . x <= d cut to `bounds`: the box's corners inside plus the points where
// its edges cross the plane, whose hull is the clipped box (a convex polyhedron).
TriangleMesh tessellate_half(const Solid& solid, const HalfSpace& half, const Eigen::AlignedBox3d& bounds) {
  const double len = half.normal.norm();
  if (!half.normal.allFinite() || !std::isfinite(half.distance) || !(len > 0)) fail(solid, "zero or non-finite normal");
  if (bounds.isEmpty() || !bounds.min().allFinite() || !bounds.max().allFinite())
    fail(solid, "no finite bounds to cut the half-space to");
  const Vector3d n = half.normal / len;
  const double d = half.distance / len;
  std::array<Vector3d, 8> corner;
  std::array<double, 8> side;  // signed distance, > 0 outside
  for (int c = 0; c < 8; ++c) {
    corner[c] = bounds.corner(static_cast<Eigen::AlignedBox3d::CornerType>(c));
    side[c] = n.dot(corner[c]) - d;
  }
  std::vector<Vector3d> pts;
  for (int c = 0; c < 8; ++c) {
    if (side[c] <= 0) pts.push_back(corner[c]);
    for (int bit = 1; bit < 8; bit <<= 1) {  // the edge to the corner differing in one axis
      const int e = c | bit;
      if (e == c || (side[c] < 0) == (side[e] < 0) || side[c] == 0 || side[e] == 0) continue;
      const double t = side[c] / (side[c] - side[e]);
      pts.push_back(corner[c] + t * (corner[e] - corner[c]));
    }
  }
  return hull_or_fail(solid, pts, "the half-space does not overlap the bounds (empty)");
}

}  // namespace

namespace {

// `tolerance` with object_relative resolved against the solid's own size: its
// diameter (the largest distance between two points of a coarse tessellation, within
// a few percent of the true one: plenty for a tolerance), which, unlike a box's
// diagonal, does not change when the solid is turned.
TessellationTolerance resolved_for_solid(const Solid& solid, const TessellationTolerance& tolerance,
                                         const Eigen::AlignedBox3d& bounds) {
  if (tolerance.object_relative == 0) return tolerance;
  const std::vector<Vector3d> points = tessellate(solid, TessellationTolerance::coarsest(), bounds).positions;
  double diameter2 = 0;
  for (std::size_t i = 0; i < points.size(); ++i)
    for (std::size_t j = i + 1; j < points.size(); ++j) diameter2 = std::max(diameter2, (points[i] - points[j]).squaredNorm());
  return tolerance.resolved(std::sqrt(diameter2));
}

}  // namespace

TriangleMesh tessellate(const Solid& solid, const TessellationTolerance& given, const Eigen::AlignedBox3d& bounds) {
  given.validate();
  const TessellationTolerance tolerance = resolved_for_solid(solid, given, bounds);
  return std::visit(Overloaded{
                        [&](const Arb8& s) { return tessellate_arb8(solid, s); },
                        [&](const Tgc& s) { return detail::tessellate_tgc(solid, s, tolerance); },
                        [&](const Ell& s) { return detail::tessellate_ell(solid, s, tolerance); },
                        [&](const Tor& s) { return detail::tessellate_tor(solid, s, tolerance); },
                        [&](const Pipe& s) { return detail::tessellate_pipe(solid, s, tolerance); },
                        [&](const Arbn& s) { return tessellate_arbn(solid, s); },
                        [&](const HalfSpace& s) { return tessellate_half(solid, s, bounds); },
                    },
                    solid.shape);
}

TriangleMesh tessellate_bored(const Solid& solid, double base_fraction, double top_fraction,
                              const TessellationTolerance& given) {
  given.validate();
  const TessellationTolerance tolerance = resolved_for_solid(solid, given, Eigen::AlignedBox3d());
  const Tgc* tgc = std::get_if<Tgc>(&solid.shape);
  if (!tgc) detail::fail(solid, "only a tgc can be bored");
  return detail::tessellate_bored_tgc(solid, *tgc, base_fraction, top_fraction, tolerance);
}

}  // namespace mv::brlcad
