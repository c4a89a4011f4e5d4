// sim/random.h
// Counter-based randomness: every random number is a pure function of
// (seed, stream, index, sample), so results do not depend on thread scheduling or
// on the order pixels are visited, and the same seed gives byte-identical frames.
// The mixing function is SplitMix64's finaliser; uniform and Gaussian variates are
// computed here (not by <random>'s distributions, whose output differs between
// standard libraries).
#pragma once

#include <cmath>
#include <cstdint>

namespace mv::sim {

// What a random number is for; keeps the streams of different uses independent.
enum class Stream : std::uint64_t {
  terrain_height = 1,
  terrain_type,
  terrain_texture,
  clutter,
  color_noise,
  color_jitter,
  thermal_noise,
  thermal_jitter,
  range_noise,
  range_dropout,
  dataset,
  lidar_noise,
  lidar_dropout,
  kitti_dataset,
};

inline std::uint64_t mix64(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

inline std::uint64_t hash_key(std::uint64_t seed, Stream stream, std::uint64_t index, std::uint64_t sample = 0) {
  return mix64(mix64(mix64(mix64(seed) ^ static_cast<std::uint64_t>(stream)) ^ index) ^ sample);
}

// Uniform in [0, 1) from the top 53 bits of a key.
inline double uniform01(std::uint64_t key) { return static_cast<double>(key >> 11) * 0x1.0p-53; }

// A standard normal variate (Box-Muller on two uniforms derived from `key`).
inline double standard_normal(std::uint64_t key) {
  const double u1 = 1.0 - uniform01(mix64(key ^ 0x5bd1e995ULL));  // (0, 1]: log is finite
  const double u2 = uniform01(mix64(key + 0x632be59bd9b4e019ULL));
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(6.283185307179586 * u2);
}

// A sequential generator for world building (clutter placement): draw n of a
// (seed, stream) pair is hash_key(seed, stream, n).
class CounterRng {
 public:
  CounterRng(std::uint64_t seed, Stream stream, std::uint64_t index = 0) : seed_(seed), stream_(stream), index_(index) {}
  double uniform() { return uniform01(hash_key(seed_, stream_, index_, counter_++)); }
  double uniform(double lo, double hi) { return lo + (hi - lo) * uniform(); }
  double normal() { return standard_normal(hash_key(seed_, stream_, index_, counter_++)); }

 private:
  std::uint64_t seed_;
  Stream stream_;
  std::uint64_t index_;
  std::uint64_t counter_ = 0;
};

// An approximately standard normal variate from ONE hash: the sum of four 16-bit
// uniforms (Irwin-Hall), rescaled to unit variance; tails end at +-3.46. Cheap enough
// for per-pixel image noise where Box-Muller's log/sqrt/cos would dominate.
inline double fast_normal(std::uint64_t key) {
  const std::uint64_t h = mix64(key);
  // The sum (< 2^18) goes through a signed integer: the same value, but a single
  // instruction to convert where unsigned 64-bit to double needs a branchy sequence.
  const auto bits = static_cast<std::int64_t>((h & 0xffff) + ((h >> 16) & 0xffff) + ((h >> 32) & 0xffff) + (h >> 48));
  const double sum = static_cast<double>(bits) / 65536.0;
  return (sum - 2.0) * 1.7320508075688772;  // variance of the sum is 4/12
}

// Smooth 2-D value noise in [-1, 1] with unit lattice spacing: random values at
// integer lattice points, blended with the quintic fade so slopes are continuous.
// `base` = hash_key(seed, stream, n) names the field; precompute it in hot loops.
inline double value_noise_keyed(std::uint64_t base, double x, double y) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  auto lattice = [&](std::int64_t i, std::int64_t j) {
    const std::uint64_t h = mix64(base ^ (static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ULL) ^
                                  (static_cast<std::uint64_t>(j) * 0xC2B2AE3D27D4EB4FULL));
    return 2.0 * uniform01(h) - 1.0;
  };
  auto fade = [](double t) { return t * t * t * (t * (t * 6 - 15) + 10); };
  const double tx = fade(x - fx), ty = fade(y - fy);
  const double a = lattice(ix, iy), b = lattice(ix + 1, iy), c = lattice(ix, iy + 1), d = lattice(ix + 1, iy + 1);
  return (a + (b - a) * tx) * (1 - ty) + (c + (d - c) * tx) * ty;
}

// value_noise_keyed(base, x, y) with the lattice values of the last cell looked up
// kept in `cell` (one per caller and field): the same arithmetic, so the same value,
// but the four hashes are skipped while successive points stay in one lattice cell.
struct NoiseCell {
  std::int64_t ix = 0, iy = 0;
  bool valid = false;
  double a = 0, b = 0, c = 0, d = 0;  // lattice values at (ix, iy), (ix+1, iy), (ix, iy+1), (ix+1, iy+1)
};
inline double value_noise_keyed(std::uint64_t base, double x, double y, NoiseCell& cell) {
  const double fx = std::floor(x), fy = std::floor(y);
  const auto ix = static_cast<std::int64_t>(fx), iy = static_cast<std::int64_t>(fy);
  if (!cell.valid || cell.ix != ix || cell.iy != iy) {
    auto lattice = [&](std::int64_t i, std::int64_t j) {
      const std::uint64_t h = mix64(base ^ (static_cast<std::uint64_t>(i) * 0x9E3779B97F4A7C15ULL) ^
                                    (static_cast<std::uint64_t>(j) * 0xC2B2AE3D27D4EB4FULL));
      return 2.0 * uniform01(h) - 1.0;
    };
    cell = {ix, iy, true, lattice(ix, iy), lattice(ix + 1, iy), lattice(ix, iy + 1), lattice(ix + 1, iy + 1)};
  }
  auto fade = [](double t) { return t * t * t * (t * (t * 6 - 15) + 10); };
  const double tx = fade(x - fx), ty = fade(y - fy);
  return (cell.a + (cell.b - cell.a) * tx) * (1 - ty) + (cell.c + (cell.d - cell.c) * tx) * ty;
}

inline double value_noise(std::uint64_t seed, Stream stream, double x, double y) {
  return value_noise_keyed(hash_key(seed, stream, 0), x, y);
}

}  // namespace mv::sim
