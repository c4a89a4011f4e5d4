// BRL-CAD databases as models: regions become named parts with materials, units and
// axes convert like a mesh's, objects are chosen, the shared databases import closed.
#include "cad/brlcad_model.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "geometry/error.h"

namespace mv {
namespace {

namespace fs = std::filesystem;

// A two-region database: a 4000 x 2000 x 1000 mm "hull.r" (red) on z = 0..1000 and a
// "wheel.r" torus; the group "vehicle" holds both, "spare" is a second top.
const char* kDatabase =
    "title {two parts}\n"
    "units mm\n"
    "put {hull.s} arb8 V1 {0 0 0} V2 {4000 0 0} V3 {4000 2000 0} V4 {0 2000 0} V5 {0 0 1000} V6 {4000 0 1000} "
    "V7 {4000 2000 1000} V8 {0 2000 1000}\n"
    "put {wheel.s} tor V {1000 -100 400} H {0 1 0} r_a 300 r_h 100\n"
    "put {hull.r} comb region yes tree {l hull.s}\n"
    "attr set {hull.r} {region} {R} {region_id} {1001} {rgb} {255/0/0}\n"
    "put {wheel.r} comb region yes tree {l wheel.s}\n"
    "attr set {wheel.r} {region} {R} {region_id} {1002}\n"
    "put {vehicle} comb region no tree {u {l hull.r} {l wheel.r}}\n"
    "put {spare.s} ell V {9000 0 500} A {100 0 0} B {0 100 0} C {0 0 100}\n"
    "put {spare} comb region yes tree {l spare.s}\n";

struct TempFile {
  fs::path path;
  explicit TempFile(const std::string& text, const std::string& name = "db.asc") {
    path = fs::temp_directory_path() / ("mv_brlcad_" + std::to_string(::getpid()) + "_" + name);
    std::ofstream(path) << text;
  }
  ~TempFile() { fs::remove(path); }
};

const Surface* surface(const Model& m, const std::string& name) {
  for (const Surface& s : m.surfaces)
    if (s.name == name) return &s;
  return nullptr;
}

TEST(BrlcadModel, RegionsBecomeNamedPartsInMetresWithZUp) {
  TempFile f(kDatabase);
  ImportOptions o = import_defaults_for(f.path.string());
  o.object = "vehicle";
  BrlcadImportReport report;
  const Model m = import_brlcad(f.path.string(), o, {}, &report);
  ASSERT_EQ(m.surfaces.size(), 2u);
  ASSERT_NE(surface(m, "hull.r"), nullptr);
  ASSERT_NE(surface(m, "wheel.r"), nullptr);
  // BRL-CAD x (4000 mm) is the model's forward x, z up (1000 mm) its y, y its -z.
  EXPECT_NEAR(m.bbox_min().x(), 0.0, 1e-9);
  EXPECT_NEAR(m.bbox_max().x(), 4.0, 1e-9);
  EXPECT_NEAR(m.bbox_min().y(), 0.0, 1e-9);
  EXPECT_NEAR(m.bbox_max().y(), 1.0, 1e-9);
  EXPECT_NEAR(m.bbox_max().z(), 0.1 + 0.1, 1e-3);  // the wheel's tube reaches y = -200 mm -> z = +0.2 m
  EXPECT_NEAR(m.bbox_min().z(), -2.0, 1e-9);
  EXPECT_EQ(report.csg.regions, 2u);
  EXPECT_EQ(report.csg.open_regions, 0u);
  EXPECT_EQ(report.objects, std::vector<std::string>{"vehicle"});
}

TEST(BrlcadModel, ColourAndThermalRoleFollowTheRegion) {
  TempFile f(kDatabase);
  ImportOptions o = import_defaults_for(f.path.string());
  o.object = "vehicle";
  const Model m = import_brlcad(f.path.string(), o);
  const Surface* hull = surface(m, "hull.r");
  const Surface* wheel = surface(m, "wheel.r");
  ASSERT_TRUE(hull && wheel);
  // rgb 255/0/0 is linear (1, 0, 0); the wheel has no colour: olive paint's albedo.
  EXPECT_DOUBLE_EQ(hull->material.albedo.x(), 1.0);
  EXPECT_DOUBLE_EQ(hull->material.albedo.y(), 0.0);
  EXPECT_EQ(hull->material.thermal_role, ThermalRole::passive);
  EXPECT_EQ(wheel->material.thermal_role, ThermalRole::running_gear);
  EXPECT_EQ(wheel->material.albedo, typical_material(ThermalRole::running_gear).albedo);
  EXPECT_GT(wheel->material.internal_heat_k, 0.0);
}

TEST(BrlcadModel, SrgbColoursAreLinearised) {
  brlcad::Database db;
  brlcad::Combination c;
  c.region = true;
  c.rgb = std::array<unsigned char, 3>{128, 64, 255};
  const Material m = region_material(db, &c, "cab/door.r");
  EXPECT_NEAR(m.albedo.x(), std::pow((128 / 255.0 + 0.055) / 1.055, 2.4), 1e-12);  // 0.2158
  EXPECT_NEAR(m.albedo.y(), std::pow((64 / 255.0 + 0.055) / 1.055, 2.4), 1e-12);
  EXPECT_DOUBLE_EQ(m.albedo.z(), 1.0);
  c.shader = "glass";
  EXPECT_EQ(region_material(db, &c, "cab/r12").thermal_role, ThermalRole::glass);
  EXPECT_EQ(region_material(db, nullptr, "all/power.train/r7").thermal_role, ThermalRole::engine);
  EXPECT_EQ(region_material(db, nullptr, "all/Exhaust_pipe").thermal_role, ThermalRole::exhaust);
}

TEST(BrlcadModel, EveryTopByDefaultAndUnknownObjectsNamed) {
  TempFile f(kDatabase);
  const BrlcadSummary s = summarize_brlcad(f.path.string());
  ASSERT_EQ(s.tops.size(), 2u);
  EXPECT_EQ(s.tops[0].name, "spare");
  EXPECT_EQ(s.tops[0].regions, 1u);
  EXPECT_EQ(s.tops[1].name, "vehicle");
  EXPECT_EQ(s.tops[1].regions, 2u);
  EXPECT_EQ(s.regions, 3u);
  const Model all = import_brlcad(f.path.string());
  EXPECT_EQ(all.surfaces.size(), 3u);
  EXPECT_NEAR(all.bbox_max().x(), 9.1, 1e-3);
  ImportOptions o = import_defaults_for(f.path.string());
  o.object = "turret";
  try {
    import_brlcad(f.path.string(), o);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), f.path.string());
    EXPECT_NE(std::string(e.what()).find("no object 'turret'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("spare, vehicle"), std::string::npos) << e.what();
  }
}

TEST(BrlcadModel, LoadModelFileDispatchesByExtension) {
  TempFile f(kDatabase, "vehicle.ASC");
  EXPECT_TRUE(is_brlcad_database(f.path.string()));
  const ImportOptions d = import_defaults_for(f.path.string());
  EXPECT_EQ(d.up, Axis::pos_z);
  EXPECT_EQ(d.metres_per_unit, 0.001);
  EXPECT_EQ(load_model_file(f.path.string(), d).surfaces.size(), 3u);
  EXPECT_EQ(import_defaults_for("car.obj"), ImportOptions{});
  ImportOptions mesh_with_object;
  mesh_with_object.object = "x";
  EXPECT_THROW(import_model("car.obj", mesh_with_object), InputError);
}

// The second import of the same file, object and options reads the regions the first
// evaluated; another tolerance, another file's bytes or a damaged entry evaluate again.
TEST(BrlcadModel, TheSecondImportReadsTheCache) {
  TempFile f(kDatabase);
  const fs::path cache = fs::temp_directory_path() / ("mv_csg_cache_" + std::to_string(::getpid()));
  fs::remove_all(cache);
  ImportOptions o = import_defaults_for(f.path.string());
  o.brlcad_cache_dir = cache.string();
  BrlcadImportReport first, second, other;
  const Model a = import_brlcad(f.path.string(), o, {}, &first);
  const Model b = import_brlcad(f.path.string(), o, {}, &second);
  EXPECT_EQ(first.objects_from_cache, 0u);
  EXPECT_TRUE(first.cache_problem.empty()) << first.cache_problem;
  EXPECT_EQ(second.objects_from_cache, second.objects.size());
  EXPECT_EQ(a.vertices, b.vertices);
  EXPECT_EQ(a.triangle_count(), b.triangle_count());
  EXPECT_EQ(a.faces.size(), b.faces.size());
  ASSERT_EQ(a.surfaces.size(), b.surfaces.size());
  for (std::size_t i = 0; i < a.surfaces.size(); ++i) {
    EXPECT_EQ(a.surfaces[i].name, b.surfaces[i].name);
    EXPECT_EQ(a.surfaces[i].material.albedo, b.surfaces[i].material.albedo);  // region attributes still apply
  }
  EXPECT_EQ(first.csg.booleans, second.csg.booleans);
  ImportOptions coarse = o;
  coarse.brlcad_tolerance_object_relative = 0.001;
  import_brlcad(f.path.string(), coarse, {}, &other);
  EXPECT_EQ(other.objects_from_cache, 0u);
  // Damage every entry: the next import evaluates again (and rewrites them).
  for (const auto& e : fs::directory_iterator(cache)) fs::resize_file(e.path(), fs::file_size(e.path()) / 2);
  BrlcadImportReport damaged;
  const Model c = import_brlcad(f.path.string(), o, {}, &damaged);
  EXPECT_EQ(damaged.objects_from_cache, 0u);
  EXPECT_EQ(c.vertices, a.vertices);
  fs::remove_all(cache);
}

// Shared databases (../shared/data/brlcad-vehicles) that import in seconds: every
// region closed, no boolean failed, at the size of the real vehicle. The other five
// take from half a minute to many minutes (docs/brlcad.md has the table); they are
// measured there, not in the unit tests.
TEST(BrlcadModel, SharedDatabasesImportClosed) {
  const fs::path dir = fs::path(MODELVIEW_SHARED_DIR) / "data" / "brlcad-vehicles";
  if (!fs::exists(dir)) GTEST_SKIP() << dir << " is absent";
  for (const char* name : {"ktank", "truck"}) {
    SCOPED_TRACE(name);
    const std::string path = (dir / (std::string(name) + ".asc")).string();
    BrlcadImportReport report;
    ImportOptions o = import_defaults_for(path);
    o.brlcad_cache_dir.clear();  // the evaluation is under test, not the cache
    brlcad::CsgOptions csg;
    csg.region_seconds = 600;  // nor the time limit (sanitizer builds on a busy machine run 10x slower)
    const Model m = import_brlcad(path, o, csg, &report);
    EXPECT_GT(m.surfaces.size(), 0u);
    EXPECT_EQ(report.csg.booleans_failed, 0u);
    EXPECT_EQ(report.csg.open_regions, 0u);
    const Eigen::Vector3d size = m.size();
    EXPECT_GT(size.maxCoeff(), 0.3);
    EXPECT_LT(size.maxCoeff(), 30.0);
    // Parts: the file's regions less the empty ones and the air regions (aircode != 0),
    // plus the bare solids among the tops: ktank 120 - 3 - 5, truck 179 - 35 - 0 + 2
    // (its tops s165 and s177 are solids); counted with awk over the C records.
    EXPECT_EQ(report.csg.regions, std::string(name) == "ktank" ? 112u : 146u);
  }
}

}  // namespace
}  // namespace mv
