// match/silhouette_region.h
// A region score for an image-plane shift of the model's predicted silhouette: the
// mean grey level inside the silhouette minus the mean over a band just outside it.
//
// Why (the FLIR offset, run_match.cc): a thermal image's contrast follows the parts'
// temperatures, not the outline — a truck's hot cargo box, a tank's hot lower hull
// with a turret at air temperature — so the silhouette edge terms see only part of the
// outline and, over the whole +-8 px offset box, their minimum sometimes lies on
// clutter several pixels off. The region contrast averages over every pixel of the
// object and of its surroundings instead; on the 60 benchmark frames, with the pose
// held at the truth, its maximum over the box lay within 1 px of the true offset in
// 59 (the fine edge term's minimum: 53 unsigned, 56 signed; bench_match --flir-dump).
//
// Pixels: image coordinates with pixel centres at integers (geometry/pinhole.h).
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <vector>

#include "geometry/pinhole.h"
#include "geometry/rigid3.h"
#include "predict/features.h"

namespace mv {

struct SilhouetteRegions {
  std::vector<Eigen::Vector2f> inside;  // sample points inside the silhouette, image pixels
  std::vector<Eigen::Vector2f> band;    // sample points within band_px outside it, image pixels
  bool empty() const { return inside.empty() || band.empty(); }
};

// The model's silhouette as seen by pinhole k at sensor_from_world (world_from_model
// places the model): supersample x supersample rays per pixel are cast against the
// model (FeaturePredictor::sample_surface), each ray that hits is an inside point and
// each ray within band_px (image pixels) of a hit, but missing, is a band point.
SilhouetteRegions silhouette_regions(const FeaturePredictor& predictor, const Pinhole& k, const Rigid3& sensor_from_world,
                                     const Rigid3& world_from_model, double band_px = 3.0, int supersample = 2);

// Mean grey inside minus mean grey in the band (grey levels), both regions moved by
// `shift` pixels, `grey` sampled bilinearly (clamped at the border). 0 when either
// region is empty. `grey`: CV_32FC1 (see grey_levels in match/match_error.h).
double region_contrast(const cv::Mat& grey, const SilhouetteRegions& regions, const Eigen::Vector2d& shift);

}  // namespace mv
