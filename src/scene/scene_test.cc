#include "scene/scene.h"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <numbers>

#include "geometry/error.h"
#include "geometry/fort_carson.h"
#include "sensor/image.h"

namespace mv {
namespace {
namespace fs = std::filesystem;

constexpr double kDeg = std::numbers::pi / 180.0;

// A per-test scratch folder, removed afterwards.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = fs::temp_directory_path() / ("mv_scene_test_" + std::string(info->test_suite_name()) + "_" + info->name() +
                                         "_" + std::to_string(::getpid()));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::string write(const std::string& name, const std::string& text) const {
    std::ofstream(file(name), std::ios::binary) << text;
    return file(name);
  }

 private:
  fs::path path_;
};

// The smallest valid scene; the error tests each break one thing in it.
const std::string kValid = R"(modelview_scene: 1
rig:
  mode: constrained
  platform_from_world: {translation: [0, 0, 100]}
sensors:
  - name: color
    kind: color
    intrinsics: {su: 978, sv: 947, tu: 345, tv: 227.8, width: 720, height: 480}
  - name: ladar
    kind: range
    intrinsics: {su: 440, sv: 400, tu: 59.5, tv: 11.5, width: 120, height: 24}
    sensor_from_platform: {translation: [0.2, 0.15, 0]}
models:
  - name: apc
    source: builtin:apc
)";

std::string replaced(std::string text, const std::string& from, const std::string& to) {
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test setup: '" << from << "' not in the scene text";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// Parses `text` expecting an InputError naming test.yaml, `key` and a problem containing `words`.
void expect_error(const std::string& text, const std::string& key, const std::string& words) {
  try {
    parse_scene(text, "dir/test.yaml");
    ADD_FAILURE() << "no error for key " << key;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "dir/test.yaml");
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(e.problem().find(words), std::string::npos) << "problem: " << e.problem() << "\nexpected: " << words;
  }
}

void expect_load_error(const std::string& path, const std::string& key, const std::string& words) {
  try {
    load_scene(path);
    ADD_FAILURE() << "no error loading " << path;
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.key(), key) << e.what();
    EXPECT_NE(e.problem().find(words), std::string::npos) << "problem: " << e.problem();
  }
}

void expect_pose_near(const Rigid3& a, const Rigid3& b, double tol, const std::string& what) {
  EXPECT_LE((a.translation - b.translation).cwiseAbs().maxCoeff(), tol) << what;
  EXPECT_LE((a.rotation.coeffs() - b.rotation.coeffs()).cwiseAbs().maxCoeff(), tol) << what;
}

void expect_scenes_equal(const Scene& a, const Scene& b, double tol) {
  EXPECT_EQ(a.rig_mode, b.rig_mode);
  expect_pose_near(a.platform_from_world, b.platform_from_world, tol, "platform_from_world");
  ASSERT_EQ(a.sensors.size(), b.sensors.size());
  for (std::size_t i = 0; i < a.sensors.size(); ++i) {
    const SensorEntry &x = a.sensors[i], &y = b.sensors[i];
    EXPECT_EQ(x.sensor.name, y.sensor.name);
    EXPECT_EQ(x.sensor.kind, y.sensor.kind);
    EXPECT_EQ(x.sensor.pinhole(), y.sensor.pinhole()) << x.sensor.name;  // exact, incl. distortion
    expect_pose_near(x.sensor.sensor_from_platform, y.sensor.sensor_from_platform, tol, x.sensor.name);
    EXPECT_EQ(x.data_file, y.data_file);
    EXPECT_EQ(x.range_units, y.range_units) << x.sensor.name;
  }
  ASSERT_EQ(a.models.size(), b.models.size());
  for (std::size_t i = 0; i < a.models.size(); ++i) {
    EXPECT_EQ(a.models[i].name, b.models[i].name);
    EXPECT_EQ(a.models[i].source, b.models[i].source);
    EXPECT_EQ(a.models[i].import, b.models[i].import);
    expect_pose_near(a.models[i].world_from_model, b.models[i].world_from_model, tol, a.models[i].name);
  }
  ASSERT_EQ(a.truth.has_value(), b.truth.has_value());
  if (a.truth) {
    expect_pose_near(a.truth->platform_from_world, b.truth->platform_from_world, tol, "truth.platform_from_world");
    ASSERT_EQ(a.truth->sensor_from_platform.size(), b.truth->sensor_from_platform.size());
    for (const auto& [name, pose] : a.truth->sensor_from_platform) {
      ASSERT_TRUE(b.truth->sensor_from_platform.count(name)) << name;
      expect_pose_near(pose, b.truth->sensor_from_platform.at(name), tol, "truth " + name);
    }
    ASSERT_EQ(a.truth->world_from_model.size(), b.truth->world_from_model.size());
    for (std::size_t i = 0; i < a.truth->world_from_model.size(); ++i)
      expect_pose_near(a.truth->world_from_model[i], b.truth->world_from_model[i], tol, "truth model");
  }
}

// Built field by field: GCC 12 warns falsely (-Wmaybe-uninitialized) on nested braces here.
SensorEntry entry(const std::string& name, SensorKind kind, const Pinhole& k, const Rigid3& mount,
                  const std::string& data, const RangeUnits& units) {
  SensorEntry e;
  e.sensor.name = name;
  e.sensor.kind = kind;
  e.sensor.model = k;
  e.sensor.sensor_from_platform = mount;
  e.data_file = data;
  e.range_units = units;
  return e;
}

// A scene that uses every field, with awkward numbers (thirds, tiny and huge values).
Scene rich_scene(const TempDir& dir) {
  Scene s;
  s.path = dir.file("rich.yaml");
  s.rig_mode = RigMode::full;
  s.platform_from_world = {rotation_from_heading_pitch_roll(0.3, -0.1, 1.0 / 3.0), {1.0 / 3.0, -2e-9, 123.456789012345}};
  Pinhole color = fort_carson::color();
  color.distortion = {-0.2, 0.05, 1e-4, -3e-5, 1.0 / 7.0};
  Pinhole flir = fort_carson::flir();
  flir.su = 580.0 + 1.0 / 3.0;
  s.sensors.push_back(entry("color", SensorKind::color, color, Rigid3::identity(), "images/color.png", {}));
  s.sensors.push_back(entry("flir cam", SensorKind::thermal, flir,
                            {rotation_from_heading_pitch_roll(0.01, 0.02, -0.03), {-0.25, 0.01, 0.05}}, "flir.png", {}));
  RangeUnits mm;
  mm.encoding = RangeUnits::Encoding::millimetres;
  mm.max_range_m = 65.535;
  mm.max_raw = 65535;
  RangeUnits odd;
  odd.max_range_m = 1.0 / 3.0 * 1000;
  odd.max_raw = 1023;
  s.sensors.push_back(
      entry("ladar", SensorKind::range, fort_carson::ladar(), Rigid3::from_translation({0.2, 0.15, 0}), "ladar.png", mm));
  s.sensors.push_back(entry("lidar2", SensorKind::range, fort_carson::ladar(), Rigid3::identity(), "", odd));
  ImportOptions chrono;
  chrono.up = Axis::pos_z;
  chrono.forward = Axis::neg_x;
  chrono.metres_per_unit = 0.0254;
  chrono.merge_angle_deg = 2.5;
  chrono.coplanar_tolerance_m = 2e-3;
  chrono.weld_tolerance_m = 1e-6;
  s.models.push_back({"apc", "builtin:apc", {}, {rotation_from_heading_pitch_roll(2.0, 0, 0), {0, 0, 0}}});
  s.models.push_back({"tank #2", "meshes/tank.obj", chrono, {Eigen::Quaterniond(0.5, 0.5, -0.5, 0.5), {10, -1.25, 3}}});
  GroundTruth t;
  t.platform_from_world = {rotation_from_heading_pitch_roll(0.31, -0.09, 0.0), {0.5, 0.25, 101}};
  t.sensor_from_platform["flir cam"] = Rigid3::from_translation({-0.26, 0.011, 0});
  t.sensor_from_platform["ladar"] = Rigid3::from_translation({0.21, 0.149, 0});
  t.world_from_model = {Rigid3::identity(), {rotation_from_heading_pitch_roll(-1, 0.1, 0.2), {9.5, -1, 3.5}}};
  s.truth = t;
  // Files load_scene checks for.
  fs::create_directories(dir.file("images"));
  fs::create_directories(dir.file("meshes"));
  for (const char* f : {"images/color.png", "flir.png", "ladar.png", "meshes/tank.obj"}) dir.write(f, "x");
  return s;
}

TEST(Scene, RoundTripLoadSaveLoadIsIdentity) {
  TempDir dir;
  const Scene original = rich_scene(dir);
  save_scene(original, original.path);
  const Scene once = load_scene(original.path);
  EXPECT_EQ(once.path, original.path);
  expect_scenes_equal(original, once, 1e-15);
  const std::string again = dir.file("again.yaml");
  save_scene(once, again);
  const Scene twice = load_scene(again);
  expect_scenes_equal(once, twice, 0.0);  // written numbers read back exactly
  EXPECT_EQ(to_yaml(once), to_yaml(twice));
}

TEST(Scene, DefaultSceneRoundTripsThroughText) {
  const Scene d = default_scene();
  expect_scenes_equal(d, parse_scene(to_yaml(d), "x.yaml"), 1e-15);
}

TEST(Scene, DefaultSceneIsFortCarsonRigWithApcAt100m) {
  const Scene d = default_scene();
  EXPECT_EQ(d.path, "");
  ASSERT_EQ(d.sensors.size(), 3u);
  EXPECT_EQ(d.sensors[0].sensor.name, "color");
  EXPECT_EQ(d.sensors[0].sensor.pinhole(), fort_carson::color());
  EXPECT_EQ(d.sensors[1].sensor.kind, SensorKind::thermal);
  EXPECT_EQ(d.sensors[2].sensor.pinhole(), fort_carson::ladar());
  EXPECT_NEAR(d.sensors[2].range_units.max_range_m, 1074 * 0.3048, 1e-12);
  for (const auto& s : d.sensors) EXPECT_TRUE(s.data_file.empty());
  ASSERT_EQ(d.models.size(), 1u);
  EXPECT_EQ(d.models[0].source, "builtin:apc");
  // The model origin is 100 m from the platform origin, and ahead of it (+Z).
  const Eigen::Vector3d origin_in_platform = d.platform_from_world * Eigen::Vector3d::Zero();
  EXPECT_NEAR(origin_in_platform.norm(), 100.0, 1e-9);
  EXPECT_GT(origin_in_platform.z(), 99.0);
  // Looking down: world up (+y) tilts toward the sensor (-Z) by the depression angle.
  const Eigen::Vector3d up_in_platform = d.platform_from_world.rotate(Eigen::Vector3d::UnitY());
  EXPECT_NEAR(std::asin(-up_in_platform.z()), 5.0 * kDeg, 1e-9);
  EXPECT_FALSE(d.truth.has_value());
  EXPECT_EQ(d.rig().sensors().size(), 3u);
}

TEST(Scene, PresetFortCarsonIsDefaultAndUnknownPresetIsAnInputError) {
  expect_scenes_equal(preset_scene("fort-carson"), default_scene(), 0.0);
  try {
    preset_scene("fort-collins");
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "<preset>");
    EXPECT_NE(e.problem().find("fort-collins"), std::string::npos);
    EXPECT_NE(e.problem().find("known: fort-carson"), std::string::npos);
  }
}

TEST(Scene, ExampleFileLoadsAndMatchesTable1) {
  const std::string path = std::string(MODELVIEW_SOURCE_DIR) + "/data/scenes/fort-carson.yaml";
  const Scene s = load_scene(path);
  ASSERT_EQ(s.sensors.size(), 3u);
  EXPECT_EQ(s.sensors[0].sensor.pinhole(), fort_carson::color());
  EXPECT_EQ(s.sensors[1].sensor.pinhole(), fort_carson::flir());
  EXPECT_EQ(s.sensors[2].sensor.pinhole(), fort_carson::ladar());
  const Rig rig = s.rig();
  const Rig expected = fort_carson_rig();
  for (std::size_t i = 0; i < 3; ++i)
    expect_pose_near(rig.sensor(i).sensor_from_platform, expected.sensor(i).sensor_from_platform, 0, "mounting");
  // The example writes the pose as the default's; heading/pitch/roll given in degrees
  // in the file must agree with the default scene to the printed precision.
  expect_pose_near(s.platform_from_world, default_scene().platform_from_world, 1e-12, "platform_from_world");
  EXPECT_EQ(s.sensors[2].range_units, RangeUnits{});
  ASSERT_TRUE(s.truth.has_value());
  ASSERT_EQ(s.truth->world_from_model.size(), s.models.size());
  const SceneData data = load_scene_data(s);
  ASSERT_EQ(data.models.size(), 1u);
  EXPECT_GT(data.models[0].faces.size(), 0u);
}

TEST(Scene, DocumentedCompleteExampleParses) {
  std::ifstream in(std::string(MODELVIEW_SOURCE_DIR) + "/docs/scene-format.md");
  std::ostringstream doc;
  doc << in.rdbuf();
  const std::string text = doc.str();
  const auto start = text.find("```yaml\n", text.find("## Complete example"));
  ASSERT_NE(start, std::string::npos);
  const auto end = text.find("```", start + 8);
  const Scene s = parse_scene(text.substr(start + 8, end - start - 8), "docs/scene-format.md");
  ASSERT_EQ(s.sensors.size(), 3u);
  EXPECT_EQ(s.sensors[1].sensor.pinhole().distortion.k1, -0.05);
  EXPECT_EQ(s.sensors[2].range_units, RangeUnits{});
  ASSERT_EQ(s.models.size(), 2u);
  EXPECT_EQ(s.models[1].import.up, Axis::pos_z);
  EXPECT_LT(rotation_angle_between(s.models[1].world_from_model.rotation,
                                   rotation_from_heading_pitch_roll(90 * kDeg, 0, 0)), 1e-15);
  ASSERT_TRUE(s.truth.has_value());
  EXPECT_EQ(s.truth->world_from_model.size(), 2u);
  expect_pose_near(s.platform_from_world, default_scene().platform_from_world, 1e-12, "platform_from_world");
}

// A BRL-CAD source takes the format's conventions (mm, +z up) unless the file says
// otherwise, and an object to import; both survive a write and a read.
TEST(Scene, BrlcadSourceDefaultsAndObjectRoundTrip) {
  const Scene s = parse_scene(replaced(kValid, "source: builtin:apc\n", "source: m35.asc\n    object: cab.g\n"), "a.yaml");
  ASSERT_EQ(s.models.size(), 1u);
  EXPECT_EQ(s.models[0].import.object, "cab.g");
  EXPECT_EQ(s.models[0].import.up, Axis::pos_z);
  EXPECT_EQ(s.models[0].import.forward, Axis::pos_x);
  EXPECT_EQ(s.models[0].import.metres_per_unit, 0.001);
  const Scene back = parse_scene(to_yaml(s), "b.yaml");
  EXPECT_EQ(back.models[0].import, s.models[0].import);
  const Scene given = parse_scene(
      replaced(kValid, "source: builtin:apc\n", "source: m35.asc\n    up: \"+y\"\n    metres_per_unit: 0.0254\n"), "c.yaml");
  EXPECT_EQ(given.models[0].import.up, Axis::pos_y);
  EXPECT_EQ(given.models[0].import.metres_per_unit, 0.0254);
  EXPECT_THROW(parse_scene(replaced(kValid, "source: builtin:apc\n", "source: car.obj\n    object: cab\n"), "d.yaml"),
               InputError);
  // The tessellation tolerance: read, written back when not the default, refused for
  // meshes, and never all unset.
  const Scene coarse = parse_scene(replaced(kValid, "source: builtin:apc\n",
                                            "source: havoc.asc\n    tolerance_relative: 0.01\n"
                                            "    tolerance_absolute_mm: 0.5\n"),
                                   "e.yaml");
  EXPECT_EQ(coarse.models[0].import.brlcad_tolerance_relative, 0.01);
  EXPECT_EQ(coarse.models[0].import.brlcad_tolerance_absolute_mm, 0.5);
  EXPECT_EQ(coarse.models[0].import.brlcad_tolerance_normal_deg, 0.0);
  EXPECT_NE(to_yaml(coarse).find("tolerance_relative: 0.01"), std::string::npos);
  EXPECT_EQ(parse_scene(to_yaml(coarse), "f.yaml").models[0].import, coarse.models[0].import);
  EXPECT_EQ(to_yaml(s).find("tolerance_"), std::string::npos);  // defaults are not written
  EXPECT_THROW(parse_scene(replaced(kValid, "source: builtin:apc\n", "source: car.obj\n    tolerance_relative: 0.01\n"),
                           "g.yaml"),
               InputError);
  EXPECT_THROW(parse_scene(replaced(kValid, "source: builtin:apc\n", "source: m35.asc\n    tolerance_object_relative: 0\n"),
                           "h.yaml"),
               InputError);
  const Scene per_curve = parse_scene(replaced(kValid, "source: builtin:apc\n",
                                               "source: m35.asc\n    tolerance_object_relative: 0\n"
                                               "    tolerance_relative: 0.001\n"),
                                      "h2.yaml");
  EXPECT_EQ(per_curve.models[0].import.brlcad_tolerance_object_relative, 0.0);
  EXPECT_EQ(parse_scene(to_yaml(per_curve), "h3.yaml").models[0].import, per_curve.models[0].import);
  EXPECT_THROW(parse_scene(replaced(kValid, "source: builtin:apc\n", "source: m35.asc\n    tolerance_relative: -1\n"),
                           "i.yaml"),
               InputError);
}

TEST(Scene, HeadingPitchRollDegreesReadAsRotation) {
  const Scene s = parse_scene(
      replaced(kValid, "{translation: [0, 0, 100]}",
               "{translation: [0, 0, 100], rotation: {heading_pitch_roll_deg: [30, -5, 2]}}"),
      "a.yaml");
  const Eigen::Quaterniond expected = rotation_from_heading_pitch_roll(30 * kDeg, -5 * kDeg, 2 * kDeg);
  EXPECT_LT(rotation_angle_between(s.platform_from_world.rotation, expected), 1e-15);
}

// docs/scene-format.md: R = Ry(h) Rz(p) Rx(r) in the model frame (+x nose, +y up, +z
// right). Checked on a hand-written model pose against the axes' images worked out by
// hand and against the three matrices written out.
TEST(Scene, HandWrittenPitchAndRollTurnTheModelAsDocumented) {
  const auto pose_of = [](const std::string& hpr) {
    return parse_scene(replaced(kValid, "source: builtin:apc\n",
                                "source: builtin:apc\n    world_from_model: {rotation: {heading_pitch_roll_deg: " + hpr + "}}\n"),
                       "a.yaml")
        .models.at(0)
        .world_from_model.rotation;
  };
  const double c10 = std::cos(10 * kDeg), s10 = std::sin(10 * kDeg);
  // Pitch 10: the nose rises.
  EXPECT_LT((pose_of("[0, 10, 0]") * Eigen::Vector3d::UnitX() - Eigen::Vector3d(c10, s10, 0)).norm(), 1e-12);
  // Roll 10: the right side goes down.
  EXPECT_LT((pose_of("[0, 0, 10]") * Eigen::Vector3d::UnitZ() - Eigen::Vector3d(0, -s10, c10)).norm(), 1e-12);
  // Heading 90: the nose turns from +x to -z (right-handed about +y).
  EXPECT_LT((pose_of("[90, 0, 0]") * Eigen::Vector3d::UnitX() - Eigen::Vector3d(0, 0, -1)).norm(), 1e-12);
  // All three: the product of the matrices, heading first (outermost).
  const double h = 30 * kDeg, p = 10 * kDeg, r = 5 * kDeg;
  Eigen::Matrix3d ry, rz, rx;
  ry << std::cos(h), 0, std::sin(h), 0, 1, 0, -std::sin(h), 0, std::cos(h);
  rz << std::cos(p), -std::sin(p), 0, std::sin(p), std::cos(p), 0, 0, 0, 1;
  rx << 1, 0, 0, 0, std::cos(r), -std::sin(r), 0, std::sin(r), std::cos(r);
  EXPECT_LT((pose_of("[30, 10, 5]").toRotationMatrix() - ry * rz * rx).norm(), 1e-12);
}

TEST(Scene, ResolveIsRelativeToTheSceneFolder) {
  Scene s;
  s.path = "/data/run1/scene.yaml";
  EXPECT_EQ(s.resolve("img/color.png"), "/data/run1/img/color.png");
  EXPECT_EQ(s.resolve("/abs/x.png"), "/abs/x.png");
  EXPECT_EQ(s.resolve(""), "");
  s.path = "scene.yaml";
  EXPECT_EQ(s.resolve("color.png"), "color.png");
}

TEST(Scene, SavingElsewhereRebasesRelativePaths) {
  TempDir dir;
  const Scene s = rich_scene(dir);
  fs::create_directories(dir.file("sub/deeper"));
  const std::string moved = dir.file("sub/deeper/moved.yaml");
  save_scene(s, moved);
  const Scene m = load_scene(moved);  // would throw if the data files did not resolve
  EXPECT_EQ(m.sensors[0].data_file, "../../images/color.png");
  EXPECT_EQ(fs::weakly_canonical(m.resolve(m.models[1].source)), fs::weakly_canonical(dir.file("meshes/tank.obj")));
  EXPECT_EQ(m.models[0].source, "builtin:apc");
}

TEST(Scene, SaveIntoMissingFolderIsAnInputError) {
  TempDir dir;
  EXPECT_THROW(save_scene(default_scene(), dir.file("no/such/dir/s.yaml")), InputError);
}

// ---- validation ----

TEST(SceneValidation, UnknownKeysAnywhere) {
  expect_error(kValid + "colour: red\n", "colour", "unknown key 'colour'");
  expect_error(replaced(kValid, "su: 440,", "su: 440, focal: 3,"), "sensors[1].intrinsics.focal",
               "unknown key 'focal' (allowed here: su, sv, tu, tv, width, height, distortion)");
  expect_error(replaced(kValid, "[0, 0, 100]}", "[0, 0, 100], rotaton: {}}"), "rig.platform_from_world.rotaton",
               "unknown key");
  expect_error(replaced(kValid, "mode: constrained", "mode: constrained\n  speed: 3"), "rig.speed", "unknown key");
}

TEST(SceneValidation, WrongTypes) {
  expect_error(replaced(kValid, "su: 440", "su: [1, 2]"), "sensors[1].intrinsics.su", "expected a number, got a sequence");
  expect_error(replaced(kValid, "su: 978", "su: fast"), "sensors[0].intrinsics.su", "expected a number, got 'fast'");
  expect_error(replaced(kValid, "su: 978", "su: \"978\""), "sensors[0].intrinsics.su", "expected a number");
  expect_error(replaced(kValid, "width: 120", "width: 120.5"), "sensors[1].intrinsics.width", "expected a whole number");
  expect_error(replaced(kValid, "[0, 0, 100]", "[0, 100]"), "rig.platform_from_world.translation",
               "expected 3 numbers [x, y, z] (metres), got 2 items");
  expect_error(replaced(kValid, "  - name: color\n    kind: color", "  - name: {a: 1}\n    kind: color"),
               "sensors[0].name", "expected a string, got a mapping");
  expect_error("modelview_scene: 1\nrig: {platform_from_world: {}}\nsensors: 3\n", "sensors", "expected a sequence");
  expect_error("- 1\n- 2\n", "", "expected a mapping");
}

TEST(SceneValidation, MissingRequiredKeys) {
  expect_error(replaced(kValid, "sv: 947, ", ""), "sensors[0].intrinsics.sv", "missing required key 'sv'");
  expect_error(replaced(kValid, "    kind: range\n", ""), "sensors[1].kind", "missing required key 'kind'");
  expect_error(replaced(kValid, "    source: builtin:apc\n", ""), "models[0].source", "missing required");
  const std::string no_rig = replaced(kValid, "rig:\n  mode: constrained\n  platform_from_world: {translation: [0, 0, 100]}\n", "");
  expect_error(no_rig, "rig", "missing required key 'rig'");
}

TEST(SceneValidation, NonFiniteAndNonPositiveNumbers) {
  expect_error(replaced(kValid, "su: 978", "su: .nan"), "sensors[0].intrinsics.su", "must be a finite number, got .nan");
  expect_error(replaced(kValid, "su: 978", "su: nan"), "sensors[0].intrinsics.su", "must be a finite number, got nan");
  expect_error(replaced(kValid, "tv: 11.5", "tv: -.inf"), "sensors[1].intrinsics.tv", "must be a finite number");
  expect_error(replaced(kValid, "sv: 400", "sv: -400"), "sensors[1].intrinsics.sv", "must be positive, got -400");
  expect_error(replaced(kValid, "su: 978", "su: 0"), "sensors[0].intrinsics.su", "must be positive");
  expect_error(replaced(kValid, "height: 24", "height: 0"), "sensors[1].intrinsics.height", "must be positive");
  expect_error(replaced(kValid, "width: 720", "width: -720"), "sensors[0].intrinsics.width", "must be positive");
  expect_error(replaced(kValid, "[0, 0, 100]", "[0, .inf, 100]"), "rig.platform_from_world.translation[1]",
               "must be a finite number");
}

TEST(SceneValidation, ErrorsGiveTheLine) {
  // su of the ladar sits on line 11 of kValid.
  expect_error(replaced(kValid, "su: 440", "su: -1"), "sensors[1].intrinsics.su", "(line 11)");
}

TEST(SceneValidation, BadEnumValuesListTheAllowedOnes) {
  expect_error(replaced(kValid, "kind: range", "kind: lidar"), "sensors[1].kind",
               "unknown value 'lidar' (allowed: color, thermal, range)");
  expect_error(replaced(kValid, "mode: constrained", "mode: loose"), "rig.mode", "(allowed: constrained, full)");
  expect_error(replaced(kValid, "source: builtin:apc", "source: builtin:apc\n    up: \"+w\""), "models[0].up",
               "unknown axis '+w' (allowed: +x, -x, +y, -y, +z, -z)");
  expect_error(replaced(kValid, "source: builtin:apc", "source: builtin:apc\n    up: z\n    forward: \"-z\""),
               "models[0].forward", "must be perpendicular to up");
  expect_error(replaced(kValid, "sensor_from_platform:", "range_units: {encoding: inches}\n    sensor_from_platform:"),
               "sensors[1].range_units.encoding", "(allowed: raw_counts, millimetres)");
  expect_error(replaced(kValid, "builtin:apc", "builtin:jeep"), "models[0].source",
               "unknown built-in model 'jeep' (known: builtin:apc");
}

TEST(SceneValidation, DuplicateNamesAndKeys) {
  expect_error(replaced(kValid, "  - name: ladar", "  - name: color"), "sensors[1].name",
               "duplicate sensor name 'color' (also sensors[0])");
  expect_error(kValid + "  - name: apc\n    source: builtin:tank\n", "models[1].name", "duplicate model name 'apc'");
  expect_error(replaced(kValid, "su: 978,", "su: 978, su: 979,"), "sensors[0].intrinsics.su", "appears twice");
}

TEST(SceneValidation, VersionMissingOrUnsupported) {
  expect_error(replaced(kValid, "modelview_scene: 1\n", ""), "modelview_scene", "missing required key 'modelview_scene'");
  expect_error(replaced(kValid, "modelview_scene: 1", "modelview_scene: 3"), "modelview_scene",
               "unsupported version 3 (this program reads versions 1 to 2)");
}

// Version 2: a mesh keeps its file's frame unless `origin: bbox_centre`; version 1 files
// meant the centred frame and are read so; the writer always says which.
TEST(Scene, MeshOriginFollowsTheKeyAndTheVersion) {
  const std::string mesh = replaced(kValid, "source: builtin:apc", "source: truck.obj");
  EXPECT_TRUE(parse_scene(mesh, "a.yaml").models[0].import.recentre) << "version 1: centred";
  const std::string v2 = replaced(mesh, "modelview_scene: 1", "modelview_scene: 2");
  EXPECT_FALSE(parse_scene(v2, "a.yaml").models[0].import.recentre) << "version 2: the file's frame";
  const Scene centred = parse_scene(replaced(v2, "source: truck.obj", "source: truck.obj\n    origin: bbox_centre"), "a.yaml");
  EXPECT_TRUE(centred.models[0].import.recentre);
  EXPECT_NE(to_yaml(centred).find("    origin: bbox_centre\n"), std::string::npos);
  EXPECT_TRUE(parse_scene(to_yaml(centred), "a.yaml").models[0].import.recentre);
  EXPECT_NE(to_yaml(parse_scene(v2, "a.yaml")).find("    origin: file\n"), std::string::npos);
  expect_error(replaced(v2, "source: truck.obj", "source: truck.obj\n    origin: middle"), "models[0].origin",
               "unknown value 'middle' (allowed: file, bbox_centre)");
}

TEST(SceneValidation, YamlSyntaxErrorGivesTheLine) {
  // An unclosed flow mapping on line 8; yaml-cpp notices on line 9.
  expect_error(replaced(kValid, "height: 480}", "height: 480"), "line 9", "YAML syntax error: end of map flow not found");
  // The error key names a line; the exact line is yaml-cpp's (where it noticed).
  try {
    parse_scene("modelview_scene: 1\nrig: [1, 2\n", "t.yaml");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_TRUE(e.key().starts_with("line ")) << e.key();
  }
}

TEST(SceneValidation, RotationsMustBeWellFormed) {
  expect_error(replaced(kValid, "[0, 0, 100]}", "[0, 0, 100], rotation: {quaternion_wxyz: [1, 0, 0, 1]}}"),
               "rig.platform_from_world.rotation.quaternion_wxyz", "unit length");
  expect_error(replaced(kValid, "[0, 0, 100]}",
                        "[0, 0, 100], rotation: {quaternion_wxyz: [1, 0, 0, 0], heading_pitch_roll_deg: [0, 0, 0]}}"),
               "rig.platform_from_world.rotation", "not both");
}

TEST(SceneValidation, ConstrainedRigRejectsRotatedMountings) {
  expect_error(replaced(kValid, "sensor_from_platform: {translation: [0.2, 0.15, 0]}",
                        "sensor_from_platform: {translation: [0.2, 0.15, 0], rotation: {heading_pitch_roll_deg: [5, 0, 0]}}"),
               "sensors[1].sensor_from_platform", "must not rotate");
  // The same mounting is fine for a full rig.
  EXPECT_NO_THROW(parse_scene(
      replaced(replaced(kValid, "mode: constrained", "mode: full"), "sensor_from_platform: {translation: [0.2, 0.15, 0]}",
               "sensor_from_platform: {translation: [0.2, 0.15, 0], rotation: {heading_pitch_roll_deg: [5, 0, 0]}}"),
      "t.yaml"));
}

TEST(SceneValidation, RangeUnitsOnlyOnRangeSensors) {
  expect_error(replaced(kValid, "    kind: color\n", "    kind: color\n    range_units: {max_raw: 10}\n"),
               "sensors[0].range_units", "only to range sensors");
  expect_error(replaced(kValid, "sensor_from_platform:", "range_units: {max_range_ft: 10, max_range_m: 3}\n    sensor_from_platform:"),
               "sensors[1].range_units", "not both");
  const Scene s = parse_scene(
      replaced(kValid, "sensor_from_platform:", "range_units: {max_range_ft: 500, max_raw: 1000}\n    sensor_from_platform:"),
      "t.yaml");
  EXPECT_DOUBLE_EQ(s.sensors[1].range_units.max_range_m, 500 * 0.3048);
  EXPECT_EQ(s.sensors[1].range_units.max_raw, 1000);
}

TEST(SceneValidation, TruthMustMatchTheScene) {
  expect_error(kValid + "truth:\n  platform_from_world: {}\n  sensor_from_platform: {flir: {}}\n",
               "truth.sensor_from_platform.flir", "no sensor called 'flir' (sensors: color, ladar)");
  expect_error(kValid + "truth:\n  platform_from_world: {}\n  world_from_model: [{}, {}]\n", "truth.world_from_model",
               "has 2 poses but the scene has 1 models");
}

TEST(SceneValidation, FileProblems) {
  TempDir dir;
  expect_load_error(dir.file("absent.yaml"), "", "no such file");
  expect_load_error(dir.write("empty.yaml", ""), "", "is empty");
  expect_load_error(dir.write("comments.yaml", "# nothing here\n\n"), "", "is empty");
  expect_load_error(dir.file(""), "", "is a directory");
  // Data files must exist; the key names the sensor.
  const std::string with_data = dir.write("data.yaml", replaced(kValid, "    kind: color\n", "    kind: color\n    data: nope.png\n"));
  expect_load_error(with_data, "sensors[0].data", "nope.png': no such file");
  // parse_scene does not look at files.
  EXPECT_NO_THROW(parse_scene(replaced(kValid, "    kind: color\n", "    kind: color\n    data: nope.png\n"), "x.yaml"));
  const std::string with_mesh = dir.write("mesh.yaml", replaced(kValid, "builtin:apc", "missing.obj"));
  expect_load_error(with_mesh, "models[0].source", "missing.obj': no such file");
  // A truncated file is an error, not a crash.
  expect_load_error(dir.write("cut.yaml", kValid.substr(0, kValid.find("    intrinsics: {su: 440"))), "sensors[1].intrinsics",
                    "missing required key");
}

// ---- data ----

TEST(SceneData, LoadsModelsAndDataWithSizeChecks) {
  TempDir dir;
  save_image(dir.file("color.png"), cv::Mat(480, 720, CV_8UC3, cv::Scalar(10, 20, 30)));
  RangeImage r = RangeImage::no_returns(120, 24);
  r.range_m[5 * 120 + 7] = 100.0f;
  save_range_image(dir.file("ladar.png"), r, RangeUnits{});
  const std::string text = replaced(replaced(kValid, "    kind: color\n", "    kind: color\n    data: color.png\n"),
                                    "    kind: range\n", "    kind: range\n    data: ladar.png\n");
  const Scene s = load_scene(dir.write("s.yaml", text));
  const SceneData d = load_scene_data(s);
  ASSERT_EQ(d.models.size(), 1u);
  EXPECT_EQ(d.models[0].name, "apc");
  EXPECT_GT(d.models[0].edges.size(), 0u);
  ASSERT_TRUE(d.images.count("color"));
  EXPECT_EQ(d.images.at("color").cols, 720);
  EXPECT_EQ(d.images.at("color").at<cv::Vec3b>(3, 3), cv::Vec3b(10, 20, 30));
  ASSERT_TRUE(d.ranges.count("ladar"));
  // 100 m is quantised to a whole raw count of 1074 ft / 4095.
  EXPECT_NEAR(d.ranges.at("ladar").at(7, 5), 100.0, 1074 * 0.3048 / 4095);
  EXPECT_FALSE(d.ranges.at("ladar").has_return(0, 0));
}

TEST(SceneData, ImageSizeDisagreeingWithIntrinsicsIsAnInputError) {
  TempDir dir;
  save_image(dir.file("small.png"), cv::Mat(50, 100, CV_8UC3, cv::Scalar(0, 0, 0)));
  const std::string path = dir.write("s.yaml", replaced(kValid, "    kind: color\n", "    kind: color\n    data: small.png\n"));
  const Scene s = load_scene(path);
  try {
    load_scene_data(s);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), path);
    EXPECT_EQ(e.key(), "sensors[0].data");
    EXPECT_NE(e.problem().find("small.png"), std::string::npos) << e.problem();
    EXPECT_NE(e.problem().find("720x480"), std::string::npos) << e.problem();
  }
}

}  // namespace
}  // namespace mv

namespace mv {
namespace {

// A full rig with a camera and a spinning lidar whose data is a KITTI sweep.
const std::string kLidarScene = R"(modelview_scene: 2
rig:
  mode: full
  platform_from_world: {translation: [0, 0, 20]}
sensors:
  - name: cam2
    kind: color
    intrinsics: {su: 721.5, sv: 721.5, tu: 609.6, tv: 172.9, width: 1242, height: 375}
  - name: velo
    kind: range
    lidar:
      beams: {count: 64, top_deg: 2, bottom_deg: -24.9}
      columns: 2048
      max_range_m: 100
    sensor_from_platform: {translation: [0, -0.08, 0.27]}
    data: sweep.bin
)";

TEST(Scene, FitSizeIsReadWrittenBackAndRefusedWhereItCannotApply) {
  const std::string mesh = replaced(kValid, "source: builtin:apc\n", "source: car.obj\n    fit_size_m: [4.5, 1.5, 1.8]\n");
  const Scene s = parse_scene(mesh, "f.yaml");
  ASSERT_TRUE(s.models[0].import.fit_size_m);
  EXPECT_EQ(*s.models[0].import.fit_size_m, Eigen::Vector3d(4.5, 1.5, 1.8));
  const Scene again = parse_scene(to_yaml(s), "g.yaml");
  EXPECT_EQ(again.models[0].import, s.models[0].import);
  EXPECT_THROW(parse_scene(replaced(kValid, "source: builtin:apc\n", "source: builtin:apc\n    fit_size_m: [4, 1, 1]\n"), "b.yaml"),
               InputError);
  EXPECT_THROW(parse_scene(replaced(kValid, "source: builtin:apc\n", "source: car.obj\n    fit_size_m: [4, -1, 1]\n"), "b.yaml"),
               InputError);
  EXPECT_THROW(parse_scene(replaced(kValid, "source: builtin:apc\n", "source: car.obj\n    fit_size_m: [4, 1]\n"), "b.yaml"),
               InputError);
}

TEST(ModelLibrary, ErrorsNameTheFileAndKey) {
  const fs::path dir = fs::temp_directory_path() / ("mv_library_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const auto refused = [&](const std::string& text, const std::string& says) {
    std::ofstream(dir / "lib.yaml") << text;
    try {
      load_model_library((dir / "lib.yaml").string());
      ADD_FAILURE() << text;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("lib.yaml"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(says), std::string::npos) << e.what();
    }
  };
  refused("models: []\n", "modelview_models");
  refused("modelview_models: 2\nmodels: []\n", "unsupported version");
  refused("modelview_models: 1\nmodels:\n  - name: car\n    source: missing.obj\n", "missing.obj");
  refused("modelview_models: 1\nmodels:\n  - name: car\n    source: builtin:apc\n  - name: car\n    source: builtin:tank\n",
          "duplicate model name");
  std::ofstream(dir / "lib.yaml") << "modelview_models: 1\nmodels:\n  - name: car\n    source: builtin:apc\n";
  const auto lib = load_model_library((dir / "lib.yaml").string());
  ASSERT_EQ(lib.size(), 1u);
  EXPECT_EQ(lib[0].source, "builtin:apc");
  fs::remove_all(dir);
}

TEST(SceneLidar, ReadWrittenBackAndLoaded) {
  TempDir dir;
  std::string sweep;
  for (float v : {10.f, 1.f, -1.f, 0.25f, 20.f, -2.f, 0.5f, 0.75f}) sweep.append(reinterpret_cast<const char*>(&v), 4);
  dir.write("sweep.bin", sweep);
  const Scene s = load_scene(dir.write("lidar.yaml", kLidarScene));
  ASSERT_EQ(s.sensors.size(), 2u);
  const RigSensor& velo = s.sensors[1].sensor;
  ASSERT_FALSE(velo.is_pinhole());
  const SpinningLidar& l = std::get<SpinningLidar>(velo.model);
  EXPECT_EQ(l.rows(), 64);
  EXPECT_EQ(l.cols(), 2048);
  EXPECT_NEAR(l.beam_elevation_rad.front(), 2 * std::numbers::pi / 180, 1e-15);
  EXPECT_NEAR(l.azimuth_start_rad, std::numbers::pi, 1e-15);  // the defaults: from behind, clockwise, a full turn
  EXPECT_NEAR(l.azimuth_step_rad * 2048, 2 * std::numbers::pi, 1e-12);
  EXPECT_TRUE(l.clockwise);
  EXPECT_EQ(l.max_range_m, 100);
  EXPECT_THROW((void)velo.pinhole(), InputError);  // pinhole-only code refuses it by name
  // Written back, it reads the same (the beam table written in full).
  const Scene back = parse_scene(to_yaml(s), dir.file("lidar.yaml"));
  const SpinningLidar& l2 = std::get<SpinningLidar>(back.sensors[1].sensor.model);
  ASSERT_EQ(l2.beam_elevation_rad.size(), 64u);
  for (int i = 0; i < 64; ++i) EXPECT_NEAR(l2.beam_elevation_rad[i], l.beam_elevation_rad[i], 1e-15);
  EXPECT_NEAR(l2.azimuth_step_rad, l.azimuth_step_rad, 1e-15);
  EXPECT_EQ(back.sensors[1].data_file, "sweep.bin");
  // Loaded: the sweep, in the lidar's frame.
  const SceneData data = load_scene_data(s);
  ASSERT_EQ(data.clouds.count("velo"), 1u);
  EXPECT_EQ(data.clouds.at("velo").size(), 2u);
  EXPECT_EQ(data.clouds.at("velo").points[1], Eigen::Vector3f(20, -2, 0.5f));
}

TEST(SceneLidar, UnorderedPointsReadAndWrittenBack) {
  const std::string text =
      "modelview_scene: 2\nrig:\n  mode: full\n  platform_from_world: {translation: [0, 0, 10]}\n"
      "sensors:\n  - name: cloud\n    kind: range\n    points: {resolution_deg: 0.3, max_range_m: 80}\nmodels: []\n";
  const Scene s = parse_scene(text, "u.yaml");
  const auto* u = std::get_if<UnorderedPoints>(&s.sensors[0].sensor.model);
  ASSERT_TRUE(u);
  EXPECT_NEAR(u->resolution_rad, 0.3 * std::numbers::pi / 180, 1e-15);
  EXPECT_EQ(u->max_range_m, 80);
  const Scene again = parse_scene(to_yaml(s), "v.yaml");
  const auto* v = std::get_if<UnorderedPoints>(&again.sensors[0].sensor.model);
  ASSERT_TRUE(v);
  EXPECT_NEAR(v->resolution_rad, u->resolution_rad, 1e-15);
  EXPECT_THROW(parse_scene(replaced(text, "kind: range", "kind: color"), "w.yaml"), InputError);
  EXPECT_THROW(parse_scene(replaced(text, "resolution_deg: 0.3", "resolution_deg: 30"), "w.yaml"), InputError);
  EXPECT_THROW(parse_scene(replaced(text, "    points:", "    lidar: {beams: {count: 2, top_deg: 1, bottom_deg: -1}, columns: 8}\n    points:"),
                           "w.yaml"),
               InputError);
}

TEST(SceneLidar, ErrorsNameTheKey) {
  const auto broken = [](const std::string& from, const std::string& to) { return replaced(kLidarScene, from, to); };
  expect_error(broken("mode: full", "mode: constrained"), "sensors[1]", "use a full rig");
  expect_error(broken("    kind: range\n    lidar:", "    kind: thermal\n    lidar:"), "sensors[1].lidar", "a lidar is a range sensor");
  expect_error(broken("      columns: 2048\n", ""), "sensors[1].lidar.columns", "missing required key 'columns'");
  expect_error(broken("beams: {count: 64, top_deg: 2, bottom_deg: -24.9}", "beam_elevations_deg: [1, 2]"),
               "sensors[1].lidar.beam_elevation_rad", "must decrease");
  expect_error(broken("      max_range_m: 100\n", "      max_range_m: 100\n      azimuth_step_deg: 1\n"),
               "sensors[1].lidar.azimuth_count", "more than one turn");
  expect_error(broken("data: sweep.bin", "data: sweep.png"), "sensors[1].data", "a lidar's data is a point cloud");
  expect_error(broken("      max_range_m: 100\n", "      max_range_m: 100\n      clockwise: maybe\n"),
               "sensors[1].lidar.clockwise", "expected true or false");
}

}  // namespace
}  // namespace mv

namespace mv {
namespace {

TEST(SceneMatchRecord, ReadWrittenBackAndRefusedWhenWrong) {
  const std::string text = kValid + R"(match:
  model: apc
  verdict: ambiguous
  reason: "the error is flat in: tilt"
  ambiguous_in: [tilt]
  sigma: {dx: 0.02, dheading: 0.4}
  terms: {total: 0.21, range: 0.1}
  errors: {position_m: 0.05, tilt_deg: 0.3}
)";
  const Scene s = parse_scene(text, "dir/test.yaml");
  ASSERT_TRUE(s.match);
  EXPECT_EQ(s.match->model, "apc");
  EXPECT_EQ(s.match->verdict, "ambiguous");
  EXPECT_EQ(s.match->reason, "the error is flat in: tilt");
  EXPECT_EQ(s.match->ambiguous_in, std::vector<std::string>{"tilt"});
  EXPECT_DOUBLE_EQ(s.match->sigma.at("dheading"), 0.4);
  EXPECT_DOUBLE_EQ(s.match->terms.at("total"), 0.21);
  EXPECT_DOUBLE_EQ(s.match->errors.at("tilt_deg"), 0.3);
  // Written back and read again, field for field.
  const Scene again = parse_scene(to_yaml(s), "dir/test.yaml");
  ASSERT_TRUE(again.match);
  EXPECT_EQ(again.match->model, s.match->model);
  EXPECT_EQ(again.match->verdict, s.match->verdict);
  EXPECT_EQ(again.match->reason, s.match->reason);
  EXPECT_EQ(again.match->ambiguous_in, s.match->ambiguous_in);
  EXPECT_EQ(again.match->sigma, s.match->sigma);
  EXPECT_EQ(again.match->terms, s.match->terms);
  EXPECT_EQ(again.match->errors, s.match->errors);
  EXPECT_FALSE(parse_scene(kValid, "dir/test.yaml").match);
  expect_error(kValid + "match:\n  model: apc\n  verdict: maybe\n", "match.verdict", "unknown verdict 'maybe'");
  expect_error(kValid + "match:\n  model: tank\n  verdict: matched\n", "match.model", "no model called 'tank'");
  expect_error(kValid + "match:\n  model: apc\n", "match.verdict", "missing required key");
  expect_error(kValid + "match:\n  model: apc\n  verdict: matched\n  sigma: {dx: .inf}\n", "match.sigma.dx", "finite");
  expect_error(kValid + "match:\n  model: apc\n  verdict: matched\n  score: 1\n", "match.score", "unknown key");
}

}  // namespace
}  // namespace mv
