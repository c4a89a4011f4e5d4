// Triangle soup -> BREP (model/import.h: build_brep, recentre).
//
// Pipeline: validate -> weld (hash grid) -> drop degenerate triangles -> pair the
// triangles around every edge -> merge coplanar neighbours (union-find) -> faces,
// their outer loops, and the model edges. Everything is hash maps or sorting, so a
// mesh of n triangles costs O(n log n).
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numeric>
#include <unordered_map>

#include "geometry/error.h"
#include "model/import.h"

namespace mv {
namespace {

void validate_options(const std::string& source, const ImportOptions& o) {
  auto bad = [&](const char* key, const std::string& what) { throw InputError(source, key, what); };
  if (!std::isfinite(o.merge_angle_deg) || o.merge_angle_deg < 0 || o.merge_angle_deg >= 90)
    bad("merge_angle_deg", "must be in [0, 90) degrees, got " + std::to_string(o.merge_angle_deg));
  if (!std::isfinite(o.coplanar_tolerance_m) || o.coplanar_tolerance_m < 0)
    bad("coplanar_tolerance_m", "must be a finite length >= 0, got " + std::to_string(o.coplanar_tolerance_m));
  if (!std::isfinite(o.weld_tolerance_m) || o.weld_tolerance_m < 0)
    bad("weld_tolerance_m", "must be a finite length >= 0, got " + std::to_string(o.weld_tolerance_m));
}

struct CellHash {
  std::size_t operator()(const std::array<std::int64_t, 3>& c) const {
    std::uint64_t h = 1469598103934665603ull;
    for (auto x : c) h = (h ^ static_cast<std::uint64_t>(x)) * 1099511628211ull;
    return static_cast<std::size_t>(h);
  }
};

// Welds positions closer than `tol` into the first one seen (so the result does
// not depend on hash order). Returns old index -> welded index; fills `welded`.
std::vector<int> weld(const std::vector<Eigen::Vector3d>& positions, double tol, std::vector<Eigen::Vector3d>& welded) {
  // Cells of size tol: any partner within tol lies in one of the 27 cells around.
  // A zero tolerance still needs a finite cell; 1e-9 m is far below any CAD feature.
  const double cell = std::max(tol, 1e-9);
  auto cell_of = [&](const Eigen::Vector3d& p) {
    std::array<std::int64_t, 3> c{};
    for (int i = 0; i < 3; ++i) {
      // Clamp so absurd coordinates cannot overflow the integer conversion.
      const double q = std::clamp(std::floor(p[i] / cell), -4.0e18, 4.0e18);
      c[i] = static_cast<std::int64_t>(q);
    }
    return c;
  };
  std::unordered_map<std::array<std::int64_t, 3>, std::vector<int>, CellHash> grid;
  grid.reserve(positions.size());
  std::vector<int> map(positions.size(), -1);
  const double tol2 = tol * tol;
  for (std::size_t i = 0; i < positions.size(); ++i) {
    const Eigen::Vector3d& p = positions[i];
    const auto c = cell_of(p);
    int found = -1;
    for (int dx = -1; dx <= 1 && found < 0; ++dx)
      for (int dy = -1; dy <= 1 && found < 0; ++dy)
        for (int dz = -1; dz <= 1 && found < 0; ++dz) {
          const auto it = grid.find({c[0] + dx, c[1] + dy, c[2] + dz});
          if (it == grid.end()) continue;
          for (int w : it->second)
            if ((welded[w] - p).squaredNorm() <= tol2) {
              found = w;
              break;
            }
        }
    if (found < 0) {
      found = static_cast<int>(welded.size());
      welded.push_back(p);
      grid[c].push_back(found);
    }
    map[i] = found;
  }
  return map;
}

// One directed side of a triangle: from tri[k] to tri[(k+1)%3].
struct HalfEdge {
  std::uint64_t key;  // unordered vertex pair, for grouping
  int tri;
  int k;
};

std::uint64_t edge_key(int a, int b) {
  const auto lo = static_cast<std::uint64_t>(std::min(a, b));
  const auto hi = static_cast<std::uint64_t>(std::max(a, b));
  return (hi << 32) | lo;
}

struct UnionFind {
  std::vector<int> parent;
  explicit UnionFind(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int x) {
    while (parent[x] != x) x = parent[x] = parent[parent[x]];
    return x;
  }
};

// Running plane of a set of merged triangles: sums weighted by twice the area.
struct PlaneSum {
  Eigen::Vector3d normal_sum = Eigen::Vector3d::Zero();    // sum of cross products
  Eigen::Vector3d centroid_sum = Eigen::Vector3d::Zero();  // sum of |cross| * centroid
  double weight = 0;                                       // sum of |cross|
  Eigen::Vector3d normal() const { return normal_sum.normalized(); }
  double distance(const Eigen::Vector3d& p) const { return std::abs(normal().dot(p - centroid_sum / weight)); }
};

}  // namespace

Model build_brep(std::string name, const std::vector<Eigen::Vector3d>& positions,
                 const std::vector<std::array<int, 3>>& triangles, const std::vector<int>& triangle_surface,
                 std::vector<Surface> surfaces, const ImportOptions& options, ImportReport* report) {
  const std::string source = name.empty() ? std::string("<model>") : name;
  validate_options(source, options);
  if (triangle_surface.size() != triangles.size())
    throw InputError(source, "triangle_surface",
                     "has " + std::to_string(triangle_surface.size()) + " entries for " +
                         std::to_string(triangles.size()) + " triangles");
  for (std::size_t i = 0; i < positions.size(); ++i)
    if (!positions[i].allFinite()) throw InputError(source, "positions[" + std::to_string(i) + "]", "is not finite");
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    for (int v : triangles[t])
      if (v < 0 || static_cast<std::size_t>(v) >= positions.size())
        throw InputError(source, "triangles[" + std::to_string(t) + "]",
                         "vertex index " + std::to_string(v) + " out of range [0, " +
                             std::to_string(positions.size()) + ")");
    const int s = triangle_surface[t];
    if (s < 0 || static_cast<std::size_t>(s) >= surfaces.size())
      throw InputError(source, "triangle_surface[" + std::to_string(t) + "]",
                       "surface index " + std::to_string(s) + " out of range [0, " + std::to_string(surfaces.size()) +
                           ")");
  }

  // --- weld, then drop degenerate triangles -------------------------------------
  std::vector<Eigen::Vector3d> welded;
  const std::vector<int> weld_map = weld(positions, options.weld_tolerance_m, welded);
  std::vector<std::array<int, 3>> tris;
  std::vector<int> tri_surface;
  std::vector<Eigen::Vector3d> tri_cross;  // (b - a) x (c - a): twice the area along the normal
  tris.reserve(triangles.size());
  std::size_t degenerate = 0;
  // Near-zero area: either below the weld scale (a sliver thinner than what we
  // consider one point) or collinear to rounding (relative to the longest side).
  const double min_cross_abs = options.weld_tolerance_m * options.weld_tolerance_m;
  for (std::size_t t = 0; t < triangles.size(); ++t) {
    const std::array<int, 3> w{weld_map[triangles[t][0]], weld_map[triangles[t][1]], weld_map[triangles[t][2]]};
    if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2]) {
      ++degenerate;
      continue;
    }
    const Eigen::Vector3d& a = welded[w[0]];
    const Eigen::Vector3d& b = welded[w[1]];
    const Eigen::Vector3d& c = welded[w[2]];
    const Eigen::Vector3d cross = (b - a).cross(c - a);
    const double longest2 = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
    const double n = cross.norm();
    if (n <= min_cross_abs || n <= 1e-12 * longest2) {
      ++degenerate;
      continue;
    }
    tris.push_back(w);
    tri_surface.push_back(triangle_surface[t]);
    tri_cross.push_back(cross);
  }
  if (tris.empty())
    throw InputError(source, "triangles",
                     "no non-degenerate triangles (" + std::to_string(triangles.size()) + " given, " +
                         std::to_string(degenerate) + " degenerate)");

  // Keep only the vertices that triangles use, in order of first use.
  Model model;
  model.name = std::move(name);
  model.surfaces = std::move(surfaces);
  {
    std::vector<int> compact(welded.size(), -1);
    for (auto& t : tris)
      for (int& v : t) {
        if (compact[v] < 0) {
          compact[v] = static_cast<int>(model.vertices.size());
          model.vertices.push_back(welded[v]);
        }
        v = compact[v];
      }
  }
  const int nt = static_cast<int>(tris.size());
  auto tri_normal = [&](int t) -> Eigen::Vector3d { return tri_cross[t].normalized(); };

  // --- pair the triangles around each edge --------------------------------------
  std::vector<HalfEdge> half_edges;
  half_edges.reserve(3 * tris.size());
  for (int t = 0; t < nt; ++t)
    for (int k = 0; k < 3; ++k) half_edges.push_back({edge_key(tris[t][k], tris[t][(k + 1) % 3]), t, k});
  std::sort(half_edges.begin(), half_edges.end(), [](const HalfEdge& a, const HalfEdge& b) {
    return a.key != b.key ? a.key < b.key : (a.tri != b.tri ? a.tri < b.tri : a.k < b.k);
  });
  auto from = [&](const HalfEdge& h) { return tris[h.tri][h.k]; };
  auto to = [&](const HalfEdge& h) { return tris[h.tri][(h.k + 1) % 3]; };

  // partner[i]: index into half_edges of the half-edge across the edge, or -1.
  std::vector<int> partner(half_edges.size(), -1);
  for (std::size_t g = 0; g < half_edges.size();) {
    std::size_t e = g;
    while (e < half_edges.size() && half_edges[e].key == half_edges[g].key) ++e;
    const std::size_t n = e - g;
    if (n == 2) {
      // A manifold edge pairs even if the two sides run the same way (an
      // inconsistently wound mesh); their normals then disagree and they stay
      // separate faces with a crease between them.
      partner[g] = static_cast<int>(g + 1);
      partner[g + 1] = static_cast<int>(g);
    } else if (n > 2) {
      // Non-manifold edge (touching solids, fins, duplicated triangles): pair
      // greedily, best first: opposite winding (a consistent surface), then the
      // same part, then the most nearly parallel normals (the pair that would
      // merge into one face). Half-edges left over become boundary edges.
      struct Candidate {
        int rank;
        double dot;
        std::size_t i, j;
      };
      std::vector<Candidate> cands;
      for (std::size_t i = g; i < e; ++i)
        for (std::size_t j = i + 1; j < e; ++j) {
          const HalfEdge& a = half_edges[i];
          const HalfEdge& b = half_edges[j];
          if (a.tri == b.tri) continue;
          const int rank = (from(a) == from(b) ? 2 : 0) + (tri_surface[a.tri] != tri_surface[b.tri] ? 1 : 0);
          cands.push_back({rank, tri_normal(a.tri).dot(tri_normal(b.tri)), i, j});
        }
      std::stable_sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) {
        return a.rank != b.rank ? a.rank < b.rank : a.dot > b.dot;
      });
      for (const Candidate& c : cands)
        if (partner[c.i] < 0 && partner[c.j] < 0) {
          partner[c.i] = static_cast<int>(c.j);
          partner[c.j] = static_cast<int>(c.i);
        }
    }
    g = e;
  }

  // --- merge coplanar neighbours of the same surface ----------------------------
  // Each candidate is checked against the running plane of both growing faces, not
  // just its neighbour, so a finely tessellated curve cannot creep into one "face".
  UnionFind uf(tris.size());
  std::vector<PlaneSum> plane(tris.size());
  for (int t = 0; t < nt; ++t) {
    const double w = tri_cross[t].norm();
    const auto& v = tris[t];
    plane[t].normal_sum = tri_cross[t];
    plane[t].centroid_sum = w * (model.vertices[v[0]] + model.vertices[v[1]] + model.vertices[v[2]]) / 3.0;
    plane[t].weight = w;
  }
  struct Merge {
    double dot;
    int a, b;
  };
  std::vector<Merge> merges;
  for (std::size_t i = 0; i < half_edges.size(); ++i) {
    const int j = partner[i];
    if (j <= static_cast<int>(i)) continue;
    const int ta = half_edges[i].tri, tb = half_edges[j].tri;
    if (tri_surface[ta] != tri_surface[tb]) continue;
    merges.push_back({tri_normal(ta).dot(tri_normal(tb)), ta, tb});
  }
  std::stable_sort(merges.begin(), merges.end(), [](const Merge& x, const Merge& y) { return x.dot > y.dot; });
  // "Differ by less than merge_angle_deg": strict, so 0 degrees disables merging.
  const double cos_limit = std::cos(options.merge_angle_deg * M_PI / 180.0);
  const double tol = options.coplanar_tolerance_m;
  auto within = [&](const PlaneSum& p, int t) {
    for (int v : tris[t])
      if (p.distance(model.vertices[v]) > tol) return false;
    return true;
  };
  for (const Merge& m : merges) {
    if (!(m.dot > cos_limit)) break;  // sorted: every later pair bends more
    const int ra = uf.find(m.a), rb = uf.find(m.b);
    if (ra == rb) continue;
    if (!(plane[ra].normal().dot(plane[rb].normal()) > cos_limit)) continue;
    if (!within(plane[ra], m.b) || !within(plane[rb], m.a)) continue;
    uf.parent[rb] = ra;
    plane[ra].normal_sum += plane[rb].normal_sum;
    plane[ra].centroid_sum += plane[rb].centroid_sum;
    plane[ra].weight += plane[rb].weight;
  }

  // --- faces --------------------------------------------------------------------
  std::vector<int> face_of_root(tris.size(), -1), tri_face(tris.size());
  for (int t = 0; t < nt; ++t) {
    const int r = uf.find(t);
    if (face_of_root[r] < 0) {
      face_of_root[r] = static_cast<int>(model.faces.size());
      Face f;
      f.surface = tri_surface[t];
      model.faces.push_back(std::move(f));
    }
    tri_face[t] = face_of_root[r];
    model.faces[tri_face[t]].triangles.push_back(tris[t]);
  }
  std::vector<Eigen::Vector3d> face_centroid_sum(model.faces.size(), Eigen::Vector3d::Zero());
  std::vector<Eigen::Vector3d> face_cross_sum(model.faces.size(), Eigen::Vector3d::Zero());
  for (int t = 0; t < nt; ++t) {
    const int f = tri_face[t];
    const auto& v = tris[t];
    const double w = tri_cross[t].norm();
    face_cross_sum[f] += tri_cross[t];
    face_centroid_sum[f] += w * (model.vertices[v[0]] + model.vertices[v[1]] + model.vertices[v[2]]) / 3.0;
    model.faces[f].area += 0.5 * w;
  }
  for (std::size_t f = 0; f < model.faces.size(); ++f) {
    Face& face = model.faces[f];
    face.normal = face_cross_sum[f].normalized();
    face.offset = face.normal.dot(face_centroid_sum[f] / (2.0 * face.area));
  }

  // --- edges and the boundary half-edges of each face ----------------------------
  // Edge orientation: v0 -> v1 runs counter-clockwise around face_a seen from
  // outside; face_a is the lower face index of a crease.
  std::vector<std::vector<std::array<int, 2>>> face_boundary(model.faces.size());
  for (std::size_t i = 0; i < half_edges.size(); ++i) {
    const HalfEdge& h = half_edges[i];
    const int f = tri_face[h.tri];
    const int j = partner[i];
    if (j >= 0 && tri_face[half_edges[j].tri] == f) continue;  // internal to a merged face
    face_boundary[f].push_back({from(h), to(h)});
    if (j < 0) {
      model.edges.push_back({from(h), to(h), f, -1});
    } else if (static_cast<int>(i) < j) {
      const int g = tri_face[half_edges[j].tri];
      if (f < g)
        model.edges.push_back({from(h), to(h), f, g});
      else
        model.edges.push_back({from(half_edges[j]), to(half_edges[j]), g, f});
    }
  }

  // Outer loop: chain the face's boundary half-edges (they run counter-clockwise
  // seen from outside) into loops and keep the longest by perimeter — holes and
  // islands are shorter than the outline that contains them.
  for (std::size_t f = 0; f < model.faces.size(); ++f) {
    const auto& hes = face_boundary[f];
    std::unordered_map<int, std::vector<int>> outgoing;
    for (std::size_t i = 0; i < hes.size(); ++i) outgoing[hes[i][0]].push_back(static_cast<int>(i));
    std::vector<char> used(hes.size(), 0);
    double best_length = -1;
    std::vector<int> best;
    for (std::size_t s = 0; s < hes.size(); ++s) {
      if (used[s]) continue;
      std::vector<int> loop;
      double length = 0;
      int cur = static_cast<int>(s);
      while (cur >= 0) {
        used[cur] = 1;
        loop.push_back(hes[cur][0]);
        length += (model.vertices[hes[cur][1]] - model.vertices[hes[cur][0]]).norm();
        const int at = hes[cur][1];
        if (at == hes[s][0]) break;  // closed
        cur = -1;
        for (int next : outgoing[at])
          if (!used[next]) {
            cur = next;
            break;
          }
      }
      if (length > best_length) {
        best_length = length;
        best = std::move(loop);
      }
    }
    model.faces[f].boundary_vertices = std::move(best);
  }

  if (report) {
    report->source_triangles = triangles.size();
    report->degenerate_triangles_dropped = degenerate;
    report->merged_faces = model.faces.size();
    report->edges = model.edges.size();
  }
  return model;
}

void recentre(Model& model) {
  if (model.vertices.empty()) return;
  const Eigen::Vector3d centre = 0.5 * (model.bbox_min() + model.bbox_max());
  for (auto& v : model.vertices) v -= centre;
  // The plane n.x = d moves with its points: d' = n.(x - c) = d - n.c.
  for (auto& f : model.faces) f.offset -= f.normal.dot(centre);
}

}  // namespace mv
