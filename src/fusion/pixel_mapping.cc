#include "fusion/pixel_mapping.h"

#include <algorithm>
#include <cmath>

namespace mv {
namespace {

// True for the constrained rig's sensor-to-sensor transforms (eq 5-6): a pure XY translation.
bool is_xy_translation(const Rigid3& t) {
  return t.rotation.isApprox(Eigen::Quaterniond::Identity(), 1e-15) && std::abs(t.translation.z()) < 1e-12;
}

// Eq 19, one coordinate: s_b (x_a - t_a) / s_a + t_b + s_b T / Z. Shared by every path
// so the constant-depth and per-pixel maps agree to the bit.
double eq19(double x_a, double s_a, double t_a, double s_b, double t_b, double shift, double z) {
  return s_b * (x_a - t_a) / s_a + t_b + s_b * shift / z;
}

std::int32_t nearest_index(const Pinhole& b, const Eigen::Vector2d& p) {
  const long u = std::lround(p.x()), v = std::lround(p.y());
  if (u < 0 || v < 0 || u >= b.width || v >= b.height) return -1;
  return static_cast<std::int32_t>(v * b.width + u);
}

PixelMap empty_map(const Pinhole& a, const Pinhole& b) {
  PixelMap m;
  m.width = a.width;
  m.height = a.height;
  m.target_width = b.width;
  m.target_height = b.height;
  m.target_index.assign(static_cast<std::size_t>(a.width) * a.height, -1);
  return m;
}

}  // namespace

std::vector<std::int32_t> PixelMap::indices() const {
  if (!separable) return target_index;
  std::vector<std::int32_t> all(static_cast<std::size_t>(width) * height);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) all[static_cast<std::size_t>(v) * width + u] = at(u, v);
  return all;
}

std::size_t PixelMap::outside_count() const {
  const std::vector<std::int32_t> all = indices();
  return static_cast<std::size_t>(std::count(all.begin(), all.end(), -1));
}

std::optional<Eigen::Vector2d> map_pixel(const Pinhole& a, const Pinhole& b, const Rigid3& b_from_a,
                                         const Eigen::Vector2d& pixel_in_a, double z) {
  if (!(z > 0)) return std::nullopt;
  if (is_xy_translation(b_from_a)) {
    const Eigen::Vector3d& t = b_from_a.translation;
    return Eigen::Vector2d(eq19(pixel_in_a.x(), a.su, a.tu, b.su, b.tu, t.x(), z),
                           eq19(pixel_in_a.y(), a.sv, a.tv, b.sv, b.tv, t.y(), z));
  }
  const Eigen::Vector3d p_in_a(z * (pixel_in_a.x() - a.tu) / a.su, z * (pixel_in_a.y() - a.tv) / a.sv, z);  // eq 17
  const Eigen::Vector3d p_in_b = b_from_a * p_in_a;                                                          // eq 18
  if (!(p_in_b.z() > 1e-9)) return std::nullopt;
  return Eigen::Vector2d(b.su * p_in_b.x() / p_in_b.z() + b.tu, b.sv * p_in_b.y() / p_in_b.z() + b.tv);
}

PixelMap constant_depth_map(const Pinhole& a, const Pinhole& b, const Rigid3& b_from_a, double depth_m) {
  if (depth_m > 0 && is_xy_translation(b_from_a)) {
    // Eq 19 separates: one column lookup and one row lookup.
    PixelMap m;
    m.width = a.width;
    m.height = a.height;
    m.target_width = b.width;
    m.target_height = b.height;
    m.separable = true;
    m.column.assign(a.width, -1);
    m.row_offset.assign(a.height, -1);
    const Eigen::Vector3d& t = b_from_a.translation;
    for (int u = 0; u < a.width; ++u) {
      const long col = std::lround(eq19(u, a.su, a.tu, b.su, b.tu, t.x(), depth_m));
      if (col >= 0 && col < b.width) m.column[u] = static_cast<std::int32_t>(col);
    }
    for (int v = 0; v < a.height; ++v) {
      const long row = std::lround(eq19(v, a.sv, a.tv, b.sv, b.tv, t.y(), depth_m));
      if (row >= 0 && row < b.height) m.row_offset[v] = static_cast<std::int32_t>(row * b.width);
    }
    return m;
  }
  PixelMap m = empty_map(a, b);
  if (!(depth_m > 0)) return m;
  for (int v = 0; v < a.height; ++v)
    for (int u = 0; u < a.width; ++u)
      if (auto p = map_pixel(a, b, b_from_a, {u, v}, depth_m))
        m.target_index[static_cast<std::size_t>(v) * a.width + u] = nearest_index(b, *p);
  return m;
}

PixelMap per_pixel_depth_map(const Pinhole& a, const Pinhole& b, const Rigid3& b_from_a,
                             const std::vector<float>& depth_in_a, double fallback_depth_m) {
  PixelMap m = empty_map(a, b);
  const bool have_depth = depth_in_a.size() == m.target_index.size();
  for (int v = 0; v < a.height; ++v)
    for (int u = 0; u < a.width; ++u) {
      const std::size_t i = static_cast<std::size_t>(v) * a.width + u;
      double z = have_depth ? depth_in_a[i] : std::nan("");
      if (!(z > 0)) z = fallback_depth_m;
      if (auto p = map_pixel(a, b, b_from_a, {u, v}, z)) m.target_index[i] = nearest_index(b, *p);
    }
  return m;
}

}  // namespace mv
