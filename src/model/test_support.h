// model/test_support.h — helpers shared by the model layer's tests (not part of mv_model).
#pragma once

#include <Eigen/Geometry>
#include <array>
#include <cmath>
#include <numbers>
#include <utility>
#include <vector>

#include "model/model.h"

namespace mv::test {

// A triangle soup in the model frame (metres).
struct Soup {
  std::vector<Eigen::Vector3d> positions;
  std::vector<std::array<int, 3>> triangles;
};

// The axis-aligned box [lo, hi] as 8 corners and 12 triangles, counter-clockwise
// seen from outside. Winding is fixed against the box centre so the fixture does
// not depend on a hand-written index table being right.
inline Soup box_soup(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  Soup s;
  for (int i = 0; i < 8; ++i) s.positions.emplace_back(i & 1 ? hi.x() : lo.x(), i & 2 ? hi.y() : lo.y(), i & 4 ? hi.z() : lo.z());
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  // Each side: the corners with bit `axis` fixed, listed around the square.
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const int a = 1 << ((axis + 1) % 3), b = 1 << ((axis + 2) % 3), fixed = side ? 1 << axis : 0;
      std::array<int, 4> q{fixed, fixed | a, fixed | a | b, fixed | b};
      const Eigen::Vector3d& p0 = s.positions[q[0]];
      const Eigen::Vector3d n = (s.positions[q[1]] - p0).cross(s.positions[q[2]] - p0);
      if (n.dot(p0 - centre) < 0) std::swap(q[1], q[3]);
      s.triangles.push_back({q[0], q[1], q[2]});
      s.triangles.push_back({q[0], q[2], q[3]});
    }
  return s;
}

// A UV sphere of radius r about the origin (rings x segments), counter-clockwise seen
// from outside; winding fixed against the centre.
inline Soup uv_sphere(double r, int rings, int segments) {
  Soup s;
  for (int i = 0; i <= rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const double th = std::numbers::pi * i / rings, ph = 2 * std::numbers::pi * j / segments;
      s.positions.emplace_back(r * std::sin(th) * std::cos(ph), r * std::cos(th), r * std::sin(th) * std::sin(ph));
    }
  const auto at = [&](int i, int j) { return i * segments + (j % segments); };
  for (int i = 0; i < rings; ++i)
    for (int j = 0; j < segments; ++j) {
      const int a = at(i, j), b = at(i, j + 1), c = at(i + 1, j), d = at(i + 1, j + 1);
      if (i > 0) s.triangles.push_back({a, b, c});
      if (i < rings - 1) s.triangles.push_back({b, d, c});
    }
  for (auto& t : s.triangles) {
    const Eigen::Vector3d n = (s.positions[t[1]] - s.positions[t[0]]).cross(s.positions[t[2]] - s.positions[t[0]]);
    if (n.dot(s.positions[t[0]] + s.positions[t[1]] + s.positions[t[2]]) < 0) std::swap(t[1], t[2]);
  }
  return s;
}

// Signed volume enclosed by triangles (divergence theorem); positive when they
// face outward.
inline double signed_volume(const std::vector<Eigen::Vector3d>& v, const std::vector<std::array<int, 3>>& tris) {
  double six_v = 0;
  for (const auto& t : tris) six_v += v[t[0]].dot(v[t[1]].cross(v[t[2]]));
  return six_v / 6.0;
}

inline std::vector<std::array<int, 3>> all_triangles(const Model& m, int surface = -1) {
  std::vector<std::array<int, 3>> out;
  for (const auto& f : m.faces)
    if (surface < 0 || f.surface == surface) out.insert(out.end(), f.triangles.begin(), f.triangles.end());
  return out;
}

// Largest distance of any vertex of any face from that face's plane, metres.
inline double max_plane_deviation(const Model& m) {
  double worst = 0;
  for (const auto& f : m.faces)
    for (const auto& t : f.triangles)
      for (int v : t) worst = std::max(worst, std::abs(f.normal.dot(m.vertices[v]) - f.offset));
  return worst;
}

}  // namespace mv::test
