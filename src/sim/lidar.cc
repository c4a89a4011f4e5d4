#include "sim/lidar.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

#include "geometry/error.h"
#include "sim/clutter.h"
#include "sim/random.h"

namespace mv {

const char* to_string(LidarReturn r) { return r == LidarReturn::first ? "first" : "last"; }

namespace {

constexpr double kDeg = std::numbers::pi / 180;

void require(bool ok, const std::string& source, const std::string& field, const std::string& what) {
  if (!ok) throw InputError(source, "lidar." + field, what);
}

// Near-infrared (905 nm) reflectance of what a sub-ray hit: vegetation is bright in
// the NIR, soil and stone moderate; painted vehicles from their parts' albedo.
double reflectance(const SimWorld& w, const HitRecord& h, const Eigen::Vector3d& point_in_world) {
  if (h.mesh == kTerrainMesh) {
    const Eigen::Vector3d p = w.site_from_world * point_in_world;
    switch (w.terrain->type(p.x(), p.z())) {
      case TerrainType::grass: return 0.35;
      case TerrainType::dirt: return 0.25;
      case TerrainType::gravel: return 0.30;
    }
    return 0.3;
  }
  if (h.mesh == kClutterMesh) {
    switch (static_cast<ClutterSurface>(h.surface_id)) {
      case ClutterSurface::foliage: return 0.50;
      case ClutterSurface::bush: return 0.45;
      case ClutterSurface::bark: return 0.30;
      case ClutterSurface::rock: return 0.30;
    }
    return 0.3;
  }
  const std::size_t v = static_cast<std::size_t>(h.mesh - kFirstVehicleMesh);
  if (v >= w.vehicle_surfaces.size()) return 0.3;
  const auto& surfaces = w.vehicle_surfaces[v];
  if (h.surface_id < 0 || h.surface_id >= static_cast<int>(surfaces.size())) return 0.3;
  return std::min(1.0, 0.1 + surfaces[static_cast<std::size_t>(h.surface_id)].material.albedo.mean());
}

// One echo candidate: sub-ray j's hit.
struct Candidate {
  int ray = -1;
  double t = 0, cos_incidence = 0;
};

// The beam's sub-ray directions (lidar frame): the centre, then n - 1 on the circle of
// angular radius `half` around it.
void beam_rays(const SpinningLidar& l, int row, int col, int n, double half, Eigen::Vector3d* out) {
  const double e = l.beam_elevation_rad[static_cast<std::size_t>(row)], a = l.azimuth_of_col(col);
  const Eigen::Vector3d d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
  const Eigen::Vector3d e_az(-std::sin(a), std::cos(a), 0);
  const Eigen::Vector3d e_el(-std::sin(e) * std::cos(a), -std::sin(e) * std::sin(a), std::cos(e));
  out[0] = d;
  const double r = std::tan(half);
  for (int k = 1; k < n; ++k) {
    const double phi = 2 * std::numbers::pi * (k - 1) / (n - 1);
    out[k] = (d + r * (std::cos(phi) * e_az + std::sin(phi) * e_el)).normalized();
  }
}

}  // namespace

void LidarOptions::validate(const std::string& source) const {
  auto fin = [](double x) { return std::isfinite(x); };
  require(beams >= 1 && beams <= 1024, source, "beams", "needs 1 to 1024 beams");
  require(fin(top_deg) && fin(bottom_deg) && top_deg < 89 && bottom_deg > -89 && (beams == 1 || top_deg > bottom_deg),
          source, "top_deg", "beam elevations must be within (-89, 89) degrees, the top above the bottom");
  require(fin(azimuth_step_deg) && azimuth_step_deg >= 0.01 && azimuth_step_deg <= 10, source, "azimuth_step_deg",
          "the azimuth step must be in [0.01, 10] degrees");
  require(fin(max_range_m) && max_range_m > 0 && max_range_m <= 1000, source, "max_range_m",
          "the maximum range must be in (0, 1000] m");
  require(fin(min_range_m) && min_range_m >= 0 && min_range_m < max_range_m, source, "min_range_m",
          "the minimum range must be in [0, max range)");
  require(fin(divergence_mrad) && divergence_mrad >= 0 && divergence_mrad <= 50, source, "divergence_mrad",
          "the beam divergence must be in [0, 50] mrad");
  require(footprint_rays >= 1 && footprint_rays <= 33, source, "footprint_rays", "footprint rays must be 1 to 33");
  require(fin(echo_separation_m) && echo_separation_m > 0, source, "echo_separation_m", "must be > 0 m");
  require(fin(sigma_m) && sigma_m >= 0 && sigma_m <= 10, source, "sigma_m", "range noise must be in [0, 10] m");
  require(fin(sigma_range_fraction) && sigma_range_fraction >= 0 && sigma_range_fraction <= 0.1, source,
          "sigma_range_fraction", "the range-proportional noise must be in [0, 0.1]");
  require(fin(min_cos_incidence) && min_cos_incidence > 0 && min_cos_incidence <= 1, source, "min_cos_incidence",
          "must be in (0, 1]");
  require(fin(max_incidence_deg) && max_incidence_deg > 0 && max_incidence_deg <= 90, source, "max_incidence_deg",
          "must be in (0, 90] degrees");
  require(fin(dropout) && dropout >= 0 && dropout <= 1, source, "dropout", "the dropout probability must be in [0, 1]");
}

SpinningLidar LidarOptions::lidar() const {
  const int cols = std::max(1, static_cast<int>(std::lround(360.0 / azimuth_step_deg)));
  return SpinningLidar::full_turn(SpinningLidar::even_beams(beams, top_deg, bottom_deg), cols, max_range_m);
}

double LidarOptions::sigma_at(double range_m, double cos_incidence) const {
  return (sigma_m + sigma_range_fraction * range_m) / std::max(cos_incidence, min_cos_incidence);
}

LidarRender render_spinning_lidar(const SimWorld& w, const Rigid3& world_from_lidar, const LidarOptions& o,
                                  std::uint64_t seed) {
  o.validate();
  LidarRender out;
  out.lidar = o.lidar();
  const SpinningLidar& l = out.lidar;
  const int rows = l.rows(), cols = l.cols(), n = o.footprint_rays;
  const std::size_t cells = static_cast<std::size_t>(rows) * cols;
  out.first.assign(cells, LidarEcho{});
  out.last.assign(cells, LidarEcho{});
  out.rays = cells * static_cast<std::size_t>(n);
  const double half = 0.5e-3 * o.divergence_mrad;
  const double cos_max = std::cos(o.max_incidence_deg * kDeg);
  const Eigen::Vector3d origin = world_from_lidar.translation;
  const Eigen::Vector3f origin_f = origin.cast<float>();
  const Eigen::Matrix3d world_r = world_from_lidar.rotation_matrix();
  const float near = static_cast<float>(o.min_range_m), far = static_cast<float>(o.max_range_m);
  constexpr std::size_t kCellsPerTask = 64;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, cells, kCellsPerTask), [&](const tbb::blocked_range<std::size_t>& r) {
    const std::size_t m = r.size() * static_cast<std::size_t>(n);
    std::vector<Eigen::Vector3d> dir(m);  // lidar frame
    std::vector<HitRecord> hits(m);
    for (std::size_t c = r.begin(); c < r.end(); ++c)
      beam_rays(l, static_cast<int>(c / cols), static_cast<int>(c % cols), n, half, &dir[(c - r.begin()) * n]);
    RayPacket16 packet;
    for (std::size_t first = 0; first < m; first += 16) {
      const std::size_t k = std::min<std::size_t>(16, m - first);
      for (std::size_t j = 0; j < k; ++j)
        packet.set(static_cast<int>(j), origin_f, (world_r * dir[first + j]).cast<float>(), near, far);
      w.scene->intersect_packet_records(packet, k, {hits.data() + first, k});
    }
    std::array<Candidate, 33> cand;
    for (std::size_t c = r.begin(); c < r.end(); ++c) {
      const std::size_t base = (c - r.begin()) * n;
      int count = 0;
      for (int j = 0; j < n; ++j) {
        const HitRecord& h = hits[base + j];
        if (!h.hit() || h.t < near || h.t > far) continue;
        const double cos_inc = std::abs(h.normal.cast<double>().dot(world_r * dir[base + j]));
        if (cos_inc < cos_max) continue;  // too oblique: the echo is too weak
        cand[static_cast<std::size_t>(count++)] = {j, static_cast<double>(h.t), cos_inc};
      }
      if (count == 0) continue;
      const Candidate* f = &cand[0];
      for (int i = 1; i < count; ++i)
        if (cand[static_cast<std::size_t>(i)].t < f->t) f = &cand[static_cast<std::size_t>(i)];
      const Eigen::Vector3d pf = origin + f->t * (world_r * dir[base + f->ray]);
      const Eigen::Vector3d nf = hits[base + f->ray].normal.cast<double>();
      const Candidate* last = f;
      for (int i = 0; i < count; ++i) {
        const Candidate& q = cand[static_cast<std::size_t>(i)];
        const Eigen::Vector3d pq = origin + q.t * (world_r * dir[base + q.ray]);
        if (std::abs(nf.dot(pq - pf)) > o.echo_separation_m && q.t > last->t) last = &q;
      }
      const bool dropped = sim::uniform01(sim::hash_key(seed, sim::Stream::lidar_dropout, c)) < o.dropout;
      auto fill = [&](const Candidate& q, int which, LidarEcho& e) {
        const HitRecord& h = hits[base + q.ray];
        const Eigen::Vector3d& d = dir[base + q.ray];
        e.range_m = static_cast<float>(q.t);
        e.cos_incidence = static_cast<float>(q.cos_incidence);
        e.direction = d.cast<float>();
        e.object_id = h.object_id;
        e.mesh = h.mesh;
        e.intensity = static_cast<float>(std::clamp(reflectance(w, h, origin + q.t * (world_r * d)) * q.cos_incidence, 0.0, 1.0));
        if (dropped) return;
        const double noisy = q.t + o.sigma_at(q.t, q.cos_incidence) *
                                       sim::standard_normal(sim::hash_key(seed, sim::Stream::lidar_noise, c, which));
        if (noisy > 0 && noisy <= o.max_range_m) e.measured_m = static_cast<float>(noisy);
      };
      fill(*f, 0, out.first[c]);
      if (last == f)
        out.last[c] = out.first[c];
      else
        fill(*last, 1, out.last[c]);
    }
  });
  for (std::size_t c = 0; c < cells; ++c)
    if (out.first[c].has_return() && sim::uniform01(sim::hash_key(seed, sim::Stream::lidar_dropout, c)) < o.dropout)
      ++out.dropped;
  return out;
}

PointCloud lidar_cloud(const LidarRender& render, LidarReturn which, bool truth, std::vector<int>* object_ids) {
  PointCloud cloud;
  if (object_ids) object_ids->clear();
  const SpinningLidar& l = render.lidar;
  // Columns turn clockwise (azimuth falling with the column): increasing azimuth is
  // the columns backwards.
  for (int row = 0; row < l.rows(); ++row)
    for (int k = 0; k < l.cols(); ++k) {
      const int col = l.clockwise ? l.cols() - 1 - k : k;
      const LidarEcho& e = render.echo(which, row, col);
      if (truth ? !e.has_return() : !e.measured()) continue;
      cloud.points.push_back(truth ? e.truth_point() : e.measured_point());
      cloud.intensity.push_back(e.intensity);
      cloud.ring.push_back(row);
      if (object_ids) object_ids->push_back(e.object_id);
    }
  return cloud;
}

}  // namespace mv
