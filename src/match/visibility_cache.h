// match/visibility_cache.h
// Visible edge runs by view cell, for the optical terms of a local search.
//
// Which runs of a model's edges a sensor sees depends on the sensor's centre in the
// model frame alone (predict/features.h: FeaturePredictor::visible_runs); a local
// search re-poses the model by centimetres and tenths of a degree, which moves a
// visibility boundary by far less than a pixel. So the optical terms decide visibility
// once per view cell — a cell of sensor centres around the model — and project those
// runs at each hypothesis' own pose (every end point, pixel and normal exact).
//
// The cells, for a model whose bounding box has centre o and diagonal D (model frame,
// metres), and a sensor of focal length f (pixels): the centre c is taken as
// v = c - o in spherical coordinates about the model's y axis (up: elevation from the
// x-z plane, azimuth about y), with
//   radius bins of 2% (the bin's geometric middle R_q stands for the radius), and
//   angle bins of delta = cell_px R_q / (f D) radians in elevation and
//   delta / cos(elevation) in azimuth;
// every centre in a cell is treated as the cell's middle. Moving the viewpoint by an
// angle a shifts an occlusion boundary cast by an occluder at most D away by at most
// D a in the model frame, f D a / R pixels in the image; the farthest point of a cell
// is 0.71 delta from its middle, so a boundary lies within 0.71 cell_px pixels of where
// exact prediction puts it (the radius bins move it by under 0.1 px from 60 m out).
// The same holds for a silhouette that jumps between facets. Runs are a pure function
// of the cell, so results do not depend on which thread filled the cache first.
#pragma once

#include <Eigen/Core>
#include <array>
#include <atomic>
#include <cstdint>
#include <memory>

#include "predict/features.h"

namespace mv {

// A cell of sensor centres (see above).
struct ViewCell {
  std::array<std::int64_t, 3> index{};   // radius, elevation, azimuth bins
  Eigen::Vector3d centre_in_model;      // the viewpoint that stands for the cell, model frame, metres
};
// The cell holding `centre_in_model` for a model with bounding-box centre `box_centre`
// and diagonal `diagonal_m` (model frame, metres), a sensor of `focal_px` pixels and a
// tolerance of `cell_px` pixels (> 0).
ViewCell view_cell(const Eigen::Vector3d& centre_in_model, const Eigen::Vector3d& box_centre, double diagonal_m,
                   double focal_px, double cell_px);

class VisibilityCache {
 public:
  // predictor: not owned, must outlive the cache; it must have no occluders
  // (FeaturePredictor::has_occluders; runs() would throw std::logic_error). The light
  // in the model frame (unit, toward the light) fixes which internal edges show.
  // cell_px > 0: the tolerance above. capacity: cells kept (first in, first out).
  VisibilityCache(const FeaturePredictor& predictor, const EdgePredictionOptions& edges,
                  const Eigen::Vector3d& light_in_model, double cell_px, std::size_t capacity = 256);
  ~VisibilityCache();

  // The runs seen from the cell holding `centre_in_model` by a sensor of `focal_px`
  // pixels; sensor_key tells the rig's sensors apart. Cells are kept by sensor, focal
  // length and bins, so callers with other focal lengths never share one.
  // Thread-safe; `workspace` is the caller's (one per thread).
  std::shared_ptr<const VisibleRuns> runs(int sensor_key, const Eigen::Vector3d& centre_in_model, double focal_px,
                                          PredictionWorkspace& workspace) const;

  // Whether a cache made with these arguments would hold the same runs.
  bool serves(const FeaturePredictor& predictor, const EdgePredictionOptions& edges,
              const Eigen::Vector3d& light_in_model, double cell_px) const;

  std::uint64_t hits() const { return hits_; }
  std::uint64_t misses() const { return misses_; }

 private:
  const FeaturePredictor* predictor_;
  EdgePredictionOptions edges_;
  Eigen::Vector3d light_in_model_;
  double cell_px_;
  Eigen::Vector3d box_centre_;
  double diagonal_m_;
  struct Store;
  std::unique_ptr<Store> store_;
  mutable std::atomic<std::uint64_t> hits_{0}, misses_{0};
};

}  // namespace mv
