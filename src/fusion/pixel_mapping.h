// fusion/pixel_mapping.h
// Pixel-to-pixel mappings between two sensors of the rig (paper §7.1.1, eq 17-19).
//
// A pixel (u_a, v_a) of sensor A seen at depth Z (metres along A's optical axis)
// is the point P_A = Z ((u_a - tu_a)/su_a, (v_a - tv_a)/sv_a, 1) (eq 17); in sensor B
// it is P_B = b_from_a * P_A (eq 18: in the constrained rig b_from_a is the pure
// translation (Tx, Ty, 0)), which projects to
//   u_b = su_b (u_a - tu_a)/su_a + tu_b + su_b Tx / Z                      (eq 19)
//   v_b = sv_b (v_a - tv_a)/sv_a + tv_b + sv_b Ty / Z.
// For a general b_from_a (full rig mode) the same back-project / re-project is done
// with the whole rigid transform. Distortion of either sensor is ignored, as in the
// paper (both are ideal pinholes here).
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

#include "geometry/pinhole.h"
#include "geometry/rigid3.h"

namespace mv {

// Eq 19 for one pixel at depth z > 0 (metres). Empty when the point is behind B.
std::optional<Eigen::Vector2d> map_pixel(const Pinhole& a, const Pinhole& b, const Rigid3& b_from_a,
                                         const Eigen::Vector2d& pixel_in_a, double z);

// For every pixel of A (row-major, a.width x a.height), the index v_b * b.width + u_b
// of the nearest pixel of B, or -1 where the mapped point falls outside B (or
// behind it) — the "nearest pixel" of §7.1.2.
// Two representations: a general map stores target_index per pixel; a separable map
// (constant depth with a pure-translation rig, where u_b depends on u_a alone and v_b
// on v_a alone) stores one row offset per row and one column per column, so building
// and applying it touch no per-pixel table.
struct PixelMap {
  int width = 0, height = 0;                // A's size
  int target_width = 0, target_height = 0;  // B's size
  std::vector<std::int32_t> target_index;   // general: per pixel of A
  bool separable = false;
  std::vector<std::int32_t> row_offset;     // separable: v_b * target_width per row of A, or -1
  std::vector<std::int32_t> column;         // separable: u_b per column of A, or -1

  // The target index of pixel (u, v) of A, or -1.
  std::int32_t at(int u, int v) const {
    if (!separable) return target_index[static_cast<std::size_t>(v) * width + u];
    return row_offset[v] < 0 || column[u] < 0 ? -1 : row_offset[v] + column[u];
  }
  // Every pixel's target index, row-major (the general representation).
  std::vector<std::int32_t> indices() const;
  std::size_t outside_count() const;
};

// Every pixel at the same depth D (metres), the paper's simplifying assumption.
// With a pure-translation b_from_a the mapping is separable (u_b depends on u_a
// only, v_b on v_a only), so it is built from one lookup per column and per row.
PixelMap constant_depth_map(const Pinhole& a, const Pinhole& b, const Rigid3& b_from_a, double depth_m);

// Per-pixel depth: depth_in_a holds Z (metres along A's axis) for every pixel of A,
// row-major; NaN (or <= 0) where unknown, which falls back to `fallback_depth_m`.
PixelMap per_pixel_depth_map(const Pinhole& a, const Pinhole& b, const Rigid3& b_from_a,
                             const std::vector<float>& depth_in_a, double fallback_depth_m);

}  // namespace mv
