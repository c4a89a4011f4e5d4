#include "model/reduce.h"

#include <meshoptimizer.h>

#include <algorithm>
#include <cmath>
#include <numeric>
#include <unordered_map>
#include <vector>

#include "geometry/error.h"
#include "model/import.h"

namespace mv {

void ReductionOptions::validate() const {
  const auto bad = [](const char* key, const char* what) { throw InputError("<reduce>", key, what); };
  if (!(std::isfinite(footprint_m) && footprint_m > 0)) bad("footprint_m", "must be a finite length > 0 (metres)");
  if (!(tolerance_footprints >= 0 && std::isfinite(tolerance_footprints))) bad("tolerance_footprints", "must be >= 0");
  if (!(min_part_footprints >= 0 && std::isfinite(min_part_footprints))) bad("min_part_footprints", "must be >= 0");
  if (!(coplanar_footprints >= 0 && std::isfinite(coplanar_footprints))) bad("coplanar_footprints", "must be >= 0");
  if (!(merge_angle_deg >= 0 && merge_angle_deg < 90)) bad("merge_angle_deg", "must lie in [0, 90) degrees");
  if (!(coarse_median_edge_footprints >= 0 && std::isfinite(coarse_median_edge_footprints)))
    bad("coarse_median_edge_footprints", "must be >= 0");
}

namespace {

// Union-find over vertex indices, for the connected parts of one surface.
struct Parts {
  std::vector<int> parent;
  explicit Parts(std::size_t n) : parent(n) { std::iota(parent.begin(), parent.end(), 0); }
  int find(int v) {
    while (parent[v] != v) v = parent[v] = parent[parent[v]];
    return v;
  }
  void join(int a, int b) { parent[find(a)] = find(b); }
};

// The triangles of one surface (model vertex indices) without its parts smaller than
// `min_diagonal_m`; counts the parts dropped.
std::vector<std::array<int, 3>> without_small_parts(const Model& m, const std::vector<std::array<int, 3>>& tris,
                                                    double min_diagonal_m, std::size_t& dropped) {
  Parts parts(m.vertices.size());
  for (const auto& t : tris) parts.join(t[0], t[1]), parts.join(t[1], t[2]);
  struct Box {
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = Eigen::Vector3d::Constant(-INFINITY);
  };
  std::unordered_map<int, Box> boxes;
  for (const auto& t : tris)
    for (int v : t) {
      Box& b = boxes[parts.find(v)];
      b.lo = b.lo.cwiseMin(m.vertices[v]);
      b.hi = b.hi.cwiseMax(m.vertices[v]);
    }
  std::vector<std::array<int, 3>> kept;
  for (const auto& t : tris)
    if (const Box& b = boxes[parts.find(t[0])]; (b.hi - b.lo).norm() >= min_diagonal_m) kept.push_back(t);
  for (const auto& [root, b] : boxes) dropped += (b.hi - b.lo).norm() < min_diagonal_m;
  return kept;
}

// meshoptimizer's quadric simplification of one surface's triangles (borders locked or not),
// stopping before the surface moves by more than `tolerance_m`. Indices stay model
// vertex indices.
std::vector<std::array<int, 3>> simplified(const Model& m, const std::vector<std::array<int, 3>>& tris, double tolerance_m,
                                           bool lock_borders) {
  if (tris.empty() || tolerance_m <= 0) return tris;
  std::unordered_map<int, unsigned> local;
  std::vector<int> global;
  std::vector<float> xyz;
  std::vector<unsigned> indices;
  indices.reserve(tris.size() * 3);
  for (const auto& t : tris)
    for (int v : t) {
      auto [it, fresh] = local.try_emplace(v, static_cast<unsigned>(global.size()));
      if (fresh) {
        global.push_back(v);
        for (int k = 0; k < 3; ++k) xyz.push_back(static_cast<float>(m.vertices[v][k]));
      }
      indices.push_back(it->second);
    }
  const float scale = meshopt_simplifyScale(xyz.data(), global.size(), 3 * sizeof(float));
  if (!(scale > 0)) return tris;
  std::vector<unsigned> out(indices.size());
  const std::size_t n = meshopt_simplify(out.data(), indices.data(), indices.size(), xyz.data(), global.size(),
                                         3 * sizeof(float), 0, static_cast<float>(tolerance_m / scale),
                                         lock_borders ? unsigned{meshopt_SimplifyLockBorder} : 0u, nullptr);
  std::vector<std::array<int, 3>> result;
  result.reserve(n / 3);
  for (std::size_t i = 0; i + 2 < n; i += 3)
    result.push_back({global[out[i]], global[out[i + 1]], global[out[i + 2]]});
  return result;
}

}  // namespace

Model reduce_model(const Model& model, const ReductionOptions& options, ReductionReport* report) {
  options.validate();
  ReductionReport r;
  r.triangles_before = model.triangle_count();
  r.faces_before = model.faces.size();
  r.edges_before = model.edges.size();
  const double fp = options.footprint_m;
  std::vector<double> lengths;
  lengths.reserve(model.edges.size());
  for (const Edge& e : model.edges) lengths.push_back((model.vertices[e.v1] - model.vertices[e.v0]).norm());
  if (!lengths.empty()) {
    std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
    r.median_edge_m = lengths[lengths.size() / 2];
  }
  if (options.coarse_median_edge_footprints > 0 && r.median_edge_m >= options.coarse_median_edge_footprints * fp) {
    r.triangles_after = r.triangles_before, r.faces_after = r.faces_before, r.edges_after = r.edges_before;
    if (report) *report = r;
    return model;  // already at the sensor's granularity
  }

  std::vector<std::vector<std::array<int, 3>>> by_surface(model.surfaces.size());
  for (const Face& f : model.faces)
    if (f.surface >= 0 && static_cast<std::size_t>(f.surface) < by_surface.size())
      by_surface[f.surface].insert(by_surface[f.surface].end(), f.triangles.begin(), f.triangles.end());

  std::vector<std::array<int, 3>> triangles;
  std::vector<int> triangle_surface;
  for (std::size_t s = 0; s < by_surface.size(); ++s) {
    const auto kept = without_small_parts(model, by_surface[s], options.min_part_footprints * fp, r.parts_dropped);
    for (const auto& t : simplified(model, kept, options.tolerance_footprints * fp, options.lock_borders)) {
      triangles.push_back(t);
      triangle_surface.push_back(static_cast<int>(s));
    }
  }
  Model out = model;
  if (!triangles.empty()) {
    ImportOptions io;
    io.merge_angle_deg = options.merge_angle_deg;
    io.coplanar_tolerance_m = options.coplanar_footprints * fp;
    try {
      out = build_brep(model.name, model.vertices, triangles, triangle_surface, model.surfaces, io);
      r.reduced = true;
    } catch (const InputError&) {
      out = model;  // every triangle degenerate after the collapse: keep the model as it was
    }
  }
  r.triangles_after = out.triangle_count();
  r.faces_after = out.faces.size();
  r.edges_after = out.edges.size();
  if (report) *report = r;
  return out;
}

}  // namespace mv
