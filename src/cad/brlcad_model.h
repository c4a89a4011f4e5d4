// cad/brlcad_model.h
// BRL-CAD databases (.asc) as ModelView models: the chosen objects' regions evaluated
// (cad/csg.h), each region one named part (Surface) with a material derived from its
// attributes, then the same BREP as a mesh import (model/import.h build_brep): units
// and axes converted, coplanar triangles merged into faces.
// Region -> material (docs/brlcad.md):
//  - albedo: the region's colour (its rgb, else the v4 colour table's entry for its
//    region_id), sRGB to linear; none: olive paint (model.h typical_material);
//  - thermal role, from the shader and the names on the region's path (object, groups,
//    region; case-insensitive): shader glass or glass|window|windshield|windscreen|lens
//    -> glass; exhaust|muffler|tailpipe -> exhaust; engine|motor|radiator|power.train
//    -> engine; wheel|tire|tyre|track|sprocket|idler|roadwheel|suspension|axle -> running
//    gear; else passive. The role sets emissivity and internal heat (typical_material).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "cad/brlcad_db.h"
#include "cad/csg.h"
#include "model/import.h"
#include "model/model.h"

namespace mv {

struct BrlcadImportReport {
  std::vector<std::string> objects;  // what was imported
  std::size_t objects_from_cache = 0;  // of them, read from ImportOptions::brlcad_cache_dir (all or none: they are cached together)
  std::string cache_problem;           // why an evaluated object could not be cached ("" if it was)
  brlcad::CsgReport csg;
  ImportReport brep;
};

// Imports `options.object` (empty: every top-level object) of the database at `path`.
// Axes and units as ImportOptions says (import_defaults_for(path): BRL-CAD's mm, +z
// up); the tessellation tolerance comes from options.brlcad_tolerance_* (replacing
// csg.tolerance), the rest of the evaluation from `csg`. Each object's evaluated regions are kept in
// options.brlcad_cache_dir (cad/csg_cache.h) and read from there by the next import of
// the same file, object and options; a cache that cannot be written is reported
// (BrlcadImportReport::cache_problem), never an error.
// Throws InputError(path, ...) for a file that cannot be read or parsed, an unknown
// object, degenerate solids, or an object that leaves no solid at all.
Model import_brlcad(const std::string& path, const ImportOptions& options = import_defaults_for("x.asc"),
                    const brlcad::CsgOptions& csg = {}, BrlcadImportReport* report = nullptr);

// What `modelview info` shows of a database without evaluating it.
struct BrlcadSummary {
  std::string title;
  int format_version = 0;
  std::size_t solids = 0, combinations = 0, regions = 0;
  struct Top {
    std::string name;
    std::size_t regions = 0;  // regions reachable from it
  };
  std::vector<Top> tops;
};
BrlcadSummary summarize_brlcad(const std::string& path);

// The part material of a region (header comment), `names` its path from the object.
Material region_material(const brlcad::Database& db, const brlcad::Combination* region, const std::string& names);

// Any model file: a BRL-CAD database by its extension (import_brlcad), else a mesh
// through assimp (import_model).
Model load_model_file(const std::string& path, const ImportOptions& options);

}  // namespace mv
