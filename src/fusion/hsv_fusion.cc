#include "fusion/hsv_fusion.h"

#include <algorithm>
#include <array>
#include <cmath>

#include "geometry/error.h"

namespace mv {

const char* to_string(HsvMode m) { return m == HsvMode::value ? "value" : "saturation"; }

namespace {

// F[0,1] for every possible FLIR sample value.
std::vector<float> normalised_flir(const cv::Mat& flir) {
  double lo = 0, hi = 0;
  cv::minMaxLoc(flir, &lo, &hi);
  const int levels = flir.depth() == CV_8U ? 256 : 65536;
  std::vector<float> lut(levels, 0.0f);
  if (hi > lo)
    for (int f = 0; f < levels; ++f) lut[f] = static_cast<float>(std::clamp((f - lo) / (hi - lo), 0.0, 1.0));
  return lut;
}

// Rounds a non-negative value to the nearest integer (halves up), clamped to 255;
// cheaper than std::lround in the per-pixel loop.
inline uchar to_u8(float x) { return static_cast<uchar>(std::min(255.0f, x + 0.5f)); }

template <typename Sample>
void fuse(const cv::Mat& color, const cv::Mat& flir_in, const PixelMap& map, HsvMode mode, float gamma, cv::Mat& out) {
  // Continuous FLIR rows let target_index address the samples directly.
  const cv::Mat flir = flir_in.isContinuous() ? flir_in : flir_in.clone();
  const std::vector<float> f01 = normalised_flir(flir);
  std::array<float, 256> inverse{};  // 1 / x for the 8-bit channel values, avoiding a divide per pixel
  for (int i = 1; i < 256; ++i) inverse[i] = 1.0f / static_cast<float>(i);
  // gamma F[0,255] (value mode) or gamma F[0,1] (saturation mode) per FLIR sample value.
  std::vector<float> weighted(f01.size());
  for (std::size_t i = 0; i < f01.size(); ++i) weighted[i] = gamma * f01[i] * (mode == HsvMode::value ? 255.0f : 1.0f);
  const Sample* flir_data = flir.ptr<Sample>(0);
  const float keep = 1.0f - gamma;
  for (int v = 0; v < map.height; ++v) {
    const cv::Vec3b* in = color.ptr<cv::Vec3b>(v);
    cv::Vec3b* o = out.ptr<cv::Vec3b>(v);
    // Per pixel: target = (row base) + (column), or the general per-pixel index.
    const std::int32_t* idx = map.separable ? map.column.data() : map.target_index.data() + static_cast<std::size_t>(v) * map.width;
    const std::int32_t base = map.separable ? map.row_offset[v] : 0;
    if (base < 0) {  // the whole row maps outside the FLIR
      std::copy(in, in + map.width, o);
      continue;
    }
    for (int u = 0; u < map.width; ++u) {
      const cv::Vec3b c = in[u];
      if (idx[u] < 0) {
        o[u] = c;
        continue;
      }
      const float wf = weighted[flir_data[base + idx[u]]];
      const int iv = std::max({c[0], c[1], c[2]});
      if (mode == HsvMode::value) {
        const float ov = wf + keep * iv;  // eq 20
        if (iv == 0) {
          const uchar g = to_u8(ov);
          o[u] = {g, g, g};
        } else {
          const float k = ov * inverse[iv];
          o[u] = {to_u8(c[0] * k), to_u8(c[1] * k), to_u8(c[2] * k)};
        }
      } else {
        const int imin = std::min({c[0], c[1], c[2]});
        if (iv == imin) {  // gray (or black): no hue to saturate
          o[u] = c;
          continue;
        }
        const float is = (iv - imin) * inverse[iv];
        const float k = (wf + keep * is) / is;  // O_s / I_s, eq 21
        o[u] = {to_u8(std::max(0.0f, iv - (iv - c[0]) * k)), to_u8(std::max(0.0f, iv - (iv - c[1]) * k)),
                to_u8(std::max(0.0f, iv - (iv - c[2]) * k))};
      }
    }
  }
}

}  // namespace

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
    fuse<std::uint8_t>(color_rgb, flir, map, mode, static_cast<float>(gamma), out);
  else
    fuse<std::uint16_t>(color_rgb, flir, map, mode, static_cast<float>(gamma), out);
  return out;
}

}  // namespace mv
