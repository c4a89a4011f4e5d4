#include "sim/terrain.h"

#include <algorithm>
#include <cmath>

#include "sim/random.h"

namespace mv {

const char* to_string(TerrainType t) {
  switch (t) {
    case TerrainType::grass: return "grass";
    case TerrainType::dirt: return "dirt";
    case TerrainType::gravel: return "gravel";
  }
  return "?";
}

namespace {

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// Rolling ground: long wavelengths dominate so the ground between a sensor 2-3 m up
// and a vehicle 80-150 m away rarely rises into the line of sight.
double base_height(std::uint64_t seed, double relief, double x, double z) {
  struct Octave { double wavelength, amplitude; };
  static constexpr Octave kOctaves[] = {{320, 0.55}, {130, 0.25}, {45, 0.12}, {12, 0.04}};
  double h = 0;
  for (std::size_t k = 0; k < std::size(kOctaves); ++k)
    h += kOctaves[k].amplitude *
         sim::value_noise(seed + 7919 * k, sim::Stream::terrain_height, x / kOctaves[k].wavelength, z / kOctaves[k].wavelength);
  return relief * h;
}

}  // namespace

Terrain::Terrain(std::uint64_t seed, const TerrainOptions& options, const std::vector<FlatPatch>& patches)
    : options_(options),
      texture_key_fine_(sim::hash_key(seed, sim::Stream::terrain_texture, 1)),
      texture_key_coarse_(sim::hash_key(seed, sim::Stream::terrain_texture, 2)) {
  n_ = static_cast<int>(std::ceil(2 * options.half_size_m / options.spacing_m)) + 1;
  options_.half_size_m = 0.5 * (n_ - 1) * options.spacing_m;  // snap so the grid ends on the edge
  heights_.resize(static_cast<std::size_t>(n_) * n_);
  type_field_.resize(heights_.size());
  coarse_texture_.resize(heights_.size());
  std::vector<double> patch_height;
  for (const auto& p : patches) patch_height.push_back(base_height(seed, options.relief_m, p.centre_xz.x(), p.centre_xz.y()));
  const double shift = patches.empty() ? 0.0 : patch_height[0];
  for (int j = 0; j < n_; ++j)
    for (int i = 0; i < n_; ++i) {
      const double x = -options_.half_size_m + i * options.spacing_m;
      const double z = -options_.half_size_m + j * options.spacing_m;
      double h = base_height(seed, options.relief_m, x, z);
      for (std::size_t p = 0; p < patches.size(); ++p) {
        const double r = (Eigen::Vector2d(x, z) - patches[p].centre_xz).norm();
        const double w = 1 - smoothstep(patches[p].radius_m, patches[p].radius_m + patches[p].blend_m, r);
        h += w * (patch_height[p] - h);
      }
      const std::size_t idx = static_cast<std::size_t>(j) * n_ + i;
      heights_[idx] = static_cast<float>(h - shift);
      // Type field: large patches of dirt and gravel in grass.
      type_field_[idx] = static_cast<float>(sim::value_noise(seed, sim::Stream::terrain_type, x / 55, z / 55) +
                                            0.45 * sim::value_noise(seed + 1, sim::Stream::terrain_type, x / 17, z / 17));
      coarse_texture_[idx] = static_cast<float>(0.08 * sim::value_noise_keyed(texture_key_coarse_, x / 3.0, z / 3.0));
    }
  normals_.resize(heights_.size());
  for (int j = 0; j < n_; ++j)
    for (int i = 0; i < n_; ++i) {
      const int i0 = std::max(i - 1, 0), i1 = std::min(i + 1, n_ - 1);
      const int j0 = std::max(j - 1, 0), j1 = std::min(j + 1, n_ - 1);
      const double dhdx = (grid_height(i1, j) - grid_height(i0, j)) / ((i1 - i0) * options.spacing_m);
      const double dhdz = (grid_height(i, j1) - grid_height(i, j0)) / ((j1 - j0) * options.spacing_m);
      normals_[static_cast<std::size_t>(j) * n_ + i] = Eigen::Vector3f(-dhdx, 1, -dhdz).normalized();
    }
}

bool Terrain::contains(double x, double z) const {
  return std::abs(x) <= options_.half_size_m && std::abs(z) <= options_.half_size_m;
}

[[gnu::always_inline]] inline void Terrain::locate(double x, double z, int& i, int& j, double& fx, double& fz) const {
  const double gx = std::clamp((x + options_.half_size_m) / options_.spacing_m, 0.0, n_ - 1.0);
  const double gz = std::clamp((z + options_.half_size_m) / options_.spacing_m, 0.0, n_ - 1.0);
  i = std::min(static_cast<int>(gx), n_ - 2);
  j = std::min(static_cast<int>(gz), n_ - 2);
  fx = gx - i;
  fz = gz - j;
}

double Terrain::height(double x, double z) const {
  int i, j;
  double fx, fz;
  locate(x, z, i, j, fx, fz);
  const double h00 = grid_height(i, j), h10 = grid_height(i + 1, j), h01 = grid_height(i, j + 1),
               h11 = grid_height(i + 1, j + 1);
  // The two triangles of mesh(): (00, 11, 10) where fx >= fz, (00, 01, 11) otherwise.
  if (fx >= fz) return h00 + fx * (h10 - h00) + fz * (h11 - h10);
  return h00 + fz * (h01 - h00) + fx * (h11 - h01);
}

Eigen::Vector3d Terrain::normal(double x, double z) const {
  int i, j;
  double fx, fz;
  locate(x, z, i, j, fx, fz);
  auto n = [&](int a, int b) { return normals_[static_cast<std::size_t>(b) * n_ + a].cast<double>(); };
  const Eigen::Vector3d v = (1 - fz) * ((1 - fx) * n(i, j) + fx * n(i + 1, j)) + fz * ((1 - fx) * n(i, j + 1) + fx * n(i + 1, j + 1));
  return v.normalized();
}

namespace {
TerrainType type_of(double f) {
  if (f > 0.62) return TerrainType::gravel;
  if (f > 0.28) return TerrainType::dirt;
  return TerrainType::grass;
}
}  // namespace

TerrainType Terrain::type(double x, double z) const { return at(x, z).type; }

double Terrain::texture(double x, double z) const { return at(x, z).texture; }

Terrain::Point Terrain::at(double x, double z) const {
  int i, j;
  double fx, fz;
  locate(x, z, i, j, fx, fz);
  const std::size_t a = static_cast<std::size_t>(j) * n_ + i, b = a + 1, c = a + n_, d = c + 1;
  const double w00 = (1 - fx) * (1 - fz), w10 = fx * (1 - fz), w01 = (1 - fx) * fz, w11 = fx * fz;
  auto blend = [&](const std::vector<float>& f) {
    return w00 * f[a] + w10 * f[b] + w01 * f[c] + w11 * f[d];
  };
  Point p;
  p.normal = (w00 * normals_[a] + w10 * normals_[b] + w01 * normals_[c] + w11 * normals_[d]).cast<double>().normalized();
  p.type = type_of(blend(type_field_));
  p.texture = 1.0 + 0.17 * sim::value_noise_keyed(texture_key_fine_, x / 0.6, z / 0.6) + blend(coarse_texture_);
  return p;
}

Terrain::Point Terrain::shading_point(double x, double z) const {
  ShadingCache cache;
  return shading_point(x, z, cache);
}

Terrain::Point Terrain::shading_point(double x, double z, ShadingCache& cache) const {
  // normal()'s, type()'s and texture()'s arithmetic with the divisions turned into
  // multiplications (equal up to rounding): this runs once per terrain ray hit.
  const double inv_spacing = 1.0 / options_.spacing_m;
  const double gx = std::clamp((x + options_.half_size_m) * inv_spacing, 0.0, n_ - 1.0);
  const double gz = std::clamp((z + options_.half_size_m) * inv_spacing, 0.0, n_ - 1.0);
  const int i = std::min(static_cast<int>(gx), n_ - 2), j = std::min(static_cast<int>(gz), n_ - 2);
  const double fx = gx - i, fz = gz - j;
  const std::size_t a = static_cast<std::size_t>(j) * n_ + i, b = a + 1, c = a + n_, d = c + 1;
  Point p;
  const Eigen::Vector3d v = (1 - fz) * ((1 - fx) * normals_[a].cast<double>() + fx * normals_[b].cast<double>()) +
                            fz * ((1 - fx) * normals_[c].cast<double>() + fx * normals_[d].cast<double>());
  p.normal = v * (1.0 / std::sqrt(v.squaredNorm()));
  const double w00 = (1 - fx) * (1 - fz), w10 = fx * (1 - fz), w01 = (1 - fx) * fz, w11 = fx * fz;
  auto blend = [&](const std::vector<float>& f) {
    return w00 * f[a] + w10 * f[b] + w01 * f[c] + w11 * f[d];
  };
  p.type = type_of(blend(type_field_));
  constexpr double kInvFine = 1 / 0.6;
  p.texture = 1.0 + 0.17 * sim::value_noise_keyed(texture_key_fine_, x * kInvFine, z * kInvFine, cache.fine) +
              blend(coarse_texture_);
  return p;
}

TriangleMesh Terrain::mesh(const Rigid3& f_from_site) const {
  TriangleMesh m;
  m.object_id = 0;
  m.vertices.resize(heights_.size());
  for (int j = 0; j < n_; ++j)
    for (int i = 0; i < n_; ++i) {
      const Eigen::Vector3d p(-options_.half_size_m + i * options_.spacing_m, grid_height(i, j),
                              -options_.half_size_m + j * options_.spacing_m);
      m.vertices[static_cast<std::size_t>(j) * n_ + i] = (f_from_site * p).cast<float>();
    }
  m.triangles.reserve(2 * static_cast<std::size_t>(n_ - 1) * (n_ - 1));
  m.face_ids.reserve(m.triangles.capacity());
  for (int j = 0; j + 1 < n_; ++j)
    for (int i = 0; i + 1 < n_; ++i) {
      const int a = j * n_ + i, b = a + 1, c = a + n_, d = c + 1;  // (i,j), (i+1,j), (i,j+1), (i+1,j+1)
      // Counter-clockwise seen from above (+y): x east, z south, so (a, d, b) and (a, c, d).
      m.triangles.push_back({a, d, b});
      m.triangles.push_back({a, c, d});
      m.face_ids.push_back(j * (n_ - 1) + i);
      m.face_ids.push_back(j * (n_ - 1) + i);
    }
  return m;
}

}  // namespace mv
