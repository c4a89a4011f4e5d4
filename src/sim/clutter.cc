#include "sim/clutter.h"

#include <array>
#include <cmath>
#include <map>

#include "sim/random.h"

namespace mv {
namespace {

struct MeshBuilder {
  TriangleMesh& m;
  int add_vertex(const Eigen::Vector3d& p) {
    m.vertices.push_back(p.cast<float>());
    return static_cast<int>(m.vertices.size()) - 1;
  }
  void add_triangle(int a, int b, int c, ClutterSurface s) {
    m.triangles.push_back({a, b, c});
    m.surface_ids.push_back(static_cast<int>(s));
    m.face_ids.push_back(static_cast<int>(m.face_ids.size()));
  }
};

// A closed cone (or frustum when top_radius > 0) about +y with `sides` facets,
// counter-clockwise from outside.
void add_frustum(MeshBuilder& b, const Eigen::Vector3d& base, double base_radius, double top_radius, double height,
                 int sides, double phase, ClutterSurface s) {
  std::vector<int> bottom, top;
  for (int k = 0; k < sides; ++k) {
    const double a = phase + 2 * M_PI * k / sides;
    const Eigen::Vector3d dir(std::cos(a), 0, std::sin(a));
    bottom.push_back(b.add_vertex(base + base_radius * dir));
    if (top_radius > 0) top.push_back(b.add_vertex(base + Eigen::Vector3d(0, height, 0) + top_radius * dir));
  }
  const int apex = top_radius > 0 ? -1 : b.add_vertex(base + Eigen::Vector3d(0, height, 0));
  const int centre = b.add_vertex(base);
  for (int k = 0; k < sides; ++k) {
    const int k1 = (k + 1) % sides;
    // Angles increase from +x toward +z, which is clockwise seen from above (+y), so
    // outward side triangles run bottom[k1] -> bottom[k] -> top.
    if (top_radius > 0) {
      b.add_triangle(bottom[k1], bottom[k], top[k], s);
      b.add_triangle(bottom[k1], top[k], top[k1], s);
    } else {
      b.add_triangle(bottom[k1], bottom[k], apex, s);
    }
    b.add_triangle(centre, bottom[k], bottom[k1], s);  // the base, facing down
  }
  if (top_radius > 0) {
    const int tc = b.add_vertex(base + Eigen::Vector3d(0, height, 0));
    for (int k = 0; k < sides; ++k) b.add_triangle(tc, top[(k + 1) % sides], top[k], s);
  }
}

// Unit icosphere (subdivided `levels` times), outward counter-clockwise triangles.
struct Sphere {
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<int, 3>> t;
};
Sphere icosphere(int levels) {
  const double p = (1 + std::sqrt(5.0)) / 2;
  Sphere s;
  s.v = {{-1, p, 0}, {1, p, 0}, {-1, -p, 0}, {1, -p, 0}, {0, -1, p}, {0, 1, p},
         {0, -1, -p}, {0, 1, -p}, {p, 0, -1}, {p, 0, 1}, {-p, 0, -1}, {-p, 0, 1}};
  for (auto& x : s.v) x.normalize();
  s.t = {{0, 11, 5}, {0, 5, 1}, {0, 1, 7}, {0, 7, 10}, {0, 10, 11}, {1, 5, 9}, {5, 11, 4},
         {11, 10, 2}, {10, 7, 6}, {7, 1, 8}, {3, 9, 4}, {3, 4, 2}, {3, 2, 6}, {3, 6, 8},
         {3, 8, 9}, {4, 9, 5}, {2, 4, 11}, {6, 2, 10}, {8, 6, 7}, {9, 8, 1}};
  for (int l = 0; l < levels; ++l) {
    std::map<std::pair<int, int>, int> mid;
    auto midpoint = [&](int a, int b) {
      const auto key = std::minmax(a, b);
      const auto it = mid.find(key);
      if (it != mid.end()) return it->second;
      s.v.push_back((s.v[a] + s.v[b]).normalized());
      return mid[key] = static_cast<int>(s.v.size()) - 1;
    };
    std::vector<std::array<int, 3>> next;
    for (const auto& tri : s.t) {
      const int a = midpoint(tri[0], tri[1]), b = midpoint(tri[1], tri[2]), c = midpoint(tri[2], tri[0]);
      next.push_back({tri[0], a, c});
      next.push_back({tri[1], b, a});
      next.push_back({tri[2], c, b});
      next.push_back({a, b, c});
    }
    s.t = std::move(next);
  }
  return s;
}

// A lumpy ellipsoid (bush, rock, broadleaf crown): the icosphere scaled by `radii`
// with each vertex pushed in or out by up to `lumpiness`.
void add_blob(MeshBuilder& b, const Sphere& unit, const Eigen::Vector3d& centre, const Eigen::Vector3d& radii,
              double lumpiness, sim::CounterRng& rng, ClutterSurface s) {
  const int first = static_cast<int>(b.m.vertices.size());
  for (const auto& v : unit.v) {
    const double k = 1 + lumpiness * (2 * rng.uniform() - 1);
    b.add_vertex(centre + k * v.cwiseProduct(radii));
  }
  for (const auto& t : unit.t) b.add_triangle(first + t[0], first + t[1], first + t[2], s);
}

void add_conifer(MeshBuilder& b, const Eigen::Vector3d& base, double height, sim::CounterRng& rng) {
  const double trunk_h = 0.18 * height, r = 0.22 * height * rng.uniform(0.8, 1.2);
  const double phase = rng.uniform(0, 2 * M_PI);
  add_frustum(b, base - Eigen::Vector3d(0, 0.3, 0), 0.03 * height + 0.1, 0.02 * height + 0.08, trunk_h + 0.3, 6, phase,
              ClutterSurface::bark);
  add_frustum(b, base + Eigen::Vector3d(0, trunk_h, 0), r, 0, 0.6 * height, 9, phase, ClutterSurface::foliage);
  add_frustum(b, base + Eigen::Vector3d(0, trunk_h + 0.38 * height, 0), 0.7 * r, 0, 0.62 * height - trunk_h, 9,
              phase + 0.3, ClutterSurface::foliage);
}

void add_broadleaf(MeshBuilder& b, const Sphere& unit, const Eigen::Vector3d& base, double height, sim::CounterRng& rng) {
  const double trunk_h = 0.35 * height, crown_r = 0.33 * height * rng.uniform(0.8, 1.2);
  add_frustum(b, base - Eigen::Vector3d(0, 0.3, 0), 0.035 * height + 0.08, 0.025 * height + 0.06, trunk_h + 0.5, 6,
              rng.uniform(0, 6.3), ClutterSurface::bark);
  add_blob(b, unit, base + Eigen::Vector3d(0, trunk_h + 0.8 * crown_r, 0), Eigen::Vector3d(crown_r, 0.85 * crown_r, crown_r),
           0.18, rng, ClutterSurface::foliage);
}

double distance_to_segment(const Eigen::Vector2d& p, const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  const Eigen::Vector2d ab = b - a;
  const double len2 = ab.squaredNorm();
  const double t = len2 > 0 ? std::clamp((p - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

}  // namespace

TriangleMesh make_clutter(std::uint64_t seed, const Terrain& terrain, const Eigen::Vector2d& sensor_xz,
                          const Eigen::Vector2d& target_xz, const std::vector<KeepOut>& keep_outs,
                          const ClutterOptions& options) {
  TriangleMesh mesh;
  mesh.object_id = 0;
  MeshBuilder b{mesh};
  const Sphere sphere0 = icosphere(0), sphere1 = icosphere(1);
  sim::CounterRng rng(seed, sim::Stream::clutter);
  const Eigen::Vector2d view = (target_xz - sensor_xz).normalized();
  const Eigen::Vector2d across(-view.y(), view.x());
  const double margin = 2.0;  // keep items this far inside the terrain's edge
  auto free_at = [&](const Eigen::Vector2d& p, double radius) {
    if (!terrain.contains(p.x() + (p.x() > 0 ? radius + margin : -radius - margin), p.y()) ||
        !terrain.contains(p.x(), p.y() + (p.y() > 0 ? radius + margin : -radius - margin)))
      return false;
    for (const auto& k : keep_outs)
      if (distance_to_segment(p, k.a, k.b) < k.radius_m + radius) return false;
    return true;
  };
  auto ground = [&](const Eigen::Vector2d& p) { return Eigen::Vector3d(p.x(), terrain.height(p.x(), p.y()), p.y()); };
  // A random point of the sensor's sector, denser nearer the target's range.
  auto sector_point = [&]() {
    const double r = rng.uniform(20, 400), a = rng.uniform(-0.52, 0.52);
    return Eigen::Vector2d(sensor_xz + r * (std::cos(a) * view + std::sin(a) * across));
  };
  constexpr int kTries = 20;  // rejection sampling: an item that finds no free spot is skipped
  for (int n = 0; n < options.trees; ++n)
    for (int tries = 0; tries < kTries; ++tries) {
      const Eigen::Vector2d p = sector_point();
      const double h = rng.uniform(5, 12);
      if (!free_at(p, 0.3 * h)) continue;
      if (rng.uniform() < 0.65)
        add_conifer(b, ground(p), h, rng);
      else
        add_broadleaf(b, sphere1, ground(p), h, rng);
      break;
    }
  for (int n = 0; n < options.bushes; ++n)
    for (int tries = 0; tries < kTries; ++tries) {
      const Eigen::Vector2d p = sector_point();
      const double r = rng.uniform(0.4, 1.4);
      if (!free_at(p, r)) continue;
      add_blob(b, sphere1, ground(p) + Eigen::Vector3d(0, 0.35 * r, 0), Eigen::Vector3d(r, 0.7 * r, r * rng.uniform(0.7, 1.3)),
               0.22, rng, ClutterSurface::bush);
      break;
    }
  for (int n = 0; n < options.rocks; ++n)
    for (int tries = 0; tries < kTries; ++tries) {
      const Eigen::Vector2d p = sector_point();
      const double r = rng.uniform(0.25, 0.9);
      if (!free_at(p, r)) continue;
      add_blob(b, sphere0, ground(p) + Eigen::Vector3d(0, 0.1 * r, 0),
               Eigen::Vector3d(r, 0.55 * r, r * rng.uniform(0.6, 1.2)), 0.25, rng, ClutterSurface::rock);
      break;
    }
  if (options.tree_line) {
    const double range = (target_xz - sensor_xz).norm() + options.tree_line_distance_m;
    const double half_width = range * std::tan(0.40) + 30;  // the colour camera's half-FOV is 0.35 rad
    const Eigen::Vector2d centre = target_xz + options.tree_line_distance_m * view;
    for (int row = 0; row < 3; ++row)
      for (double s = -half_width; s <= half_width; s += rng.uniform(3.5, 7.0)) {
        const Eigen::Vector2d p = centre + (s + rng.uniform(-1.5, 1.5)) * across +
                                  (row * 6.0 + rng.uniform(-2.5, 2.5)) * view;
        const double h = rng.uniform(7, 14);
        if (!free_at(p, 0.3 * h)) continue;
        if (rng.uniform() < 0.7)
          add_conifer(b, ground(p), h, rng);
        else
          add_broadleaf(b, sphere1, ground(p), h, rng);
      }
  }
  return mesh;
}

TriangleMesh transformed(TriangleMesh mesh, const Rigid3& b_from_a) {
  for (auto& v : mesh.vertices) v = (b_from_a * v.cast<double>()).cast<float>();
  return mesh;
}

}  // namespace mv
