#include "sim/render.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <atomic>
#include <cstring>
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <opencv2/imgproc.hpp>

#include "geometry/fort_carson.h"
#include "raycast/pinhole_rays.h"
#include "sim/clutter.h"
#include "sim/random.h"

namespace mv {

RangeUnits ladar_units() { return RangeUnits{}; }  // raw_counts, 1074 ft, 4095 (Fort Carson)

RangeUnits truth_range_units() {
  RangeUnits u;
  u.max_raw = 65535;
  return u;
}

namespace {

double smoothstep(double e0, double e1, double x) {
  const double t = std::clamp((x - e0) / (e1 - e0), 0.0, 1.0);
  return t * t * (3 - 2 * t);
}

// A running vehicle's hull sits above the air temperature from engine heat conducted
// through it: this is what makes operating vehicles stand out in real FLIR even on
// their shaded sides.
// 7 K: with 4 K a vehicle in a morning frame was barely brighter than the ground under
// the auto gain (about 20 grey levels), unlike a running vehicle in real FLIR.
constexpr double kOperatingHullWarmthK = 7.0;
// Temperature rise of a surface facing the full sun, per unit solar absorptivity.
constexpr double kVehicleSolarGainK = 20.0;
// Offset of shadow-ray origins along the surface normal: well above float rounding
// at a few hundred metres (~3e-5 m) and well below any feature size.
constexpr double kShadowOffsetM = 0.02;

// Light at the frame's time of day, shared by both optical simulators.
struct Lighting {
  double sin_elevation = 0;
  double sun = 0;       // direct irradiance on a surface facing the sun (0 at night); thermal load is sun / kSunNoon
  double daylight = 0;  // 0 night .. 1 day
  Eigen::Vector3d sun_colour = Eigen::Vector3d::Ones();
  double ambient = 0;
  double exposure = 1;
};
constexpr double kSunFull = 2.2;

Lighting lighting(const SimWorld& w) {
  Lighting l;
  l.sin_elevation = w.sun.direction_in_site.y();
  l.daylight = smoothstep(-0.10, 0.10, l.sin_elevation);
  l.sun = w.sun.is_up() ? kSunFull * smoothstep(0.0, 0.12, l.sin_elevation) : 0.0;
  const double warm = smoothstep(0.05, 0.4, l.sin_elevation);
  l.sun_colour = (1 - warm) * Eigen::Vector3d(1.0, 0.72, 0.48) + warm * Eigen::Vector3d(1.0, 0.96, 0.90);
  l.ambient = 0.02 + 0.45 * l.daylight;
  // Automatic exposure: level ground of albedo 0.2 at 0.11 linear (about 94 in sRGB).
  l.exposure = 0.55 / (l.sun * std::max(l.sin_elevation, 0.0) + l.ambient);
  return l;
}

// One traced sample: the closest hit (compact), a shading normal facing the viewer,
// whether the sun reaches it, and for terrain hits the surface type and texture.
struct Sample {
  HitRecord hit;                                      // hit.hit() false: the ray missed
  Eigen::Vector3d normal = Eigen::Vector3d::UnitY();  // world frame
  bool lit = false;
  TerrainType terrain_type = TerrainType::grass;      // terrain hits only
  double terrain_texture = 1;                         // terrain hits only
};

// Up to 16 rays from one sensor centre: unit directions in double (for shading) and
// the same rays in float as Embree takes them.
struct PixelRays {
  RayPacket16 packet;
  std::array<Eigen::Vector3d, 16> dir;  // unit, world frame
  std::size_t n = 0;
  void add(const Eigen::Vector3f& origin, const Eigen::Vector3d& unit_dir) {
    dir[n] = unit_dir;
    packet.set(static_cast<int>(n++), origin, unit_dir.cast<float>());
  }
};

// Traces a packet of rays from `origin` (world, metres) in the calling thread: closest
// hits, shading normals (terrain: the smooth field normal; everything else: the
// faceted geometric normal), then one shadow packet toward the sun for the samples
// facing it. Adds the rays cast to `count`. Working a packet at a time keeps every
// intermediate in cache; terrain hits are looked up in the grid once (normal, type
// and texture together).
void trace_packet(const SimWorld& w, const Rigid3& world_from_site, const Eigen::Vector3d& origin, const PixelRays& rays,
                  Sample* out, std::size_t& count) {
  const std::size_t n = rays.n;
  std::array<HitRecord, 16> hits;
  w.scene->intersect_packet_records(rays.packet, n, hits);
  count += n;
  RayPacket16 shadow;
  std::array<std::size_t, 16> which;
  std::size_t m = 0;
  const bool sun_up = w.sun.is_up();
  const Eigen::Vector3f sun = w.sun_in_world.normalized().cast<float>();
  Terrain::ShadingCache terrain_cache;
  for (std::size_t i = 0; i < n; ++i) {
    Sample& s = out[i];
    s.hit = hits[i];
    s.lit = false;
    if (!s.hit.hit()) continue;
    const Eigen::Vector3d& d = rays.dir[i];
    const Eigen::Vector3d point = origin + static_cast<double>(s.hit.t) * d;
    Eigen::Vector3d geometric = s.hit.normal.cast<double>();
    if (geometric.dot(d) > 0) geometric = -geometric;
    s.normal = geometric;
    if (s.hit.mesh == kTerrainMesh) {
      const Eigen::Vector3d p = w.site_from_world * point;
      const Terrain::Point tp = w.terrain->shading_point(p.x(), p.z(), terrain_cache);
      const Eigen::Vector3d smooth = world_from_site.rotate(tp.normal);
      if (smooth.dot(d) < 0) s.normal = smooth;
      s.terrain_type = tp.type;
      s.terrain_texture = tp.texture;
    }
    if (!sun_up || s.normal.dot(w.sun_in_world) <= 0) continue;
    shadow.set(static_cast<int>(m), (point + kShadowOffsetM * geometric).cast<float>(), sun);
    which[m++] = i;
  }
  if (m == 0) return;
  std::array<std::uint8_t, 16> blocked;
  w.scene->occluded_packet(shadow, m, blocked);
  count += m;
  for (std::size_t k = 0; k < m; ++k) out[which[k]].lit = blocked[k] == 0;
}

// Renders a pinhole sensor with adaptive antialiasing: every pixel centre first (in
// 8 x 8 tiles, each 4 packets of 4 x 4 pixels: compact packets traverse the BVH
// together), then `extra` jittered samples in each pixel whose centre sees another
// object (or sky vs not-sky) than one of its 4-neighbours; a pixel's value is the
// mean of its samples. shade(sample, unit ray direction in W) gives a sample's value.
template <class V, class Shade>
std::vector<V> render_pinhole(const SimWorld& w, std::size_t sensor, int extra, std::uint64_t seed, sim::Stream jitter,
                              const Shade& shade, cv::Mat& mask, std::size_t& count) {
  const Pinhole& k = w.rig.sensor(sensor).pinhole();
  const PinholeRays bundle(k, w.rig.sensor_from_world(sensor));
  const Eigen::Vector3d origin = bundle.origin_in_world();
  const Eigen::Vector3f origin_f = origin.cast<float>();
  const Rigid3 world_from_site = w.site_from_world.inverse();
  const std::size_t n = static_cast<std::size_t>(k.width) * k.height;
  std::vector<V> value(n);
  std::vector<int> key(n);
  mask = cv::Mat(k.height, k.width, CV_8UC1);
  constexpr int kTile = 8, kBlock = 4;
  const int tiles_x = (k.width + kTile - 1) / kTile, tiles_y = (k.height + kTile - 1) / kTile;
  std::atomic<std::size_t> total{0};
  tbb::parallel_for(tbb::blocked_range<int>(0, tiles_x * tiles_y), [&](const tbb::blocked_range<int>& range) {
    std::size_t local = 0;
    PixelRays rays;
    std::array<std::size_t, 16> index;
    std::array<Sample, 16> samples;
    for (int t = range.begin(); t < range.end(); ++t) {
      const int u0 = (t % tiles_x) * kTile, v0 = (t / tiles_x) * kTile;
      for (int b = 0; b < (kTile / kBlock) * (kTile / kBlock); ++b) {
        const int bu = u0 + (b % (kTile / kBlock)) * kBlock, bv = v0 + (b / (kTile / kBlock)) * kBlock;
        rays.n = 0;
        for (int dv = 0; dv < kBlock; ++dv)
          for (int du = 0; du < kBlock; ++du) {
            const int u = bu + du, v = bv + dv;
            if (u >= k.width || v >= k.height) continue;
            index[rays.n] = static_cast<std::size_t>(v) * k.width + u;
            rays.add(origin_f, bundle.unit_direction(u, v));
          }
        if (rays.n == 0) continue;
        trace_packet(w, world_from_site, origin, rays, samples.data(), local);
        for (std::size_t j = 0; j < rays.n; ++j) {
          const std::size_t i = index[j];
          value[i] = shade(samples[j], rays.dir[j]);
          const int id = samples[j].hit.hit() ? samples[j].hit.object_id : -1;
          key[i] = id;
          mask.data[i] = static_cast<std::uint8_t>(std::clamp(id, 0, 255));
        }
      }
    }
    total += local;
  });
  if (extra > 0) {
    // Edge flags row by row in parallel, then gathered in row-major order.
    std::vector<std::uint8_t> is_edge(n);
    tbb::parallel_for(0, k.height, [&](int v) {
      for (int u = 0; u < k.width; ++u) {
        const std::size_t i = static_cast<std::size_t>(v) * k.width + u;
        is_edge[i] = (u > 0 && key[i - 1] != key[i]) || (u + 1 < k.width && key[i + 1] != key[i]) ||
                     (v > 0 && key[i - k.width] != key[i]) || (v + 1 < k.height && key[i + k.width] != key[i]);
      }
    });
    std::vector<std::size_t> edges;
    for (std::size_t i = 0; i < n; ++i)
      if (is_edge[i]) edges.push_back(i);
    // Sub-sample j belongs to edge pixel j / extra; consecutive sub-samples (the same
    // or neighbouring pixels) share a packet.
    const std::size_t subs = edges.size() * static_cast<std::size_t>(extra);
    std::vector<V> sub_value(subs);
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, (subs + 15) / 16, 16), [&](const tbb::blocked_range<std::size_t>& r) {
      std::size_t local = 0;
      PixelRays rays;
      std::array<Sample, 16> samples;
      for (std::size_t p = r.begin(); p < r.end(); ++p) {
        const std::size_t first = 16 * p, m = std::min<std::size_t>(16, subs - first);
        rays.n = 0;
        for (std::size_t j = 0; j < m; ++j) {
          const std::size_t sub = first + j, i = edges[sub / extra];
          const std::uint64_t h = sim::hash_key(seed, jitter, i, sub % extra);
          const double du = sim::uniform01(h) - 0.5, dv = sim::uniform01(sim::mix64(h)) - 0.5;
          rays.add(origin_f, bundle.unit_direction(static_cast<double>(i % k.width) + du, static_cast<double>(i / k.width) + dv));
        }
        trace_packet(w, world_from_site, origin, rays, samples.data(), local);
        for (std::size_t j = 0; j < m; ++j) sub_value[first + j] = shade(samples[j], rays.dir[j]);
      }
      total += local;
    });
    tbb::parallel_for(std::size_t{0}, edges.size(), [&](std::size_t e) {
      V sum = value[edges[e]];
      for (int s = 0; s < extra; ++s) sum += sub_value[e * extra + s];
      value[edges[e]] = sum / static_cast<float>(extra + 1);
    });
  }
  count += total;
  return value;
}

Eigen::Vector3d clutter_albedo(int surface, int triangle) {
  // Per-facet variation so foliage and rocks are not flat blobs.
  const double jitter = 0.85 + 0.3 * sim::uniform01(sim::mix64(static_cast<std::uint64_t>(triangle) * 7 + 1));
  switch (static_cast<ClutterSurface>(surface)) {
    case ClutterSurface::foliage: return jitter * Eigen::Vector3d(0.045, 0.075, 0.035);
    case ClutterSurface::bark: return jitter * Eigen::Vector3d(0.11, 0.08, 0.055);
    case ClutterSurface::rock: return jitter * Eigen::Vector3d(0.30, 0.29, 0.27);
    case ClutterSurface::bush: return jitter * Eigen::Vector3d(0.09, 0.10, 0.05);
  }
  return {0.2, 0.2, 0.2};
}

Eigen::Vector3d terrain_albedo(TerrainType t) {
  switch (t) {
    case TerrainType::grass: return {0.20, 0.18, 0.095};  // dry November grass
    case TerrainType::dirt: return {0.27, 0.20, 0.14};
    case TerrainType::gravel: return {0.33, 0.32, 0.30};
  }
  return {0.2, 0.2, 0.2};
}

// sRGB transfer curve, tabulated: pow() per channel per pixel would cost more than
// all the ray casting of a frame.
class SrgbTable {
 public:
  SrgbTable() {
    for (int i = 0; i < kN; ++i) {
      const double c = static_cast<double>(i) / (kN - 1);
      table_[i] = static_cast<float>(255.0 * (c <= 0.0031308 ? 12.92 * c : 1.055 * std::pow(c, 1 / 2.4) - 0.055));
    }
  }
  float operator()(double linear) const {
    const double x = std::clamp(linear, 0.0, 1.0) * (kN - 1);
    const int i = std::min(static_cast<int>(x), kN - 2);
    const double f = x - i;
    return static_cast<float>((1 - f) * table_[i] + f * table_[i + 1]);
  }
  static constexpr int kN = 4096;
  const float* data() const { return table_.data(); }

 private:
  std::array<float, kN> table_;
};

// 8-bit sRGB with noise for `count` consecutive linear channel values (index q of the
// image's flat R, G, B sequence = first + k): SrgbTable's interpolation plus
// noise_dn x sim::fast_normal(noise_base ^ q * golden). Two versions of the same
// IEEE arithmetic (no fused multiply-adds), so the same bytes: scalar, and AVX2
// four channels at a time where the CPU has it (the scalar loop was an eighth of
// the colour image's CPU time).
inline std::uint8_t encode_srgb1(float linear, std::uint64_t q, const float* table, std::uint64_t noise_base,
                                 double noise_dn) {
  constexpr int kN = SrgbTable::kN;
  const double x = std::min(std::max(static_cast<double>(linear), 0.0), 1.0) * (kN - 1);
  const int i = std::min(static_cast<int>(x), kN - 2);
  const double f = x - i;
  const double srgb = static_cast<float>((1 - f) * table[i] + f * table[i + 1]);
  const double noise = noise_dn * sim::fast_normal(noise_base ^ q * 0x9E3779B97F4A7C15ULL);
  return static_cast<std::uint8_t>(std::min(std::max(srgb + noise + 0.5, 0.0), 255.0));
}

void encode_srgb_scalar(const float* linear, std::size_t first, std::size_t count, std::uint8_t* out, const float* table,
                        std::uint64_t noise_base, double noise_dn) {
  for (std::size_t k = 0; k < count; ++k) out[k] = encode_srgb1(linear[k], first + k, table, noise_base, noise_dn);
}

#if defined(__x86_64__) && defined(__GNUC__)
// 64-bit lane products modulo 2^64 from 32-bit multiplies (AVX2 has no vpmullq).
[[gnu::target("avx2")]] inline __m256i mul64(__m256i a, std::uint64_t c) {
  const __m256i lo = _mm256_set1_epi64x(static_cast<long long>(c & 0xffffffffu));
  const __m256i hi = _mm256_set1_epi64x(static_cast<long long>(c >> 32));
  const __m256i cross = _mm256_add_epi64(_mm256_mul_epu32(_mm256_srli_epi64(a, 32), lo), _mm256_mul_epu32(a, hi));
  return _mm256_add_epi64(_mm256_mul_epu32(a, lo), _mm256_slli_epi64(cross, 32));
}

[[gnu::target("avx2")]] inline __m256i mix64x4(__m256i x) {  // sim::mix64 per lane
  x = _mm256_add_epi64(x, _mm256_set1_epi64x(static_cast<long long>(0x9e3779b97f4a7c15ULL)));
  x = mul64(_mm256_xor_si256(x, _mm256_srli_epi64(x, 30)), 0xbf58476d1ce4e5b9ULL);
  x = mul64(_mm256_xor_si256(x, _mm256_srli_epi64(x, 27)), 0x94d049bb133111ebULL);
  return _mm256_xor_si256(x, _mm256_srli_epi64(x, 31));
}

[[gnu::target("avx2")]] void encode_srgb_avx2(const float* linear, std::size_t first, std::size_t count,
                                              std::uint8_t* out, const float* table, std::uint64_t noise_base,
                                              double noise_dn) {
  constexpr int kN = SrgbTable::kN;
  const __m256d zero = _mm256_setzero_pd(), one = _mm256_set1_pd(1.0), scale = _mm256_set1_pd(kN - 1);
  const __m256d top = _mm256_set1_pd(255.0), half = _mm256_set1_pd(0.5), two = _mm256_set1_pd(2.0);
  const __m256d unit = _mm256_set1_pd(1.0 / 65536.0),  // exact: a power of two
                sd = _mm256_set1_pd(1.7320508075688772), dn = _mm256_set1_pd(noise_dn);
  const __m128i last = _mm_set1_epi32(kN - 2);
  const __m256i field = _mm256_set1_epi64x(0xffff), base = _mm256_set1_epi64x(static_cast<long long>(noise_base));
  const __m256i lane = _mm256_set_epi64x(3, 2, 1, 0);
  std::size_t k = 0;
  for (; k + 4 <= count; k += 4) {
    const __m256d x = _mm256_mul_pd(_mm256_min_pd(_mm256_max_pd(_mm256_cvtps_pd(_mm_loadu_ps(linear + k)), zero), one), scale);
    const __m128i i = _mm_min_epi32(_mm256_cvttpd_epi32(x), last);
    const __m256d f = _mm256_sub_pd(x, _mm256_cvtepi32_pd(i));
    // table[i], table[i + 1] per lane as one 8-byte load each (a gather is slower).
    alignas(16) int at[4];
    _mm_store_si128(reinterpret_cast<__m128i*>(at), i);
    auto pair = [&](int lane_index) {
      // _mm_loadl_epi64 reads 8 bytes with no alignment requirement (the pair starts at
      // any float).
      return _mm_castsi128_ps(_mm_loadl_epi64(reinterpret_cast<const __m128i*>(table + at[lane_index])));
    };
    const __m128 p01 = _mm_unpacklo_ps(pair(0), pair(1)), p23 = _mm_unpacklo_ps(pair(2), pair(3));
    const __m256d t0 = _mm256_cvtps_pd(_mm_movelh_ps(p01, p23));
    const __m256d t1 = _mm256_cvtps_pd(_mm_movehl_ps(p23, p01));
    const __m256d interp = _mm256_add_pd(_mm256_mul_pd(_mm256_sub_pd(one, f), t0), _mm256_mul_pd(f, t1));
    const __m256d srgb = _mm256_cvtps_pd(_mm256_cvtpd_ps(interp));
    const __m256i q = _mm256_add_epi64(_mm256_set1_epi64x(static_cast<long long>(first + k)), lane);
    const __m256i h = mix64x4(_mm256_xor_si256(base, mul64(q, 0x9E3779B97F4A7C15ULL)));
    const __m256i bits = _mm256_add_epi64(
        _mm256_add_epi64(_mm256_and_si256(h, field), _mm256_and_si256(_mm256_srli_epi64(h, 16), field)),
        _mm256_add_epi64(_mm256_and_si256(_mm256_srli_epi64(h, 32), field), _mm256_srli_epi64(h, 48)));
    // The sums are < 2^18: their low 32-bit halves, gathered, convert exactly.
    const __m128i bits32 = _mm256_castsi256_si128(
        _mm256_permutevar8x32_epi32(bits, _mm256_set_epi32(7, 7, 7, 7, 6, 4, 2, 0)));
    const __m256d normal = _mm256_mul_pd(_mm256_sub_pd(_mm256_mul_pd(_mm256_cvtepi32_pd(bits32), unit), two), sd);
    const __m256d v = _mm256_add_pd(_mm256_add_pd(srgb, _mm256_mul_pd(dn, normal)), half);
    const __m128i byte = _mm256_cvttpd_epi32(_mm256_min_pd(_mm256_max_pd(v, zero), top));
    const __m128i packed = _mm_shuffle_epi8(byte, _mm_set_epi8(-1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, -1, 12, 8, 4, 0));
    const int word = _mm_cvtsi128_si32(packed);
    std::memcpy(out + k, &word, 4);
  }
  encode_srgb_scalar(linear + k, first + k, count - k, out + k, table, noise_base, noise_dn);
}
#endif

void encode_srgb(const float* linear, std::size_t first, std::size_t count, std::uint8_t* out, const float* table,
                 std::uint64_t noise_base, double noise_dn) {
#if defined(__x86_64__) && defined(__GNUC__)
  static const bool avx2 = __builtin_cpu_supports("avx2");
  if (avx2) return encode_srgb_avx2(linear, first, count, out, table, noise_base, noise_dn);
#endif
  encode_srgb_scalar(linear, first, count, out, table, noise_base, noise_dn);
}

}  // namespace

ColorRender render_color(const SimWorld& w, std::size_t sensor, const SimOptions& o) {
  const Lighting l = lighting(w);
  const Eigen::Vector3d zenith = Eigen::Vector3d(0.16, 0.30, 0.64), horizon = Eigen::Vector3d(0.62, 0.70, 0.80);
  const Eigen::Vector3d ambient_colour(0.78, 0.86, 1.0);
  auto shade = [&](const Sample& s, const Eigen::Vector3d& dir) -> Eigen::Vector3f {
    if (!s.hit.hit()) {
      // Sky: brighter toward the horizon and around the sun; exposure-independent
      // because the camera exposes for the ground.
      const Eigen::Vector3d d = w.site_from_world.rotate(dir);
      const double up = std::max(d.y(), 0.0);
      Eigen::Vector3d c = horizon + (zenith - horizon) * std::sqrt(up);
      double glow = std::max(0.0, d.dot(w.sun.direction_in_site));  // ^16 by squaring: pow() is slow here
      glow *= glow, glow *= glow, glow *= glow, glow *= glow;
      c += 0.25 * glow * Eigen::Vector3d::Ones();
      return (c * (0.01 + 0.99 * l.daylight)).cast<float>();
    }
    const HitRecord& h = s.hit;
    Eigen::Vector3d albedo;
    if (h.mesh == kTerrainMesh) {
      albedo = terrain_albedo(s.terrain_type) * s.terrain_texture;
    } else if (h.mesh == kClutterMesh) {
      albedo = clutter_albedo(h.surface_id, h.triangle);
    } else {
      const auto& surfaces = w.vehicle_surfaces[static_cast<std::size_t>(h.mesh - kFirstVehicleMesh)];
      albedo = h.surface_id >= 0 && h.surface_id < static_cast<int>(surfaces.size())
                   ? surfaces[static_cast<std::size_t>(h.surface_id)].material.albedo
                   : Eigen::Vector3d(0.2, 0.2, 0.2);
    }
    const double cos_sun = s.lit ? std::max(0.0, s.normal.dot(w.sun_in_world)) : 0.0;
    const double sky_view = 0.6 + 0.4 * s.normal.y();  // hemispherical ambient: up-facing sees more sky
    const Eigen::Vector3d light = l.sun * cos_sun * l.sun_colour + l.ambient * sky_view * ambient_colour;
    return (l.exposure * albedo.cwiseProduct(light)).cast<float>();
  };
  ColorRender out;
  const auto linear = render_pinhole<Eigen::Vector3f>(w, sensor, o.color_edge_samples, o.seed, sim::Stream::color_jitter,
                                                      shade, out.mask, out.rays);
  const Pinhole& k = w.rig.sensor(sensor).pinhole();
  out.rgb = cv::Mat(k.height, k.width, CV_8UC3);
  static const SrgbTable srgb;
  const std::uint64_t noise_base = sim::hash_key(o.seed, sim::Stream::color_noise, 0);
  const double noise_dn = o.color_noise_dn;
  const std::size_t row_values = 3 * static_cast<std::size_t>(k.width);
  static_assert(sizeof(Eigen::Vector3f) == 3 * sizeof(float), "linear is a flat R, G, B float sequence");
  const float* const lin = linear.data()->data();
  tbb::parallel_for(tbb::blocked_range<int>(0, k.height, 8), [&](const tbb::blocked_range<int>& rows) {
    for (int v = rows.begin(); v < rows.end(); ++v) {
      const std::size_t q0 = static_cast<std::size_t>(v) * row_values;
      encode_srgb(lin + q0, q0, row_values, out.rgb.ptr<std::uint8_t>(v), srgb.data(), noise_base, noise_dn);
    }
  });
  return out;
}

ThermalRender render_thermal(const SimWorld& w, std::size_t sensor, const SimOptions& o) {
  const Lighting l = lighting(w);
  const double t_air = w.air_temperature_k;
  const double night_cooling = w.sun.is_up() ? 0.0 : 2.5;  // clear-sky radiative cooling of the ground
  const double t_reflected = t_air - 25;  // the cold sky that low-emissivity surfaces reflect
  auto shade = [&](const Sample& s, const Eigen::Vector3d& dir) -> float {
    if (!s.hit.hit()) {
      const Eigen::Vector3d d = w.site_from_world.rotate(dir);
      // Clear sky in the LWIR: near the air temperature at the horizon (a long path
      // through warm air), about 40 K colder at the zenith.
      return static_cast<float>(t_air - 3 - 40 * std::sqrt(std::max(d.y(), 0.0)));
    }
    const HitRecord& h = s.hit;
    const double q = (s.lit ? std::max(0.0, s.normal.dot(w.sun_in_world)) : 0.0) * l.sun / kSunFull;
    double t = t_air, emissivity = 0.95;
    if (h.mesh == kTerrainMesh) {
      switch (s.terrain_type) {
        case TerrainType::grass: t = t_air - 1.0 + 9 * q - night_cooling, emissivity = 0.97; break;
        case TerrainType::dirt: t = t_air + 15 * q - night_cooling, emissivity = 0.94; break;
        case TerrainType::gravel: t = t_air + 12 * q - night_cooling, emissivity = 0.92; break;
      }
      // Moisture and cover vary on the metre scale: about +-1.5 K of mottling.
      t += 6.0 * (s.terrain_texture - 1.0);
    } else if (h.mesh == kClutterMesh) {
      switch (static_cast<ClutterSurface>(h.surface_id)) {
        case ClutterSurface::foliage: t = t_air - 0.5 + 2 * q, emissivity = 0.98; break;  // transpiration keeps leaves cool
        case ClutterSurface::bush: t = t_air + 3 * q, emissivity = 0.97; break;
        case ClutterSurface::bark: t = t_air + 6 * q, emissivity = 0.95; break;
        case ClutterSurface::rock: t = t_air + 12 * q - night_cooling, emissivity = 0.92; break;
      }
    } else {
      const auto& surfaces = w.vehicle_surfaces[static_cast<std::size_t>(h.mesh - kFirstVehicleMesh)];
      Material m;
      if (h.surface_id >= 0 && h.surface_id < static_cast<int>(surfaces.size()))
        m = surfaces[static_cast<std::size_t>(h.surface_id)].material;
      t = t_air + kOperatingHullWarmthK + kVehicleSolarGainK * m.solar_absorptivity * q + m.internal_heat_k;
      emissivity = m.emissivity;
    }
    // Apparent (radiometric) temperature: emitted plus reflected sky, T^4 law.
    const double t2 = t * t, r2 = t_reflected * t_reflected;
    const double radiance = emissivity * t2 * t2 + (1 - emissivity) * r2 * r2;
    return static_cast<float>(std::sqrt(std::sqrt(radiance)));
  };
  ThermalRender out;
  const auto kelvin = render_pinhole<float>(w, sensor, o.color_edge_samples, o.seed, sim::Stream::thermal_jitter, shade,
                                            out.mask, out.rays);
  const Pinhole& k = w.rig.sensor(sensor).pinhole();
  out.kelvin = cv::Mat(k.height, k.width, CV_32FC1);
  std::copy(kelvin.begin(), kelvin.end(), out.kelvin.ptr<float>());
  cv::Mat seen;
  if (o.thermal_blur_px > 0)
    cv::GaussianBlur(out.kelvin, seen, cv::Size(0, 0), o.thermal_blur_px, o.thermal_blur_px, cv::BORDER_REPLICATE);
  else
    seen = out.kelvin.clone();
  float* const px = seen.ptr<float>();
  const std::size_t n = kelvin.size();
  const std::uint64_t noise_base = sim::hash_key(o.seed, sim::Stream::thermal_noise, 0);
  const double netd = o.thermal_netd_k;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [=](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i)
      px[i] += static_cast<float>(netd * sim::fast_normal(noise_base ^ i * 0x9E3779B97F4A7C15ULL));
  });
  // Automatic gain: stretch the 1st..99.5th percentile over the full scale, so the
  // hottest parts (a few hundred pixels of engine and exhaust) saturate as in a real
  // FLIR's auto gain and the rest of the scene keeps its contrast.
  std::vector<float> sorted(px, px + n);
  const auto lo_it = sorted.begin() + static_cast<std::ptrdiff_t>(0.01 * (n - 1));
  std::nth_element(sorted.begin(), lo_it, sorted.end());
  const double lo = *lo_it;
  const auto hi_it = sorted.begin() + static_cast<std::ptrdiff_t>(0.995 * (n - 1));
  std::nth_element(sorted.begin(), hi_it, sorted.end());
  const double hi = std::max(static_cast<double>(*hi_it), lo + 1e-3);
  out.gain_low_k = lo;
  out.gain_high_k = hi;
  const double full = o.thermal_bits == 16 ? 65535.0 : 255.0;
  out.image = cv::Mat(k.height, k.width, o.thermal_bits == 16 ? CV_16UC1 : CV_8UC1);
  const bool bits16 = o.thermal_bits == 16;
  std::uint8_t* const image = out.image.data;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [=](const tbb::blocked_range<std::size_t>& r) {
    for (std::size_t i = r.begin(); i < r.end(); ++i) {
      const double g = std::clamp((px[i] - lo) / (hi - lo), 0.0, 1.0) * full;
      if (bits16)
        reinterpret_cast<std::uint16_t*>(image)[i] = static_cast<std::uint16_t>(std::lround(g));
      else
        image[i] = static_cast<std::uint8_t>(std::lround(g));
    }
  });
  return out;
}

RangeRender render_range(const SimWorld& w, std::size_t sensor, const SimOptions& o) {
  const Pinhole& k = w.rig.sensor(sensor).pinhole();
  const PinholeRays bundle(k, w.rig.sensor_from_world(sensor));
  const int g = o.ladar_samples_per_axis, per_pixel = g * g;
  const std::size_t n = static_cast<std::size_t>(k.width) * k.height;
  const RangeUnits units = ladar_units();
  const double max_range = units.max_range_m;
  // A pixel's samples are consecutive, so a 16-ray packet covers neighbouring footprints.
  const std::size_t total = n * per_pixel, packets = (total + 15) / 16;
  const Eigen::Vector3f origin = bundle.origin_in_world().cast<float>();
  const float far = static_cast<float>(max_range);
  std::vector<HitRecord> hits(total);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, packets, 16), [&](const tbb::blocked_range<std::size_t>& r) {
    RayPacket16 rays;
    for (std::size_t p = r.begin(); p < r.end(); ++p) {
      const std::size_t first = 16 * p, m = std::min<std::size_t>(16, total - first);
      for (std::size_t j = 0; j < m; ++j) {
        const std::size_t ray = first + j, i = ray / per_pixel;
        const int a = static_cast<int>(ray % per_pixel) / g, b = static_cast<int>(ray % per_pixel) % g;
        const double u = static_cast<double>(i % k.width), v = static_cast<double>(i / k.width);
        rays.set(static_cast<int>(j), origin,
                 bundle.unit_direction(u + (b + 0.5) / g - 0.5, v + (a + 0.5) / g - 0.5).cast<float>(), 0, far);
      }
      w.scene->intersect_packet_records(rays, m, {hits.data() + first, m});
    }
  });
  RangeRender out;
  out.rays = total;
  out.raw = cv::Mat(k.height, k.width, CV_16UC1, cv::Scalar(0));
  out.mask = cv::Mat(k.height, k.width, CV_8UC1, cv::Scalar(0));
  out.truth = RangeImage::no_returns(k.width, k.height);
  out.measured = RangeImage::no_returns(k.width, k.height);
  for (std::size_t i = 0; i < n; ++i) {
    // The first return: the nearest sample of the footprint that hit anything.
    const HitRecord* first = nullptr;
    for (int j = 0; j < per_pixel; ++j) {
      const HitRecord& h = hits[i * per_pixel + j];
      if (h.hit() && (!first || h.t < first->t)) first = &h;
    }
    if (!first || static_cast<double>(first->t) > max_range) continue;
    const HitRecord& h = *first;
    const double t = h.t;
    out.truth.range_m[i] = static_cast<float>(t);
    out.mask.data[i] = static_cast<std::uint8_t>(std::clamp(h.object_id, 0, 255));
    if (sim::uniform01(sim::hash_key(o.seed, sim::Stream::range_dropout, i)) < o.ladar_dropout) continue;
    const double noisy = t + o.ladar_sigma_m * sim::standard_normal(sim::hash_key(o.seed, sim::Stream::range_noise, i));
    const std::uint16_t raw = range_to_raw(std::max(noisy, 0.0), units);
    if (raw == 0) continue;  // noise pushed it past the maximum range
    out.raw.ptr<std::uint16_t>()[i] = raw;
    out.measured.range_m[i] = static_cast<float>(raw_to_range(raw, units));
  }
  return out;
}

}  // namespace mv
