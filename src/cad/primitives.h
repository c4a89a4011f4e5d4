// cad/primitives.h
// BRL-CAD primitives (cad/brlcad_db.h) tessellated into closed triangle meshes, to a
// stated tolerance like BRL-CAD's own facetizer (`facetize`, tol.abs / tol.rel /
// tol.norm). Lengths in millimetres, in the primitive's own (database) frame.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "cad/brlcad_db.h"

namespace mv::brlcad {

// How finely curved surfaces are cut. Each curve (a circle or ellipse of radius r, the
// torus's tube, a pipe's bend) gets the fewest segments that meet every tolerance that
// is set (> 0); at least one must be set:
//  - object_relative: the chord's distance from the true surface (sagitta) <=
//    object_relative * the diagonal of the object's bounding box: one absolute
//    tolerance scaled to what is tessellated (the whole object when cad/csg.h evaluates
//    one; when tessellate() is given it unresolved, the solid alone, whose size is then
//    its diameter, unchanged when it is turned). A 10 mm bolt
//    on a truck is not cut as finely as its wheel, as in CAD exporters' "deviation
//    relative to the model size";
//  - absolute_mm: sagitta <= absolute_mm;
//  - relative: sagitta <= relative * r (r: that curve's own radius, its largest for an
//    ellipse), i.e. every curve cut alike whatever its size (BRL-CAD's tol.rel);
//  - normal_deg: adjacent facets' normals differ by <= normal_deg (for an ellipse,
//    sampled at even parameter steps, this holds on the circle of its largest radius).
// Segments per full circle are clamped to [min_segments, max_segments].
struct TessellationTolerance {
  // Default: 5e-5 of the object's size (0.5 mm on a 10 m vehicle) keeps the volume
  // of every primitive kind and each analytic check (a cylinder through a box, a lens,
  // a torus, a pipe bend) well within 0.5%.
  double object_relative = 5e-5;
  double absolute_mm = 0.0;
  double relative = 0.0;
  double normal_deg = 0.0;
  int min_segments = 8;
  int max_segments = 360;
  // Throws InputError("<options>", "tolerance.<key>", ...) for a negative or non-finite
  // value, no tolerance set, or min_segments < 3 or > max_segments.
  void validate() const;
  // These tolerances for an object whose bounding box has this diagonal (mm):
  // object_relative folded into absolute_mm (the tighter of the two) and cleared.
  // A diagonal <= 0 or not finite leaves it unresolved.
  TessellationTolerance resolved(double object_diagonal_mm) const;
  // The coarsest tessellation (min_segments a turn, nothing else set): enough for a
  // solid's bounds, which object_relative is resolved against.
  static TessellationTolerance coarsest();
  // Segments for a full turn of a circle of radius r (mm) under these tolerances;
  // object_relative must be resolved first (it is ignored here).
  int segments_for_radius(double r_mm) const;
};

// A triangle mesh, closed and consistently oriented: every triangle counter-clockwise
// seen from outside, every edge shared by exactly two triangles in opposite directions.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> positions;  // mm
  std::vector<std::array<int, 3>> triangles;
};

// Tessellates one primitive; an unresolved object_relative is taken relative to this
// solid's own size. A half-space (infinite) is cut to the box `bounds` (mm,
// the finite solids it is combined with, padded) and comes out as a closed convex
// polyhedron; other kinds ignore `bounds`. Degenerate ARB forms (repeated vertices:
// ARB4-ARB7) come out closed, without zero-area triangles. Throws
// InputError(name, ...) for a primitive that encloses no volume (zero-length axes, a
// flat ARB, an arbn whose planes bound nothing, a pipe with fewer than two points or
// an inner diameter >= the outer).
TriangleMesh tessellate(const Solid& solid, const TessellationTolerance& tolerance,
                        const Eigen::AlignedBox3d& bounds);

// A tgc hollowed by a coaxial bore of the same extent (csg.cc's short cut for `outer -
// inner`, a tube): the bore's radius is base_fraction of the tgc's at its base and
// top_fraction at its top, both in (0, 1). The end annuli are strips between the two
// rings, so nothing of the tube lies flush with another face. Throws like tessellate();
// an unresolved object_relative is taken relative to the tgc's size.
TriangleMesh tessellate_bored(const Solid& solid, double base_fraction, double top_fraction,
                              const TessellationTolerance& tolerance);

// Signed volume (mm^3; positive when oriented outward) and a check that every edge is
// shared by exactly two triangles in opposite directions: for tests and reports.
double mesh_volume(const TriangleMesh& mesh);
bool is_closed_and_oriented(const TriangleMesh& mesh);

}  // namespace mv::brlcad
