// fusion/range_texture.h
// Range data painted with optical imagery (paper §4.4, §6, Figure 1 bottom centre).
//
// True back-projection (ModelView's way): each range pixel (u, v) with range D is
// back-projected with D(u, v, D) (eq 14) into the range sensor's frame, carried into
// the optical sensor's frame by optical_from_range, projected (eq 2) and painted with
// the optical pixel there (bilinear). The texture follows the real 3-D geometry, so
// parallax between the sensors is right at every depth.
//
// Pixel averaging (RangeView's old way, for comparison): no per-pixel geometry. The
// range pixel's footprint corners are mapped into the optical image as if every
// point were at the constant depth D_const, and the optical pixels whose centres lie
// inside that footprint are averaged: a smoothed image, wrong wherever the true
// depth differs from D_const.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "geometry/pinhole.h"
#include "geometry/rigid3.h"
#include "sensor/range_image.h"

namespace mv {

struct RangeColors {
  int width = 0, height = 0;         // the range image's size
  std::vector<Eigen::Vector3f> rgb;  // row-major, linear 0..1 copy of the 8-bit values / 255
  std::vector<std::uint8_t> valid;   // 1 where rgb holds a color
  std::size_t no_return = 0;         // range pixels without a return (NaN range), skipped
  std::size_t behind = 0;            // back-projected behind the optical sensor, skipped
  std::size_t outside = 0;           // landed outside the optical image, skipped
};

// optical: CV_8UC3 RGB or CV_8UC1 of the optical sensor's size.
RangeColors color_range_by_back_projection(const RangeImage& range, const Pinhole& range_sensor,
                                           const Rigid3& optical_from_range, const Pinhole& optical_sensor,
                                           const cv::Mat& optical);

// RangeView's averaging at constant depth `depth_m` (metres, > 0).
RangeColors color_range_by_pixel_averaging(const RangeImage& range, const Pinhole& range_sensor,
                                           const Rigid3& optical_from_range, const Pinhole& optical_sensor,
                                           const cv::Mat& optical, double depth_m);

// Per-pixel depth for an optical sensor from range data: every range return's
// footprint (its four eq 16 corners) is projected into the optical image and the
// covered pixels take the return's depth Z (metres along the optical axis), nearest
// wins. Pixels no return covers are NaN. Row-major, optical.width x optical.height.
std::vector<float> optical_depth_from_range(const RangeImage& range, const Pinhole& range_sensor,
                                            const Rigid3& optical_from_range, const Pinhole& optical_sensor);

}  // namespace mv
