// fusion/hsv_fusion.h
// Color and FLIR combined in HSV space (paper §7.1.2, eq 20-21).
//
// For each color pixel, F is the FLIR pixel that the PixelMap names (the nearest
// pixel by the eq 19 mapping). F is normalised over the whole FLIR image: F[0,255]
// = 255 (F - Fmin) / (Fmax - Fmin), F[0,1] = F[0,255] / 255 (a constant FLIR image
// normalises to 0). The color pixel's HSV is the usual hexcone model on 8-bit RGB:
// V = max(R,G,B) in [0, 255], S = (V - min(R,G,B)) / V in [0, 1], H from the order
// of the channels.
//   value mode (eq 20):      O = (I_h, I_s, gamma F[0,255] + (1 - gamma) I_v)
//   saturation mode (eq 21): O = (I_h, gamma F[0,1] + (1 - gamma) I_s, I_v)
// Both are applied without a round trip through H: changing V with H and S fixed
// scales R, G, B by O_v / I_v; changing S with H and V fixed moves each channel c
// to V - (V - c) O_s / I_s. This is the exact HSV result, with no 8-bit hue
// quantisation. (It is computed with a float factor per pixel and 16.16 fixed-point
// channel scaling: each channel is within 0.5 + 0.002 of the exact value.)
// Choices where the paper is silent: a pixel with I_v = 0 (black) has no hue or
// saturation and becomes the gray (O_v, O_v, O_v) in value mode; a gray pixel
// (I_s = 0) has no hue to saturate and stays gray in saturation mode; a color pixel
// that maps outside the FLIR image is passed through unchanged.
#pragma once

#include <opencv2/core.hpp>

#include "fusion/pixel_mapping.h"

namespace mv {

enum class HsvMode { value, saturation };
const char* to_string(HsvMode m);

// color_rgb: CV_8UC3 (RGB) of size map.width x map.height; flir: CV_8UC1 or CV_16UC1
// of size map.target_width x map.target_height. gamma in [0, 1] (the paper uses 0.4).
// Returns CV_8UC3 RGB. Throws InputError("<fusion>", ...) on size or type mismatch.
cv::Mat fuse_hsv(const cv::Mat& color_rgb, const cv::Mat& flir, const PixelMap& map, HsvMode mode,
                 double gamma = 0.4);

// For tests: false makes fuse_hsv use its portable scalar kernels even where the CPU
// has AVX2 (the results are bit-identical either way); true (the default) restores
// the run-time choice. Not for use while another thread is fusing.
void hsv_fusion_use_simd(bool enabled);

}  // namespace mv
