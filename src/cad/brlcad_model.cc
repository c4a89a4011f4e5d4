#include "cad/brlcad_model.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <optional>
#include <set>
#include <utility>

#include "cad/csg_cache.h"
#include "geometry/error.h"
#include "geometry/file_io.h"

namespace mv {
namespace {

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool mentions(const std::string& names, std::initializer_list<const char*> words) {
  return std::any_of(words.begin(), words.end(), [&](const char* w) { return names.find(w) != std::string::npos; });
}

double srgb_to_linear(unsigned char c) {
  const double x = c / 255.0;
  return x <= 0.04045 ? x / 12.92 : std::pow((x + 0.055) / 1.055, 2.4);
}

// The regions reachable from `object`, counted without evaluating (each distinct
// region once, however often it is instanced).
std::size_t count_regions(const brlcad::Database& db, const std::string& object) {
  std::set<std::string> seen_combinations, regions;
  std::vector<const brlcad::Tree*> stack;
  auto visit = [&](const std::string& name) {
    const auto c = db.combinations.find(name);
    if (c == db.combinations.end() || !seen_combinations.insert(name).second) return;
    if (c->second.region) {
      regions.insert(name);
      return;
    }
    if (c->second.tree) stack.push_back(c->second.tree.get());
  };
  visit(object);
  while (!stack.empty()) {
    const brlcad::Tree* t = stack.back();
    stack.pop_back();
    if (t->is_leaf()) {
      visit(t->name);
    } else {
      stack.push_back(t->left.get());
      stack.push_back(t->right.get());
    }
  }
  return regions.size();
}

}  // namespace

Material region_material(const brlcad::Database& db, const brlcad::Combination* region, const std::string& names) {
  const std::string n = lower(names);
  const std::string shader = region ? lower(region->shader) : "";
  ThermalRole role = ThermalRole::passive;
  if (shader.rfind("glass", 0) == 0 || mentions(n, {"glass", "window", "windshield", "windscreen", "lens"}))
    role = ThermalRole::glass;
  else if (mentions(n, {"exhaust", "muffler", "tailpipe"}))
    role = ThermalRole::exhaust;
  else if (mentions(n, {"engine", "motor", "radiator", "power.train", "powertrain"}))
    role = ThermalRole::engine;
  else if (mentions(n, {"wheel", "tire", "tyre", "track", "sprocket", "idler", "suspension", "axle"}))
    role = ThermalRole::running_gear;
  Material m = typical_material(role);
  if (region) {
    if (const auto rgb = db.colour_of(*region))
      m.albedo = Eigen::Vector3d(srgb_to_linear((*rgb)[0]), srgb_to_linear((*rgb)[1]), srgb_to_linear((*rgb)[2]));
  }
  return m;
}

Model import_brlcad(const std::string& path, const ImportOptions& options, const brlcad::CsgOptions& csg_options,
                    BrlcadImportReport* report) {
  if (options.fit_size_m)
    throw InputError(path, "fit_size_m", "fitting to a box is for meshes; a BRL-CAD database keeps its own size");
  brlcad::CsgOptions csg = csg_options;
  csg.tolerance.object_relative = options.brlcad_tolerance_object_relative;
  csg.tolerance.relative = options.brlcad_tolerance_relative;
  csg.tolerance.absolute_mm = options.brlcad_tolerance_absolute_mm;
  csg.tolerance.normal_deg = options.brlcad_tolerance_normal_deg;
  try {
    csg.validate();
  } catch (const InputError& e) {
    throw InputError(path, e.key(), e.problem());
  }
  const Eigen::Matrix3d model_from_source = mv::model_from_source(path, options);
  const std::string bytes = read_file(path);
  const brlcad::Database db = brlcad::parse_asc(bytes, path);
  std::vector<std::string> objects;
  if (!options.object.empty()) {
    if (!db.solids.count(options.object) && !db.combinations.count(options.object))
      throw InputError(path, "object", "no object '" + options.object + "' in the database (its tops: " + [&] {
        std::string s;
        for (const std::string& t : db.tops()) s += (s.empty() ? "" : ", ") + t;
        return s;
      }() + ")");
    objects.push_back(options.object);
  } else {
    objects = db.tops();
  }
  if (objects.empty()) throw InputError(path, "the database holds no objects");

  std::vector<Eigen::Vector3d> positions;
  std::vector<std::array<int, 3>> triangles;
  std::vector<int> triangle_surface;
  std::vector<Surface> surfaces;
  BrlcadImportReport local;
  BrlcadImportReport& r = report ? *report : local;
  r = BrlcadImportReport{};
  r.objects = objects;
  std::vector<brlcad::RegionMesh> regions;
  const std::string key = brlcad::csg_cache_key(bytes, objects, csg);
  std::optional<brlcad::CachedObject> cached;
  if (!options.brlcad_cache_dir.empty()) cached = brlcad::load_cached_object(options.brlcad_cache_dir, key, db);
  if (cached) {
    regions = std::move(cached->regions);
    r.csg = std::move(cached->report);
    r.objects_from_cache = objects.size();
  } else {
    regions = brlcad::evaluate_objects(db, objects, csg, path, &r.csg);
    if (!options.brlcad_cache_dir.empty())
      r.cache_problem = brlcad::store_cached_object(options.brlcad_cache_dir, key, regions, r.csg);
  }
  for (const brlcad::RegionMesh& region : regions) {
    if (region.mesh.triangles.empty()) continue;
    const int surface = static_cast<int>(surfaces.size());
    surfaces.push_back({region.name, region_material(db, region.region, region.path)});
    const int base = static_cast<int>(positions.size());
    for (const Eigen::Vector3d& p : region.mesh.positions) positions.push_back(model_from_source * p);
    for (const auto& t : region.mesh.triangles) {
      triangles.push_back({base + t[0], base + t[1], base + t[2]});
      triangle_surface.push_back(surface);
    }
  }
  if (triangles.empty()) throw InputError(path, "the imported objects leave no solid (every region is empty)");
  Model model;
  try {
    model = build_brep(std::filesystem::path(path).stem().string(), positions, triangles, triangle_surface,
                       std::move(surfaces), options, &r.brep);
  } catch (const InputError& e) {
    throw InputError(path, e.key(), e.problem());
  }
  if (options.recentre) recentre(model);
  return model;
}

BrlcadSummary summarize_brlcad(const std::string& path) {
  const brlcad::Database db = brlcad::read_asc(path);
  BrlcadSummary s;
  s.title = db.title;
  s.format_version = db.format_version;
  s.solids = db.solids.size();
  s.combinations = db.combinations.size();
  for (const auto& [name, c] : db.combinations) s.regions += c.region;
  for (const std::string& t : db.tops()) s.tops.push_back({t, count_regions(db, t)});
  return s;
}

Model load_model_file(const std::string& path, const ImportOptions& options) {
  return is_brlcad_database(path) ? import_brlcad(path, options) : import_model(path, options);
}

}  // namespace mv
