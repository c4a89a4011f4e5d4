// view/lidar_displays.h
// Displays of recorded data in the catalog (view/display_catalog.h): a lidar sweep's
// points over a camera image coloured by range, the spherical range image, and
// radiometric thermal through a palette.
#pragma once

#include <Eigen/Core>
#include <opencv2/core/mat.hpp>
#include <optional>
#include <vector>

#include "geometry/pinhole.h"
#include "geometry/rigid3.h"
#include "sensor/point_cloud.h"
#include "view/drawables.h"
#include "view/palette.h"

namespace mv {

// The range window a palette spans (metres from the lidar).
struct LidarWindow {
  double min_m = 0, max_m = 1;
};
// The window `given` when set, else the 2nd to 98th percentile of the points' ranges
// (a sweep's few very near and very far returns would flatten the palette).
LidarWindow lidar_window(bool given, double given_min_m, double given_max_m, const std::vector<Eigen::Vector3f>& points);

// The image (RGB8 or grey, converted to RGB8) with every point that projects onto it
// (camera_from_lidar: metres; the pinhole's distortion applied) drawn as a 3 x 3 dot
// coloured by its range over [min_m, max_m], nearer points over farther ones; the dot
// is 2 dot_radius + 1 pixels wide (1: 3 x 3).
cv::Mat points_over_image(const cv::Mat& image, const std::vector<Eigen::Vector3f>& points_in_lidar,
                          const Pinhole& camera, const Rigid3& camera_from_lidar, const Palette& palette, double min_m,
                          double max_m, int dot_radius = 1);

// Each point's colour in the camera's image by true back-projection: the point (lidar
// frame, metres) projected into the camera (camera_from_lidar; distortion applied) and
// the pixel it lands on read (nearest pixel). Alpha 0 for points behind the camera or
// off its image. A point the camera sees only past a nearer surface takes that
// surface's colour (no occlusion test: the paper's back-projection has none either).
std::vector<Rgba> camera_colors(const std::vector<Eigen::Vector3f>& points_in_lidar, const Pinhole& camera,
                                const Rigid3& camera_from_lidar, const cv::Mat& image);
// Each point's colour by its range over [min_m, max_m] (the palette's near to far end).
std::vector<Rgba> range_colors(const std::vector<Eigen::Vector3f>& points_in_lidar, const Palette& palette, double min_m,
                               double max_m);

// The spherical range image as a picture, one pixel wide per cell and each beam as
// many pixels tall as its spacing is azimuth steps (1-8), row 0 the top beam; cells
// without a return black.
cv::Mat spherical_picture(const SphericalRangeImage& image, const Palette& palette, double min_m, double max_m);

// A thermal image (8- or 16-bit counts, as recorded: MS2's raw counts run ~3200-5900)
// through a thermal palette (white-hot, black-hot, ironbow; entry 0 the cold end) over
// [min_counts, max_counts]; when not given (nullopt), the 1st to 99th percentile of
// the image's counts. RGB8.
struct ThermalWindow {
  double min_counts = 0, max_counts = 1;
};
ThermalWindow thermal_window(const cv::Mat& thermal, std::optional<double> min_counts, std::optional<double> max_counts);
cv::Mat thermal_picture(const cv::Mat& thermal, const Palette& palette, const ThermalWindow& window);

}  // namespace mv
