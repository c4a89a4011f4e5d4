// cad/csg.h
// Evaluating a BRL-CAD object's boolean trees (cad/brlcad_db.h) into one closed
// triangle mesh per region, with CGAL's corefinement (Polygon_mesh_processing) on
// exact-construction arithmetic, so the coincident faces CSG descriptions are full of
// (a hole cut flush with a plate, two plates sharing a face) are resolved exactly
// rather than by tolerance. Lengths in millimetres, in the frame of the object
// evaluated (its own database frame).
//
// Semantics, as BRL-CAD's (documented in docs/brlcad.md):
//  - Walking down from the object, every region met is one part; the boolean tree
//    below it, with any combinations and regions nested inside it, is its solid.
//  - Above region level, a union keeps both sides' regions; `A - B` and `A + B`
//    subtract B from (intersect B with) every region of A (B evaluated as one solid).
//  - Air regions (aircode != 0: spaces such as a crew compartment) are skipped.
//  - A solid reached above any region (a group holding a bare solid) is its own part.
//  - Placement matrices compose down the tree: x_in_object = M_1 M_2 ... x_in_solid.
//  - A half-space is cut to the region's finite solids' bounds (padded by 10%).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "cad/brlcad_db.h"
#include "cad/primitives.h"

namespace mv::brlcad {

struct CsgOptions {
  TessellationTolerance tolerance;
  // Refuse objects whose trees expand (through instancing) to more solid leaves than
  // this, or regions deeper than max_depth: a hostile file cannot blow up time or memory.
  std::size_t max_leaf_instances = 200000;
  std::size_t max_depth = 10000;
  std::size_t max_triangles = 10000000;  // over all regions, before booleans
  int threads = 0;  // regions evaluated in parallel; 0 = all cores
  // Regions are evaluated in worker processes (cad/csg_workers.h): a region whose
  // booleans take longer than region_seconds, crash the geometry kernel or pass
  // worker_memory_mb is evaluated without its booleans (operands kept, as for a boolean
  // that fails) and says why in RegionMesh::failure. False: in this process, with no
  // such guard (for callers that cannot fork).
  bool isolate = true;
  double region_seconds = 30;
  std::size_t worker_memory_mb = 4096;  // address space a worker may add to its parent's; 0 = no limit
  void validate() const;  // throws InputError("<options>", "csg.<key>", ...)
};

// One region (or a bare solid above region level) evaluated.
struct RegionMesh {
  std::string name;            // the region's (or solid's) name in the database
  std::string path;            // names from the object down to it, '/'-separated
  const Combination* region = nullptr;  // null for a bare solid
  TriangleMesh mesh;           // mm, object frame; empty when the booleans leave nothing
  std::size_t triangles_tessellated = 0;  // the leaves' triangles before the booleans
  int booleans = 0;            // corefinements run (disjoint operands are decided without one)
  int booleans_skipped = 0;    // booleans decided by disjoint bounds
  int booleans_failed = 0;     // corefinements CGAL could not do (operand kept as it was)
  bool closed = true;          // is_closed_and_oriented(mesh)
  std::string failure;         // why its booleans were abandoned (timed out, crashed); empty when not
};

struct CsgReport {
  std::size_t regions = 0, empty_regions = 0;
  std::size_t solids_tessellated = 0, triangles_tessellated = 0;
  std::size_t booleans = 0, booleans_skipped = 0, booleans_failed = 0;
  std::size_t triangles = 0;      // over the regions' meshes
  std::size_t open_regions = 0;   // regions whose mesh is not closed
  std::size_t abandoned_regions = 0;  // regions evaluated without their booleans (RegionMesh::failure)
  // Region instances reached from more than one of the objects evaluated together, at
  // the same placement (a database's tops often share parts: the M35's cab.g is also in
  // all.g): evaluated and returned once.
  std::size_t duplicate_regions = 0;
  std::vector<std::string> abandoned;  // "<region>: <why>" for each of them
  CsgReport& operator+=(const CsgReport& o);  // field by field: several objects' reports
};

// Evaluates `objects` (solids or combinations of `db`) together: their regions, in
// order, each region instance once (a region reached from two of the objects with the
// same placement is the same solid; the first object's path names it). The limits
// of `options` are on all of them. Throws InputError(path, ...) naming the object
// when it does not exist, expands past the limits, or a primitive is degenerate (the
// solid named).
std::vector<RegionMesh> evaluate_objects(const Database& db, const std::vector<std::string>& objects,
                                         const CsgOptions& options, const std::string& path,
                                         CsgReport* report = nullptr);
inline std::vector<RegionMesh> evaluate_object(const Database& db, const std::string& object,
                                               const CsgOptions& options, const std::string& path,
                                               CsgReport* report = nullptr) {
  return evaluate_objects(db, {object}, options, path, report);
}

}  // namespace mv::brlcad
