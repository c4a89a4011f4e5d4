// cad/primitives_curved.cc: the curved primitives (tgc, ell, tor, pipe) as rings of
// vertices on their surfaces, joined by quads split into two triangles. Every ring
// closes on its own first vertex and neighbouring rings share vertices, so the meshes
// are welded by construction. Lengths in mm, in the solid's database frame.
#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

#include "cad/primitives_internal.h"

namespace mv::brlcad::detail {

using Eigen::Vector3d;

namespace {

// One end of a tgc: a ring of n vertex indices, all the same for an end shrunk to a
// point, with pairs welded for an end flattened to a segment; `cap` holds its cap's
// triangles (counter-clockwise seen along +(p x q)), empty when the end has no area.
struct TgcEnd {
  std::vector<int> ring;
  std::vector<std::array<int, 3>> cap;
};

// A cap graded in rings: the end ellipse's n vertices, then rings at half the size
// with half the vertices, down to 8 or fewer around the centre. A plain fan would give
// every triangle the centre vertex, so two coincident caps (a tube's outer and inner
// cylinder, both ending in the same plate) make every pair of their triangles
// overlap, and corefinement then intersects n^2 coplanar pairs in exact arithmetic
// (minutes for one boolean). Graded, each triangle overlaps a few others.
std::vector<std::array<int, 3>> graded_cap(TriangleMesh& mesh, const std::vector<int>& ring, const Vector3d& centre,
                                           const Vector3d& p, const Vector3d& q) {
  std::vector<std::array<int, 3>> cap;
  std::vector<int> outer = ring;
  double scale = 1.0;
  while (outer.size() > 8) {
    const int n = static_cast<int>(outer.size()), m = (n + 1) / 2;
    scale *= 0.5;
    std::vector<int> inner;
    for (int i = 0; i < m; ++i) {
      const double t = 2 * kPi * i / m;
      inner.push_back(add_vertex(mesh, centre + scale * (p * std::cos(t) + q * std::sin(t))));
    }
    // Zip the rings by parameter: advance whichever ring's next vertex comes first.
    for (int i = 0, j = 0; i < m || j < n;) {
      if (j < n && (i >= m || static_cast<double>(j + 1) / n <= static_cast<double>(i + 1) / m)) {
        cap.push_back({inner[i % m], outer[j], outer[(j + 1) % n]});
        ++j;
      } else {
        cap.push_back({inner[i % m], outer[j % n], inner[(i + 1) % m]});
        ++i;
      }
    }
    outer = std::move(inner);
  }
  const int c = add_vertex(mesh, centre);
  for (std::size_t j = 0; j < outer.size(); ++j) cap.push_back({c, outer[j], outer[(j + 1) % outer.size()]});
  return cap;
}

// An end ellipse p cos t + q sin t that has collapsed onto a line (or a point).
bool is_flat(const Vector3d& p, const Vector3d& q) {
  const double big = std::max(p.norm(), q.norm());
  return big > 0 && p.cross(q).norm() <= 1e-9 * big * big;
}

TgcEnd tgc_end(TriangleMesh& mesh, const Vector3d& centre, const Vector3d& p, const Vector3d& q, int n, double weld) {
  TgcEnd end;
  const double pn = p.norm(), qn = q.norm(), big = std::max(pn, qn);
  if (big <= weld) {
    end.ring.assign(n, add_vertex(mesh, centre));
    return end;
  }
  const bool flat = is_flat(p, q);
  const int first = static_cast<int>(mesh.positions.size());
  for (int j = 0; j < n; ++j) {
    const double t = 2 * kPi * j / n;
    const Vector3d x = centre + p * std::cos(t) + q * std::sin(t);
    int same = -1;
    // A flat end's ring runs out and back along a segment: weld the mirrored pairs.
    for (int i = first; flat && i < static_cast<int>(mesh.positions.size()) && same < 0; ++i)
      if ((mesh.positions[i] - x).norm() <= weld) same = i;
    end.ring.push_back(same >= 0 ? same : add_vertex(mesh, x));
  }
  if (!flat) end.cap = graded_cap(mesh, end.ring, centre, p, q);
  return end;
}

}  // namespace

// Truncated general cone: both end ellipses sampled at the same parameters t, so each
// side quad joins a ruling of the surface; caps are graded rings (graded_cap). An end may
// shrink to a point (a cone) or flatten to a segment. Built for (a x b) . h > 0 and
// flipped when the volume says otherwise.
TriangleMesh tessellate_tgc(const Solid& solid, const Tgc& g, const TessellationTolerance& tol) {
  for (const Vector3d* v : {&g.v, &g.h, &g.a, &g.b, &g.c, &g.d})
    if (!v->allFinite()) fail(solid, "a vector is not finite");
  const double rmax = std::max({g.a.norm(), g.b.norm(), g.c.norm(), g.d.norm()});
  const double size = std::max(rmax, g.h.norm());
  if (!(g.h.norm() > 1e-9 * size)) fail(solid, "zero-length H (encloses no volume)");
  if (!(rmax > 1e-9 * size)) fail(solid, "A, B, C and D are all zero (encloses no volume)");
  const double weld = 1e-9 * size;
  int n = tol.segments_for_radius(rmax);
  // A flat end (one of its semi-axes zero) welds t with a mirrored parameter, -t or
  // pi - t; a multiple of 4 puts both on the grid and keeps neighbours distinct (so the
  // count may pass max_segments by up to 3).
  const bool flat_end = is_flat(g.a, g.b) || is_flat(g.c, g.d);
  if (flat_end) n = (n + 3) / 4 * 4;

  TriangleMesh mesh;
  const TgcEnd base = tgc_end(mesh, g.v, g.a, g.b, n, weld);
  const TgcEnd top = tgc_end(mesh, g.v + g.h, g.c, g.d, n, weld);
  for (int j = 0; j < n; ++j) {
    const int j1 = (j + 1) % n;
    add_triangle(mesh, base.ring[j], base.ring[j1], top.ring[j1]);
    add_triangle(mesh, base.ring[j], top.ring[j1], top.ring[j]);
  }
  for (const auto& t : base.cap) add_triangle(mesh, t[0], t[2], t[1]);  // faces -h
  for (const auto& t : top.cap) add_triangle(mesh, t[0], t[1], t[2]);
  const double volume = mesh_volume(mesh);
  if (!(std::abs(volume) > 1e-9 * g.h.norm() * rmax * rmax))
    fail(solid, "H lies in the plane of its ends, or both ends are degenerate (encloses no volume)");
  // Parallel non-zero semi-axes (never written by BRL-CAD, which keeps a and b
  // perpendicular) mirror about a parameter off the grid: no welds, an open mesh.
  if (flat_end && !is_closed_and_oriented(mesh)) fail(solid, "an end collapses to a segment of unsupported form");
  if (volume < 0) flip(mesh);  // h on the far side of a x b
  return mesh;
}

TriangleMesh tessellate_bored_tgc(const Solid& solid, const Tgc& g, double f0, double f1,
                                  const TessellationTolerance& tol) {
  if (!(f0 > 0 && f0 < 1 && f1 > 0 && f1 < 1)) fail(solid, "a bore must be narrower than the tgc at both ends");
  (void)tessellate_tgc(solid, g, tol);  // validates the tgc (throws naming it)
  const bool inside_out = (g.a.cross(g.b)).dot(g.h) < 0;
  const int n = tol.segments_for_radius(std::max({g.a.norm(), g.b.norm(), g.c.norm(), g.d.norm()}));
  TriangleMesh mesh;
  const auto ring = [&](const Vector3d& centre, const Vector3d& p, const Vector3d& q, double f) {
    const int first = static_cast<int>(mesh.positions.size());
    for (int j = 0; j < n; ++j) {
      const double t = 2 * kPi * j / n;
      add_vertex(mesh, centre + f * (p * std::cos(t) + q * std::sin(t)));
    }
    return first;
  };
  const Vector3d top = g.v + g.h;
  const int o0 = ring(g.v, g.a, g.b, 1), o1 = ring(top, g.c, g.d, 1);
  const int i0 = ring(g.v, g.a, g.b, f0), i1 = ring(top, g.c, g.d, f1);
  for (int j = 0; j < n; ++j) {
    const int k = (j + 1) % n;
    add_triangle(mesh, o0 + j, o0 + k, o1 + k);  // outer wall, out for (a x b) . h > 0
    add_triangle(mesh, o0 + j, o1 + k, o1 + j);
    add_triangle(mesh, i0 + j, i1 + k, i0 + k);  // bore wall, facing the axis
    add_triangle(mesh, i0 + j, i1 + j, i1 + k);
    add_triangle(mesh, o1 + j, o1 + k, i1 + k);  // top annulus, along +h
    add_triangle(mesh, o1 + j, i1 + k, i1 + j);
    add_triangle(mesh, o0 + j, i0 + k, o0 + k);  // base annulus, along -h
    add_triangle(mesh, o0 + j, i0 + j, i0 + k);
  }
  if (inside_out) flip(mesh);
  return mesh;
}

// Ellipsoid: a latitude-longitude grid in the (a, b, c) frame,
// x = v + a cos(phi) cos(t) + b cos(phi) sin(t) + c sin(phi), with single vertices at
// the poles v -/+ c. Outward for a . (b x c) > 0, flipped otherwise.
TriangleMesh tessellate_ell(const Solid& solid, const Ell& e, const TessellationTolerance& tol) {
  for (const Vector3d* v : {&e.v, &e.a, &e.b, &e.c})
    if (!v->allFinite()) fail(solid, "a vector is not finite");
  const double triple = e.a.dot(e.b.cross(e.c));
  if (!(std::abs(triple) > 1e-9 * e.a.norm() * e.b.norm() * e.c.norm()))
    fail(solid, "a semi-axis is zero or the three are coplanar (encloses no volume)");
  const int n = tol.segments_for_radius(std::max({e.a.norm(), e.b.norm(), e.c.norm()}));
  const int bands = std::max(2, (n + 1) / 2);  // latitude steps of (about) the same angle

  TriangleMesh mesh;
  const int south = add_vertex(mesh, e.v - e.c);
  const int first = static_cast<int>(mesh.positions.size());
  for (int k = 1; k < bands; ++k) {
    const double phi = -kPi / 2 + kPi * k / bands;
    for (int j = 0; j < n; ++j) {
      const double t = 2 * kPi * j / n;
      add_vertex(mesh, e.v + std::cos(phi) * (e.a * std::cos(t) + e.b * std::sin(t)) + e.c * std::sin(phi));
    }
  }
  const int north = add_vertex(mesh, e.v + e.c);
  const auto at = [&](int ring, int j) { return first + ring * n + j % n; };  // ring 0: nearest the south
  for (int j = 0; j < n; ++j) {
    add_triangle(mesh, south, at(0, j + 1), at(0, j));
    add_triangle(mesh, north, at(bands - 2, j), at(bands - 2, j + 1));
    for (int k = 0; k + 1 < bands - 1; ++k) {
      add_triangle(mesh, at(k, j), at(k, j + 1), at(k + 1, j + 1));
      add_triangle(mesh, at(k, j), at(k + 1, j + 1), at(k + 1, j));
    }
  }
  if (triple < 0) flip(mesh);
  return mesh;
}

// Torus: the major circle (radius r_a) in the plane normal to h, a tube circle of
// radius r_h around it; frame (u, w, h) right-handed, so d/dtheta x d/dphi points out.
TriangleMesh tessellate_tor(const Solid& solid, const Tor& tor, const TessellationTolerance& tol) {
  if (!tor.v.allFinite() || !tor.h.allFinite() || !std::isfinite(tor.r_a) || !std::isfinite(tor.r_h))
    fail(solid, "a value is not finite");
  if (!(tor.h.norm() > 0)) fail(solid, "zero normal H");
  if (!(tor.r_h > 0)) fail(solid, "tube radius r_h must be > 0");
  if (tor.r_h > tor.r_a * (1 + 1e-9)) fail(solid, "the tube radius r_h exceeds the major radius r_a (self-intersecting)");
  // r_h = r_a (a horn torus, which BRL-CAD accepts and asc2g's clamp produces): the
  // tube would touch itself on the axis; a hair thinner, the mesh stays a manifold.
  const double r_h = std::min(tor.r_h, tor.r_a * (1 - 1e-6));
  const Vector3d h = tor.h.normalized(), u = any_perpendicular(h), w = h.cross(u);
  const int major = tol.segments_for_radius(tor.r_a + r_h), minor = tol.segments_for_radius(r_h);

  TriangleMesh mesh;
  for (int i = 0; i < major; ++i) {
    const double theta = 2 * kPi * i / major;
    const Vector3d radial = std::cos(theta) * u + std::sin(theta) * w;
    for (int j = 0; j < minor; ++j) {
      const double phi = 2 * kPi * j / minor;
      add_vertex(mesh, tor.v + (tor.r_a + r_h * std::cos(phi)) * radial + r_h * std::sin(phi) * h);
    }
  }
  const auto at = [&](int i, int j) { return (i % major) * minor + j % minor; };
  for (int i = 0; i < major; ++i)
    for (int j = 0; j < minor; ++j) {
      add_triangle(mesh, at(i, j), at(i + 1, j), at(i + 1, j + 1));
      add_triangle(mesh, at(i, j), at(i + 1, j + 1), at(i, j + 1));
    }
  return mesh;
}

namespace {

// A cross-section of a pipe: centre on the centre line, (u, w, t) right-handed with t
// the centre line's tangent, outer and inner radius (mm).
struct PipeRing {
  Vector3d centre, u, w;
  double outer = 0, inner = 0;
};

// The centre line as rings: one per end and per collinear interior point, and at a
// bend the rings along its arc. The frame u is parallel-transported: unchanged along a
// straight part, rotated with the tangent through a bend, so the tube does not twist.
std::vector<PipeRing> pipe_rings(const Solid& solid, const std::vector<PipePoint>& pts,
                                 const TessellationTolerance& tol, double eps) {
  const std::size_t m = pts.size();
  std::vector<Vector3d> dir(m - 1);
  std::vector<double> len(m - 1), tangent(m, 0.0), angle(m, 0.0), radius(m, 0.0);
  for (std::size_t k = 0; k + 1 < m; ++k) {
    len[k] = (pts[k + 1].position - pts[k].position).norm();
    dir[k] = (pts[k + 1].position - pts[k].position) / len[k];
  }
  for (std::size_t i = 1; i + 1 < m; ++i) {
    angle[i] = std::atan2(dir[i - 1].cross(dir[i]).norm(), dir[i - 1].dot(dir[i]));
    if (angle[i] < 1e-9) continue;  // collinear: no bend
    const std::string at = "point " + std::to_string(i) + ": ";
    if (angle[i] > kPi - 1e-6) fail(solid, at + "the pipe turns back on itself");
    const double r_out = pts[i].outer_diameter / 2;
    if (pts[i].bend_radius < r_out * (1 - 1e-9)) fail(solid, at + "bend radius is less than od/2");
    // At bend radius = od/2 the inner side of the bend is a single point: nudge it so
    // that no triangle there has zero area.
    radius[i] = std::max(pts[i].bend_radius, r_out * (1 + 1e-6));
    tangent[i] = radius[i] * std::tan(angle[i] / 2);
  }
  for (std::size_t k = 0; k + 1 < m; ++k)
    if (tangent[k] + tangent[k + 1] > len[k] + eps)
      fail(solid, "the bends at points " + std::to_string(k) + " and " + std::to_string(k + 1) +
                      " do not fit on the segment between them");

  std::vector<PipeRing> rings;
  const auto push = [&](const Vector3d& centre, const Vector3d& t, const Vector3d& u, const PipePoint& p) {
    const double outer = p.outer_diameter / 2, inner = p.inner_diameter / 2;
    // A straight part of zero length (bends meeting, or a bend starting at an end):
    // the two rings coincide.
    if (!rings.empty() && (centre - rings.back().centre).norm() <= eps && std::abs(outer - rings.back().outer) <= eps &&
        std::abs(inner - rings.back().inner) <= eps)
      return;
    rings.push_back({centre, u, t.cross(u), outer, inner});
  };
  Vector3d u = any_perpendicular(dir[0]);
  push(pts[0].position, dir[0], u, pts[0]);
  for (std::size_t i = 1; i + 1 < m; ++i) {
    if (tangent[i] == 0) {
      push(pts[i].position, dir[i], u, pts[i]);
      continue;
    }
    const Vector3d t0 = dir[i - 1];
    const Vector3d inward = (dir[i] - dir[i].dot(t0) * t0).normalized();  // towards the bend's centre
    const Vector3d centre = pts[i].position - tangent[i] * t0 + radius[i] * inward;
    const Vector3d axis = t0.cross(inward);
    const double r_outer = radius[i] + pts[i].outer_diameter / 2;
    const int steps =
        std::max(1, static_cast<int>(std::ceil(tol.segments_for_radius(r_outer) * angle[i] / (2 * kPi) - 1e-9)));
    for (int k = 0; k <= steps; ++k) {
      const double a = angle[i] * k / steps;
      const Vector3d t = std::cos(a) * t0 + std::sin(a) * inward;
      const Vector3d c = centre + radius[i] * (std::sin(a) * t0 - std::cos(a) * inward);
      push(c, t, Eigen::AngleAxisd(a, axis) * u, pts[i]);
    }
    u = Eigen::AngleAxisd(angle[i], axis) * u;
    u = (u - u.dot(dir[i]) * dir[i]).normalized();  // against drift over many bends
  }
  push(pts[m - 1].position, dir[m - 2], u, pts[m - 1]);
  return rings;
}

}  // namespace

// Pipe: the rings of pipe_rings joined into the outer surface (and, hollow, the inner
// one, facing in); the ends are discs (solid) or annuli (hollow). Straight parts are
// frustums from one point's diameters to the next's; a bend keeps its point's diameters
// (BRL-CAD's semantics).
TriangleMesh tessellate_pipe(const Solid& solid, const Pipe& pipe, const TessellationTolerance& tol) {
  Eigen::AlignedBox3d box;
  double max_od = 0;
  for (std::size_t i = 0; i < pipe.points.size(); ++i) {
    const PipePoint& p = pipe.points[i];
    const std::string at = "point " + std::to_string(i) + ": ";
    if (!p.position.allFinite() || !std::isfinite(p.outer_diameter) || !std::isfinite(p.inner_diameter) ||
        !std::isfinite(p.bend_radius))
      fail(solid, at + "a value is not finite");
    if (!(p.outer_diameter > 0)) fail(solid, at + "outer diameter must be > 0");
    if (p.inner_diameter < 0) fail(solid, at + "inner diameter must be >= 0");
    if (p.inner_diameter >= p.outer_diameter) fail(solid, at + "inner diameter must be less than the outer");
    box.extend(p.position);
    max_od = std::max(max_od, p.outer_diameter);
  }
  const double eps = 1e-9 * (pipe.points.empty() ? 1 : box.diagonal().norm() + max_od);
  // Repeated points are skipped, as BRL-CAD does; the later one's diameters win.
  std::vector<PipePoint> pts;
  for (const auto& p : pipe.points) {
    if (!pts.empty() && (p.position - pts.back().position).norm() <= eps)
      pts.back() = PipePoint{pts.back().position, p.outer_diameter, p.inner_diameter, p.bend_radius};
    else
      pts.push_back(p);
  }
  if (pts.size() < 2) fail(solid, "needs at least two distinct points");
  const bool hollow = pts[0].inner_diameter > 0;
  for (const auto& p : pts)
    if ((p.inner_diameter > 0) != hollow) fail(solid, "inner diameter must be zero at every point or at none");

  const std::vector<PipeRing> rings = pipe_rings(solid, pts, tol, eps);
  const int n = tol.segments_for_radius(max_od / 2), count = static_cast<int>(rings.size());
  TriangleMesh mesh;
  const auto add_rings = [&](bool inner) {
    const int first = static_cast<int>(mesh.positions.size());
    for (const auto& r : rings)
      for (int j = 0; j < n; ++j) {
        const double phi = 2 * kPi * j / n;
        add_vertex(mesh, r.centre + (inner ? r.inner : r.outer) * (std::cos(phi) * r.u + std::sin(phi) * r.w));
      }
    return first;
  };
  const int outer_first = add_rings(false), inner_first = hollow ? add_rings(true) : -1;
  const auto o = [&](int k, int j) { return outer_first + k * n + j % n; };
  const auto in = [&](int k, int j) { return inner_first + k * n + j % n; };
  for (int k = 0; k + 1 < count; ++k)
    for (int j = 0; j < n; ++j) {
      add_triangle(mesh, o(k, j), o(k, j + 1), o(k + 1, j + 1));
      add_triangle(mesh, o(k, j), o(k + 1, j + 1), o(k + 1, j));
      if (!hollow) continue;
      add_triangle(mesh, in(k, j), in(k + 1, j + 1), in(k, j + 1));
      add_triangle(mesh, in(k, j), in(k + 1, j), in(k + 1, j + 1));
    }
  const int last = count - 1;
  if (hollow) {
    for (int j = 0; j < n; ++j) {
      add_triangle(mesh, o(0, j + 1), o(0, j), in(0, j));
      add_triangle(mesh, o(0, j + 1), in(0, j), in(0, j + 1));
      add_triangle(mesh, o(last, j + 1), in(last, j), o(last, j));
      add_triangle(mesh, o(last, j + 1), in(last, j + 1), in(last, j));
    }
  } else {
    const int start = add_vertex(mesh, rings.front().centre), end = add_vertex(mesh, rings.back().centre);
    for (int j = 0; j < n; ++j) {
      add_triangle(mesh, start, o(0, j + 1), o(0, j));
      add_triangle(mesh, end, o(last, j), o(last, j + 1));
    }
  }
  return mesh;
}

}  // namespace mv::brlcad::detail
