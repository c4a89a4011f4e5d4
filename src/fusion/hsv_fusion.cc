#include "fusion/hsv_fusion.h"

#include <algorithm>
#include <atomic>
#include <cstdint>
#include <vector>

#if defined(__x86_64__) || defined(__i386__)
#include <immintrin.h>
#define MV_HSV_AVX2 1
#endif

#include "geometry/error.h"

namespace mv {

const char* to_string(HsvMode m) { return m == HsvMode::value ? "value" : "saturation"; }

namespace {

// Per row, only over the span of pixels that map into the FLIR (the rest is copied): a
// gather pass (the FLIR weight of every pixel) then a branch-free arithmetic pass over
// the interleaved RGB. Both use AVX2 when the CPU has it, chosen at run time so the
// binary stays portable (a row's last < 32 pixels go through the vector kernel on a
// padded copy); other CPUs use the scalar kernels, whose arithmetic is bit-identical.
//
// Every pixel carries (w, keep): mapped, w = gamma F (F[0,255] in value mode, F[0,1] in
// saturation mode) and keep = 1 - gamma; unmapped, (0, 1), which makes both formulas
// return the input exactly (value: O_v = I_v so the factor is exactly 1; saturation:
// O_s / I_s = 1).
//
// Per pixel, one float factor k is computed and turned into 16.16 fixed point
// K = floor(65536 k + 0.5); the channels are then scaled in integers,
// round(x K / 65536) for x <= 255, which is exact rounding of the fixed-point product
// (error from K at most 255 / 131072 < 0.002 before rounding).
//   value (eq 20): k = O_v / max(I_v, 1), O_v = w + keep I_v; out = round(c' K) with
//     c' = c, or 1 for a black pixel (I_v = 0) so it becomes the gray O_v.
//   saturation (eq 21): with H and V fixed, c -> V - (V - c) O_s / I_s and
//     k = O_s / I_s = w V / max(V - min, 1) + keep; out = V - round((V - c) K),
//     saturating at 0. A gray pixel (V = min) has V - c = 0 and stays unchanged.
// Both results are <= 255 mathematically (O_v <= 255, O_s <= 1); the clamps only guard
// float rounding.

inline std::uint32_t fixed_16_16(float k) { return static_cast<std::uint32_t>(k * 65536.0f + 0.5f); }
inline std::uint32_t scale_round(std::uint32_t x, std::uint32_t fixed) {
  return static_cast<std::uint32_t>((static_cast<std::uint64_t>(x) * fixed + 32768) >> 16);
}

void value_row_scalar(const std::uint8_t* in, const float* w, const float* keep, int n, std::uint8_t* out) {
  for (int u = 0; u < n; ++u) {
    const std::uint8_t* c = in + 3 * u;
    const int iv = std::max(c[0], std::max(c[1], c[2]));
    const float fv = static_cast<float>(iv);
    const float ov = w[u] + keep[u] * fv;  // eq 20
    const std::uint32_t k = fixed_16_16(ov / std::max(fv, 1.0f));
    const std::uint32_t black = iv == 0;
    for (int ch = 0; ch < 3; ++ch)
      out[3 * u + ch] = static_cast<std::uint8_t>(std::min(255u, scale_round(c[ch] + black, k)));
  }
}

void saturation_row_scalar(const std::uint8_t* in, const float* w, const float* keep, int n, std::uint8_t* out) {
  for (int u = 0; u < n; ++u) {
    const std::uint8_t* c = in + 3 * u;
    const int iv = std::max(c[0], std::max(c[1], c[2]));
    const int chroma = iv - std::min(c[0], std::min(c[1], c[2]));
    const float fv = static_cast<float>(iv);
    const std::uint32_t k = fixed_16_16(w[u] * fv / std::max(static_cast<float>(chroma), 1.0f) + keep[u]);  // O_s / I_s
    for (int ch = 0; ch < 3; ++ch) {
      const std::uint32_t d = scale_round(static_cast<std::uint32_t>(iv - c[ch]), k);
      out[3 * u + ch] = static_cast<std::uint8_t>(d >= static_cast<std::uint32_t>(iv) ? 0 : iv - d);
    }
  }
}

#ifdef MV_HSV_AVX2
// 32 pixels per step. Each 128-bit lane deinterleaves 16 pixels (48 bytes) with two
// blends and a byte shuffle (the SSE4.1 scheme of OpenCV's v_load_deinterleave):
// lane 0 holds pixels 0-15, lane 1 pixels 16-31. Widening with unpacklo/hi gives the
// 16-bit halves L = {0-7, 16-23} and H = {8-15, 24-31}; packus_epi16(L, H) restores the
// pixel order, so no cross-lane permutes are needed. The floats for the factor are in
// the order the 32-to-16-bit packs expect ({0-3, 16-19}, {4-7, 20-23}, ...).
struct Avx2Rgb {
  __m256i r, g, b;
};

__attribute__((target("avx2"))) inline __m256i load_2x128(const std::uint8_t* lo, const std::uint8_t* hi) {
  return _mm256_inserti128_si256(_mm256_castsi128_si256(_mm_loadu_si128(reinterpret_cast<const __m128i*>(lo))),
                                 _mm_loadu_si128(reinterpret_cast<const __m128i*>(hi)), 1);
}

// The same 16-byte pattern in both lanes.
__attribute__((target("avx2"))) inline __m256i both_lanes(__m128i x) { return _mm256_broadcastsi128_si256(x); }

// Byte masks for the 3-channel (de)interleave: every third byte, from byte 2 / byte 1.
__attribute__((target("avx2"))) inline __m256i every_third_from_2() {
  return both_lanes(_mm_setr_epi8(0, 0, -1, 0, 0, -1, 0, 0, -1, 0, 0, -1, 0, 0, -1, 0));
}
__attribute__((target("avx2"))) inline __m256i every_third_from_1() {
  return both_lanes(_mm_setr_epi8(0, -1, 0, 0, -1, 0, 0, -1, 0, 0, -1, 0, 0, -1, 0, 0));
}

__attribute__((target("avx2"))) inline Avx2Rgb load_rgb32(const std::uint8_t* p) {
  const __m256i m0 = every_third_from_2(), m1 = every_third_from_1();
  const __m256i sh0 = both_lanes(_mm_setr_epi8(0, 3, 6, 9, 12, 15, 2, 5, 8, 11, 14, 1, 4, 7, 10, 13));
  const __m256i sh1 = both_lanes(_mm_setr_epi8(1, 4, 7, 10, 13, 0, 3, 6, 9, 12, 15, 2, 5, 8, 11, 14));
  const __m256i sh2 = both_lanes(_mm_setr_epi8(2, 5, 8, 11, 14, 1, 4, 7, 10, 13, 0, 3, 6, 9, 12, 15));
  const __m256i s0 = load_2x128(p, p + 48), s1 = load_2x128(p + 16, p + 64), s2 = load_2x128(p + 32, p + 80);
  return {_mm256_shuffle_epi8(_mm256_blendv_epi8(_mm256_blendv_epi8(s0, s1, m0), s2, m1), sh0),
          _mm256_shuffle_epi8(_mm256_blendv_epi8(_mm256_blendv_epi8(s1, s2, m0), s0, m1), sh1),
          _mm256_shuffle_epi8(_mm256_blendv_epi8(_mm256_blendv_epi8(s2, s0, m0), s1, m1), sh2)};
}

__attribute__((target("avx2"))) inline void store_rgb32(std::uint8_t* p, __m256i r, __m256i g, __m256i b) {
  const __m256i m0 = every_third_from_2(), m1 = every_third_from_1();
  const __m256i sh0 = both_lanes(_mm_setr_epi8(0, 11, 6, 1, 12, 7, 2, 13, 8, 3, 14, 9, 4, 15, 10, 5));
  const __m256i sh1 = both_lanes(_mm_setr_epi8(5, 0, 11, 6, 1, 12, 7, 2, 13, 8, 3, 14, 9, 4, 15, 10));
  const __m256i sh2 = both_lanes(_mm_setr_epi8(10, 5, 0, 11, 6, 1, 12, 7, 2, 13, 8, 3, 14, 9, 4, 15));
  const __m256i a = _mm256_shuffle_epi8(r, sh0), bb = _mm256_shuffle_epi8(g, sh1), c = _mm256_shuffle_epi8(b, sh2);
  const __m256i v0 = _mm256_blendv_epi8(_mm256_blendv_epi8(a, bb, m1), c, m0);  // bytes 0-15 | 48-63
  const __m256i v1 = _mm256_blendv_epi8(_mm256_blendv_epi8(bb, c, m1), a, m0);  // 16-31 | 64-79
  const __m256i v2 = _mm256_blendv_epi8(_mm256_blendv_epi8(c, a, m1), bb, m0);  // 32-47 | 80-95
  auto* q = reinterpret_cast<__m256i*>(p);
  _mm256_storeu_si256(q, _mm256_permute2x128_si256(v0, v1, 0x20));
  _mm256_storeu_si256(q + 1, _mm256_permute2x128_si256(v2, v0, 0x30));
  _mm256_storeu_si256(q + 2, _mm256_permute2x128_si256(v1, v2, 0x31));
}

// Floats {i..i+3, i+16..i+19} of a row buffer.
__attribute__((target("avx2"))) inline __m256 load_split(const float* p) {
  return _mm256_insertf128_ps(_mm256_castps128_ps256(_mm_loadu_ps(p)), _mm_loadu_ps(p + 16), 1);
}

// 16.16 factors of a 16-bit half (L: offset 0, H: offset 8), from the per-pixel float
// factors of its two 32-bit quarters; returned as (integer part, fraction) u16 vectors.
struct Fixed16 {
  __m256i hi, lo;
};
__attribute__((target("avx2"))) inline Fixed16 to_fixed(__m256 k0, __m256 k1) {
  const __m256 scale = _mm256_set1_ps(65536.0f), half = _mm256_set1_ps(0.5f);
  const __m256i f0 = _mm256_cvttps_epi32(_mm256_add_ps(_mm256_mul_ps(k0, scale), half));
  const __m256i f1 = _mm256_cvttps_epi32(_mm256_add_ps(_mm256_mul_ps(k1, scale), half));
  const __m256i low16 = _mm256_set1_epi32(0xFFFF);
  return {_mm256_packus_epi32(_mm256_srli_epi32(f0, 16), _mm256_srli_epi32(f1, 16)),
          _mm256_packus_epi32(_mm256_and_si256(f0, low16), _mm256_and_si256(f1, low16))};
}

// round(x K / 65536) for 16-bit x <= 255: x hi + round(x lo / 65536), where the rounded
// fraction is avg(floor(2 x lo / 65536), 0) = floor(x lo / 65536 + 1/2).
__attribute__((target("avx2"))) inline __m256i scale_round(__m256i x, const Fixed16& k) {
  return _mm256_add_epi16(_mm256_mullo_epi16(x, k.hi),
                          _mm256_avg_epu16(_mm256_mulhi_epu16(_mm256_add_epi16(x, x), k.lo), _mm256_setzero_si256()));
}

__attribute__((target("avx2"))) inline __m256 to_float_lo(__m256i x16) {
  return _mm256_cvtepi32_ps(_mm256_unpacklo_epi16(x16, _mm256_setzero_si256()));
}
__attribute__((target("avx2"))) inline __m256 to_float_hi(__m256i x16) {
  return _mm256_cvtepi32_ps(_mm256_unpackhi_epi16(x16, _mm256_setzero_si256()));
}

// Returns the number of pixels done (a multiple of 32).
__attribute__((target("avx2"))) int value_row_avx2(const std::uint8_t* in, const float* w, const float* keep, int n,
                                                   std::uint8_t* out) {
  const __m256i zero = _mm256_setzero_si256();
  const __m256 one = _mm256_set1_ps(1.0f);
  int u = 0;
  for (; u + 32 <= n; u += 32) {
    const Avx2Rgb c = load_rgb32(in + 3 * u);
    const __m256i v8 = _mm256_max_epu8(_mm256_max_epu8(c.r, c.g), c.b);
    __m256i res[3][2];
    for (int half = 0; half < 2; ++half) {  // L = pixels {0-7, 16-23}, H = {8-15, 24-31}
      const __m256i v16 = half == 0 ? _mm256_unpacklo_epi8(v8, zero) : _mm256_unpackhi_epi8(v8, zero);
      Fixed16 k;
      {
        const int o = u + 8 * half;
        const __m256 fv0 = to_float_lo(v16), fv1 = to_float_hi(v16);
        const __m256 ov0 = _mm256_add_ps(load_split(w + o), _mm256_mul_ps(load_split(keep + o), fv0));  // eq 20
        const __m256 ov1 = _mm256_add_ps(load_split(w + o + 4), _mm256_mul_ps(load_split(keep + o + 4), fv1));
        k = to_fixed(_mm256_div_ps(ov0, _mm256_max_ps(fv0, one)), _mm256_div_ps(ov1, _mm256_max_ps(fv1, one)));
      }
      const __m256i black = _mm256_cmpeq_epi16(v16, zero);  // -1 where I_v = 0: channel 0 -> 1
      const __m256i* ch8[3] = {&c.r, &c.g, &c.b};
      for (int ch = 0; ch < 3; ++ch) {
        const __m256i x = half == 0 ? _mm256_unpacklo_epi8(*ch8[ch], zero) : _mm256_unpackhi_epi8(*ch8[ch], zero);
        res[ch][half] = scale_round(_mm256_sub_epi16(x, black), k);
      }
    }
    store_rgb32(out + 3 * u, _mm256_packus_epi16(res[0][0], res[0][1]), _mm256_packus_epi16(res[1][0], res[1][1]),
                _mm256_packus_epi16(res[2][0], res[2][1]));
  }
  return u;
}

__attribute__((target("avx2"))) int saturation_row_avx2(const std::uint8_t* in, const float* w, const float* keep,
                                                        int n, std::uint8_t* out) {
  const __m256i zero = _mm256_setzero_si256();
  const __m256 one = _mm256_set1_ps(1.0f);
  int u = 0;
  for (; u + 32 <= n; u += 32) {
    const Avx2Rgb c = load_rgb32(in + 3 * u);
    const __m256i v8 = _mm256_max_epu8(_mm256_max_epu8(c.r, c.g), c.b);
    const __m256i chroma8 = _mm256_sub_epi8(v8, _mm256_min_epu8(_mm256_min_epu8(c.r, c.g), c.b));
    __m256i res[3][2];
    for (int half = 0; half < 2; ++half) {
      const __m256i v16 = half == 0 ? _mm256_unpacklo_epi8(v8, zero) : _mm256_unpackhi_epi8(v8, zero);
      const __m256i chroma16 = half == 0 ? _mm256_unpacklo_epi8(chroma8, zero) : _mm256_unpackhi_epi8(chroma8, zero);
      Fixed16 k;
      {
        const int o = u + 8 * half;
        const __m256 fv0 = to_float_lo(v16), fv1 = to_float_hi(v16);
        const __m256 c0 = _mm256_max_ps(to_float_lo(chroma16), one), c1 = _mm256_max_ps(to_float_hi(chroma16), one);
        // O_s / I_s = w V / max(V - min, 1) + keep, eq 21
        const __m256 k0 = _mm256_add_ps(_mm256_div_ps(_mm256_mul_ps(load_split(w + o), fv0), c0), load_split(keep + o));
        const __m256 k1 =
            _mm256_add_ps(_mm256_div_ps(_mm256_mul_ps(load_split(w + o + 4), fv1), c1), load_split(keep + o + 4));
        k = to_fixed(k0, k1);
      }
      const __m256i* ch8[3] = {&c.r, &c.g, &c.b};
      for (int ch = 0; ch < 3; ++ch) {
        const __m256i x = half == 0 ? _mm256_unpacklo_epi8(*ch8[ch], zero) : _mm256_unpackhi_epi8(*ch8[ch], zero);
        res[ch][half] = _mm256_subs_epu16(v16, scale_round(_mm256_sub_epi16(v16, x), k));
      }
    }
    store_rgb32(out + 3 * u, _mm256_packus_epi16(res[0][0], res[0][1]), _mm256_packus_epi16(res[1][0], res[1][1]),
                _mm256_packus_epi16(res[2][0], res[2][1]));
  }
  return u;
}

std::atomic<bool> simd_allowed{true};  // hsv_fusion_use_simd

bool cpu_has_avx2() {
  static const bool has = [] {
    __builtin_cpu_init();
    return __builtin_cpu_supports("avx2") != 0;
  }();
  return has && simd_allowed.load(std::memory_order_relaxed);
}
#endif

void fuse_row(HsvMode mode, const std::uint8_t* in, const float* w, const float* keep, int n, std::uint8_t* out) {
#ifdef MV_HSV_AVX2
  if (cpu_has_avx2()) {
    auto kernel = mode == HsvMode::value ? value_row_avx2 : saturation_row_avx2;
    const int done = kernel(in, w, keep, n, out);
    const int rest = n - done;
    if (rest > 0) {  // the last < 32 pixels through a padded copy: no slow scalar tail
      std::uint8_t in32[96] = {}, out32[96];
      float w32[32] = {}, k32[32] = {};
      std::copy(in + 3 * done, in + 3 * n, in32);
      std::copy(w + done, w + n, w32);
      std::copy(keep + done, keep + n, k32);
      kernel(in32, w32, k32, 32, out32);
      std::copy(out32, out32 + 3 * rest, out + 3 * done);
    }
    return;
  }
#endif
  if (mode == HsvMode::value)
    value_row_scalar(in, w, keep, n, out);
  else
    saturation_row_scalar(in, w, keep, n, out);
}

// gamma F of a FLIR sample f: (f - lo) scale, in float arithmetic for both depths (no
// per-call table, so no 65536-entry table for a 16-bit FLIR), shared by the scalar and
// the vector gather so both give the same bits.
struct FlirWeight {
  float lo, scale;
  float operator()(int f) const { return (static_cast<float>(f) - lo) * scale; }
};

// w and k for n pixels whose FLIR samples are flir[idx[u]] (idx < 0: unmapped), with
// no branch per pixel.
template <typename Sample>
void gather_row_scalar(const Sample* __restrict flir, const std::int32_t* __restrict idx, int n, FlirWeight weight,
                       float keep, float* __restrict w, float* __restrict k) {
  for (int u = 0; u < n; ++u) {
    const bool mapped = idx[u] >= 0;
    const float f = weight(flir[std::max(idx[u], 0)]);
    w[u] = mapped ? f : 0.0f;
    k[u] = mapped ? keep : 1.0f;
  }
}

#ifdef MV_HSV_AVX2
// Not inlined into the AVX2 caller: there GCC vectorises it with vpgatherdd, which is
// slower here than scalar loads.
template <typename Sample>
__attribute__((noinline)) void load_samples(const Sample* __restrict flir, const std::int32_t* __restrict idx, int n,
                                            std::int32_t* __restrict raw) {
  for (int u = 0; u < n; ++u) raw[u] = flir[std::max(idx[u], 0)];
}

// The same in two passes: the indexed loads alone (scalar; AVX2's vpgatherdd was no
// faster here), then the weights and the unmapped select 8 pixels a step.
template <typename Sample>
__attribute__((target("avx2"))) void gather_row_avx2(const Sample* __restrict flir, const std::int32_t* __restrict idx,
                                                     int n, FlirWeight weight, float keep, std::int32_t* __restrict raw,
                                                     float* __restrict w, float* __restrict k) {
  load_samples(flir, idx, n, raw);
  const __m256i minus_one = _mm256_set1_epi32(-1);
  const __m256 lo = _mm256_set1_ps(weight.lo), scale = _mm256_set1_ps(weight.scale), keep8 = _mm256_set1_ps(keep),
               one = _mm256_set1_ps(1.0f);
  int u = 0;
  for (; u + 8 <= n; u += 8) {
    const __m256 mapped = _mm256_castsi256_ps(
        _mm256_cmpgt_epi32(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(idx + u)), minus_one));
    const __m256 f = _mm256_cvtepi32_ps(_mm256_loadu_si256(reinterpret_cast<const __m256i*>(raw + u)));
    _mm256_storeu_ps(w + u, _mm256_and_ps(_mm256_mul_ps(_mm256_sub_ps(f, lo), scale), mapped));
    _mm256_storeu_ps(k + u, _mm256_blendv_ps(one, keep8, mapped));
  }
  for (; u < n; ++u) {
    w[u] = idx[u] >= 0 ? weight(raw[u]) : 0.0f;
    k[u] = idx[u] >= 0 ? keep : 1.0f;
  }
}
#endif

template <typename Sample>
void gather_row(const Sample* flir, const std::int32_t* idx, int n, FlirWeight weight, float keep, std::int32_t* raw,
                float* w, float* k) {
#ifdef MV_HSV_AVX2
  if (cpu_has_avx2()) return gather_row_avx2(flir, idx, n, weight, keep, raw, w, k);
#else
  (void)raw;
#endif
  gather_row_scalar(flir, idx, n, weight, keep, w, k);
}

// [first, last) of a row's pixels that map into the FLIR; outside it all map outside
// and are copied, so the gather and the arithmetic run on that span only (holes inside
// it pass through via k = 1).
void mapped_span_scalar(const std::int32_t* idx, int n, int& first, int& last) {
  while (first < n && idx[first] < 0) ++first;
  while (last > first && idx[last - 1] < 0) --last;
}

#ifdef MV_HSV_AVX2
// Bit j: idx[j] >= 0.
__attribute__((target("avx2"))) inline int mapped_bits(const std::int32_t* idx) {
  const __m256i i = _mm256_loadu_si256(reinterpret_cast<const __m256i*>(idx));
  return _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpgt_epi32(i, _mm256_set1_epi32(-1))));
}

// The same, testing 8 indices a step (a per-pixel map has whole rows outside the FLIR).
__attribute__((target("avx2"))) void mapped_span_avx2(const std::int32_t* idx, int n, int& first, int& last) {
  for (; first + 8 <= n; first += 8)
    if (const int bits = mapped_bits(idx + first)) {
      first += __builtin_ctz(static_cast<unsigned>(bits));
      break;
    }
  for (; last - 8 >= first; last -= 8)
    if (const int bits = mapped_bits(idx + last - 8)) {
      last -= __builtin_clz(static_cast<unsigned>(bits)) - 24;
      break;
    }
  mapped_span_scalar(idx, n, first, last);  // the remainders
}
#endif

void mapped_span(const std::int32_t* idx, int n, int& first, int& last) {
  first = 0, last = n;
#ifdef MV_HSV_AVX2
  if (cpu_has_avx2()) return mapped_span_avx2(idx, n, first, last);
#endif
  mapped_span_scalar(idx, n, first, last);
}

template <typename Sample>
void fuse(const cv::Mat& color, const cv::Mat& flir_in, const PixelMap& map, HsvMode mode, double gamma, cv::Mat& out) {
  // Continuous FLIR rows let target_index address the samples directly.
  const cv::Mat flir = flir_in.isContinuous() ? flir_in : flir_in.clone();
  double lo = 0, hi = 0;
  cv::minMaxLoc(flir, &lo, &hi);
  // gamma F[0,255] or gamma F[0,1]; a constant FLIR normalises to 0.
  const double scale = hi > lo ? gamma * (mode == HsvMode::value ? 255.0 : 1.0) / (hi - lo) : 0.0;
  const FlirWeight weight{static_cast<float>(lo), static_cast<float>(scale)};
  const float keep = static_cast<float>(1.0 - gamma);
  const Sample* flir_data = flir.ptr<Sample>(0);
  const int n = map.width;
  std::vector<float> w(n), k(n);
  std::vector<std::int32_t> raw(n);
  int first = 0, last = n;
  if (map.separable) mapped_span(map.column.data(), n, first, last);
  std::int32_t gathered_base = -1;  // separable: the FLIR row offset w and k hold
  for (int v = 0; v < map.height; ++v) {
    const std::uint8_t* in = color.ptr<std::uint8_t>(v);
    std::uint8_t* o = out.ptr<std::uint8_t>(v);
    if (map.separable) {
      const std::int32_t base = map.row_offset[v];
      if (base < 0) {  // the whole row maps outside the FLIR
        std::copy(in, in + 3 * n, o);
        continue;
      }
      // Consecutive color rows often land on the same FLIR row (the FLIR has fewer
      // rows); their weights are then identical and are not gathered again.
      if (base != gathered_base)
        gather_row(flir_data + base, map.column.data() + first, last - first, weight, keep, raw.data(),
                   w.data() + first, k.data() + first);
      gathered_base = base;
    } else {
      const std::int32_t* idx = map.target_index.data() + static_cast<std::size_t>(v) * n;
      mapped_span(idx, n, first, last);
      gather_row(flir_data, idx + first, last - first, weight, keep, raw.data(), w.data() + first, k.data() + first);
    }
    std::copy(in, in + 3 * first, o);
    std::copy(in + 3 * last, in + 3 * n, o + 3 * last);
    fuse_row(mode, in + 3 * first, w.data() + first, k.data() + first, last - first, o + 3 * first);
  }
}

}  // namespace

void hsv_fusion_use_simd(bool enabled) {
#ifdef MV_HSV_AVX2
  simd_allowed = enabled;
#else
  (void)enabled;
#endif
}

cv::Mat fuse_hsv(const cv::Mat& color_rgb, const cv::Mat& flir, const PixelMap& map, HsvMode mode, double gamma) {
  if (color_rgb.type() != CV_8UC3) throw InputError("<fusion>", "color", "expected an 8-bit RGB image");
  if (flir.type() != CV_8UC1 && flir.type() != CV_16UC1)
    throw InputError("<fusion>", "flir", "expected an 8- or 16-bit single-channel image");
  if (color_rgb.cols != map.width || color_rgb.rows != map.height)
    throw InputError("<fusion>", "color", "image size does not match the pixel map");
  if (flir.cols != map.target_width || flir.rows != map.target_height)
    throw InputError("<fusion>", "flir", "image size does not match the pixel map");
  if (!(gamma >= 0 && gamma <= 1)) throw InputError("<fusion>", "gamma", "must be in [0, 1]");
  cv::Mat out(color_rgb.size(), CV_8UC3);
  if (flir.depth() == CV_8U)
    fuse<std::uint8_t>(color_rgb, flir, map, mode, gamma, out);
  else
    fuse<std::uint16_t>(color_rgb, flir, map, mode, gamma, out);
  return out;
}

}  // namespace mv
