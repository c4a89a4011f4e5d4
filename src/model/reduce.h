// model/reduce.h
// A model reduced to what a sensor resolves (paper §3.3, §5.2: the models were reduced
// to each sensor's granularity). A CAD mesh carries detail far below a pixel at the
// ranges ModelView works at (a 40k-triangle sedan at 100 m: 3 cm facets against a
// ~8 cm colour pixel), and every facet edge is a predicted feature: it costs rays and
// adds edge samples that no image gradient can answer. The reduction
//   1. drops parts (connected pieces of one surface) whose extent is below
//      `min_part_footprints` footprints (mirrors, antennas, handles, bolts);
//   2. simplifies each surface's mesh (meshoptimizer's quadric edge collapse, borders
//      locked so surfaces stay closed against each other) until the next collapse
//      would move the surface by more than `tolerance_footprints` footprints (its
//      quadric error: distances to the original faces' planes, an estimate; triangle
//      centres may lie up to ~1.5x that far from the original surface);
//   3. rebuilds the BREP (model/import.h build_brep) merging neighbours whose normals
//      differ by less than `merge_angle_deg` and lie within `coplanar_footprints` of the
//      face's plane: the facets of gently curved panels become one face, so their facet
//      edges are no longer predicted as internal edges, while creases and the facets
//      that turn a silhouette (wheels, rounded noses) remain.
// The model frame is kept (vertices only move by the simplification's error).
#pragma once

#include <algorithm>

#include <cstddef>

#include "model/model.h"

namespace mv {

struct ReductionOptions {
  // The footprint: the size of one sensor pixel at the working range (metres), e.g.
  // range / su of the finest camera. Every other length is a multiple of it.
  double footprint_m = 0.05;
  double tolerance_footprints = 0.25;  // surface deviation allowed by the simplification
  double min_part_footprints = 2.0;    // parts with a bounding-box diagonal below this go
  double coplanar_footprints = 0.1;    // face merge: distance from the face's plane
  double merge_angle_deg = 10.0;       // face merge: normals within this angle
  // A model whose median BREP edge is at least this many footprints long is already at
  // the sensor's granularity (the built-in vehicles at their ranges) and is returned as
  // it is: reducing it only perturbs what the sensor resolves. 0 = always reduce.
  double coarse_median_edge_footprints = 1.0;
  // Keep each surface's open borders (and the seams between surfaces) in place during
  // the simplification. Off: CAD meshes users bring are often open along part and UV
  // seams, and locked borders kept most of their triangles (the MAN truck at 150 m:
  // 4,796 of 13,467). Unlocked, the shared-mesh benchmark (seed 1, 60 frames) matched
  // as often (24 against 23) and the sedan took 0.76 s instead of 1.85 s (median).
  bool lock_borders = false;
  // Throws InputError("<reduce>", key, ...) for a footprint <= 0 or non-finite, negative
  // multiples, or a merge angle outside [0, 90).
  void validate() const;
};

struct ReductionReport {
  std::size_t triangles_before = 0, triangles_after = 0;
  std::size_t faces_before = 0, faces_after = 0;
  std::size_t edges_before = 0, edges_after = 0;
  std::size_t parts_dropped = 0;  // connected pieces below min_part_footprints
  double median_edge_m = 0;       // of the input model's BREP edges
  bool reduced = false;           // false: already coarse (coarse_median_edge_footprints) or nothing left
};

// The footprint the matcher reduces to: one pixel of a camera with focal lengths su,
// sv (pixels) at the object's depth (metres, at least 1 m), metres.
inline double pixel_footprint_m(double depth_m, double su, double sv) { return std::max(1.0, depth_m) / std::max(su, sv); }

// The reduced model. A model with nothing left after dropping small parts (a model
// smaller than the footprint) is returned unreduced, so a model never vanishes.
Model reduce_model(const Model& model, const ReductionOptions& options, ReductionReport* report = nullptr);

}  // namespace mv
