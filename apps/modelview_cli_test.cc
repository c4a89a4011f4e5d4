// Runs the built `modelview` executable and checks what a user sees: output, error
// messages and exit status.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/cli_test_support.h"
#include "sensor/image.h"

namespace {
using namespace mv_cli_test;

const std::string kExample = std::string(MODELVIEW_SOURCE_DIR) + "/data/scenes/fort-carson.yaml";

// A valid scene (the example file) with one substring replaced, written into `dir`.
std::string example_with(const TempDir& dir, const std::string& name, const std::string& from, const std::string& to) {
  std::string text = slurp(kExample);
  const auto at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "test setup: '" << from << "' not in the example";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return dir.write(name, text);
}

void expect_input_error(const Result& r, const std::string& path) {
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.err.rfind("error: " + path + ":", 0), 0u) << "stderr: " << r.err;
  EXPECT_EQ(r.err.find('\n'), r.err.size() - 1) << "one line: " << r.err;
}

// A BRL-CAD database: info lists its tops and their regions, imports it and reports
// the model; a broken one is one line naming the file and the line.
TEST(ModelviewCli, InfoOnABrlcadDatabaseListsTopsAndTheModel) {
  TempDir dir;
  const std::string db = dir.write("two.asc",
                                   "title {two boxes}\nunits mm\n"
                                   "put {a.s} arb8 V1 {0 0 0} V2 {2000 0 0} V3 {2000 1000 0} V4 {0 1000 0} V5 {0 0 500} "
                                   "V6 {2000 0 500} V7 {2000 1000 500} V8 {0 1000 500}\n"
                                   "put {a.r} comb region yes tree {l a.s}\nput {veh} comb region no tree {l a.r}\n");
  const Result r = run(dir, "info " + quote(db));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("top-level objects: 1\n    veh: 1 regions"), std::string::npos) << r.out;
  // 2000 x 1000 x 500 mm, z up: length 2 (x), height 0.5 (BRL-CAD z), width 1 m.
  EXPECT_NE(r.out.find("size: length 2.00 x height 0.50 x width 1.00 m"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("watertight: yes"), std::string::npos) << r.out;
  const std::string bad = dir.write("bad.asc", "title {x}\nunits mm\nput {a} comb region yes tree {l nothere}\n");
  const Result e = run(dir, "info " + quote(bad));
  expect_input_error(e, bad);
  EXPECT_NE(e.err.find("line 3"), std::string::npos) << e.err;
  const Result o = run(dir, "info " + quote(db) + " --object turret");
  expect_input_error(o, db);
}

TEST(ModelviewCli, InfoOnAPointCloudCountsItsPointsAndRanges) {
  TempDir dir;
  std::string sweep;  // two KITTI points, 5 m and 13 m from the origin, one not finite
  for (float v : {3.f, 4.f, 0.f, 0.5f, 5.f, 12.f, 0.f, 0.25f, NAN, 0.f, 0.f, 0.f}) sweep.append(reinterpret_cast<const char*>(&v), 4);
  const std::string path = dir.write("sweep.bin", sweep);
  const Result r = run(dir, "info " + quote(path));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("2 points (1 not finite, left out)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("fields: x y z intensity\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("max 13.00"), std::string::npos) << r.out;
  const std::string cut = dir.write("cut.bin", sweep.substr(0, 20));
  expect_input_error(run(dir, "info " + quote(cut)), cut);
}

TEST(ModelviewCli, InfoOnPresetPrintsTable1FieldsOfView) {
  TempDir dir;
  const Result r = run(dir, "info --preset fort-carson");
  ASSERT_EQ(r.status, 0) << r.err;
  // Table 1: color 0.705 rad / 40.4 deg across, 0.496 / 28.4 down; range 0.271 / 15.5.
  EXPECT_NE(r.out.find("horizontal 0.705 rad (40.4 deg), vertical 0.496 rad (28.4 deg)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("horizontal 0.434 rad (24.9 deg), vertical 0.401 rad (23.0 deg)"), std::string::npos);
  EXPECT_NE(r.out.find("horizontal 0.271 rad (15.5 deg), vertical 0.060 rad (3.4 deg)"), std::string::npos);
  EXPECT_NE(r.out.find("color (color): 720 x 480 pixels"), std::string::npos);
  EXPECT_NE(r.out.find("su 978  sv 947  tu 345  tv 227.8"), std::string::npos);
  EXPECT_NE(r.out.find("rig: constrained"), std::string::npos);
  EXPECT_NE(r.out.find("range to the world origin: 100.000 m"), std::string::npos);
  EXPECT_NE(r.out.find("flir: offset (-0.250, 0.000) m"), std::string::npos);
  EXPECT_NE(r.out.find("apc: builtin:apc"), std::string::npos);
  EXPECT_NE(r.out.find(" faces, "), std::string::npos);
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST(ModelviewCli, InfoOnExampleSceneFile) {
  TempDir dir;
  const Result r = run(dir, "info " + quote(kExample));
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("scene: " + kExample), std::string::npos);
  EXPECT_NE(r.out.find("ladar (range): 120 x 24 pixels"), std::string::npos);
  EXPECT_NE(r.out.find("truth:\n  platform_from_world:"), std::string::npos) << r.out;
}

TEST(ModelviewCli, EverySubcommandHasHelp) {
  TempDir dir;
  for (const char* args : {"--help", "info --help", "demo --help"}) {
    const Result r = run(dir, args);
    EXPECT_EQ(r.status, 0) << args << ": " << r.err;
    EXPECT_NE(r.out.find("Usage"), std::string::npos) << args << ": " << r.out;
  }
}

TEST(ModelviewCli, CommandLineMistakesExit2WithCli11Message) {
  TempDir dir;
  for (const char* args : {"", "frobnicate", "info", "info --preset fort-carson x.yaml", "demo --colour red"}) {
    const Result r = run(dir, args);
    EXPECT_EQ(r.status, 2) << "'" << args << "': " << r.out << r.err;
    EXPECT_FALSE(r.err.empty()) << args;
  }
}

TEST(ModelviewCli, BadScenesExit2NamingTheFile) {
  TempDir dir;
  fs::create_directories(dir.file("a_folder"));
  const std::string text = slurp(kExample);
  const std::vector<std::string> bad = {
      dir.file("missing.yaml"),
      dir.write("empty.yaml", ""),
      dir.write("truncated.yaml", text.substr(0, text.find("intrinsics:") + 15)),
      dir.file("a_folder"),
      example_with(dir, "unknown_key.yaml", "modelview_scene: 1\n", "modelview_scene: 1\ncolour: red\n"),
      example_with(dir, "nan_su.yaml", "su: 978", "su: .nan"),
      example_with(dir, "negative_sv.yaml", "sv: 947", "sv: -947"),
  };
  for (const std::string& path : bad) {
    SCOPED_TRACE(path);
    expect_input_error(run(dir, "info " + quote(path)), path);
  }
  const Result nan = run(dir, "info " + quote(dir.file("nan_su.yaml")));
  EXPECT_NE(nan.err.find("sensors[0].intrinsics.su: must be a finite number"), std::string::npos) << nan.err;
  const Result unknown = run(dir, "info " + quote(dir.file("unknown_key.yaml")));
  EXPECT_NE(unknown.err.find("unknown key 'colour'"), std::string::npos) << unknown.err;
}

TEST(ModelviewCli, ImageOfTheWrongSizeExit2) {
  TempDir dir;
  mv::save_image(dir.file("color.png"), cv::Mat(48, 72, CV_8UC3, cv::Scalar(1, 2, 3)));  // intrinsics: 720 x 480
  const std::string path = example_with(dir, "s.yaml", "    kind: color\n", "    kind: color\n    data: color.png\n");
  const Result r = run(dir, "info " + quote(path));
  expect_input_error(r, path);
  EXPECT_NE(r.err.find("sensors[0].data"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("720x480"), std::string::npos) << r.err;
}

TEST(ModelviewCli, UnknownPresetExit2) {
  TempDir dir;
  const Result r = run(dir, "info --preset mars");
  expect_input_error(r, "<preset>");
  EXPECT_NE(r.err.find("known: fort-carson"), std::string::npos) << r.err;
}

TEST(ModelviewCli, DemoWritesASceneThatInfoLoads) {
  TempDir dir;
  const Result demo = run(dir, "demo --out results/run1");
  ASSERT_EQ(demo.status, 0) << demo.err;
  EXPECT_NE(demo.out.find("horizontal 0.705 rad (40.4 deg)"), std::string::npos);
  const std::string scene = dir.file("results/run1/scene.yaml");
  ASSERT_TRUE(fs::is_regular_file(scene));
  const Result info = run(dir, "info results/run1/scene.yaml");
  ASSERT_EQ(info.status, 0) << info.err;
  // Same sensors, rig and models as the preset, apart from the first line naming the source.
  const Result preset = run(dir, "info --preset fort-carson");
  EXPECT_EQ(info.out.substr(info.out.find('\n')), preset.out.substr(preset.out.find('\n')));
}

TEST(ModelviewCli, DemoDefaultsToOutDemo) {
  TempDir dir;
  ASSERT_EQ(run(dir, "demo").status, 0);
  EXPECT_TRUE(fs::is_regular_file(dir.file("out/demo/scene.yaml")));
}

TEST(ModelviewCli, DemoIntoAFileExit2) {
  TempDir dir;
  const std::string blocker = dir.write("blocker", "x");
  expect_input_error(run(dir, "demo --out " + quote(blocker)), blocker);
}

}  // namespace
