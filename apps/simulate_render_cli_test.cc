// `modelview simulate` and `modelview render` as a user runs them: the files they
// write, and their refusals of bad input (exit 2, nothing overwritten).
#include <gtest/gtest.h>

#include <cmath>

#include "apps/cli_test_support.h"
#include "scene/scene.h"
#include "sensor/range_image.h"

namespace {
using namespace mv_cli_test;

void expect_refused(const Result& r, const std::string& needle) {
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_EQ(r.err.rfind("error: ", 0), 0u) << r.err;
  EXPECT_NE(r.err.find(needle), std::string::npos) << "stderr: " << r.err;
}

TEST(SimulateCli, WritesAFrameThatRenderTurnsIntoEveryDisplay) {
  TempDir dir;
  const Result sim = run(dir, "simulate --out frame --vehicle tank --range 120 --time 09:30 --seed 4");
  ASSERT_EQ(sim.status, 0) << sim.err;
  for (const char* f : {"scene.yaml", "color.png", "flir.png", "ladar.png", "truth_mask_color.png", "truth.json"})
    EXPECT_TRUE(fs::file_size(dir.file(std::string("frame/") + f)) > 0) << f;
  const Result all = run(dir, "render frame/scene.yaml --all views --size 320x200");
  ASSERT_EQ(all.status, 0) << all.err;
  for (const char* v : {"model", "color-overlay", "flir-overlay", "color-on-model", "range-3d", "range-color",
                        "range-color-averaged", "fusion-value", "fusion-saturation", "mosaic"})
    EXPECT_TRUE(fs::exists(dir.file(std::string("views/") + v + ".png"))) << v;
  const Result one = run(dir, "render frame/scene.yaml --view range-vs-model --out one.png --az 40 --el 20 --dist 15 --style outline");
  EXPECT_EQ(one.status, 0) << one.err;
  EXPECT_TRUE(fs::file_size(dir.file("one.png")) > 0);
}

TEST(SimulateCli, SameSeedSameBytes) {
  TempDir dir;
  ASSERT_EQ(run(dir, "simulate --out a --seed 9").status, 0);
  ASSERT_EQ(run(dir, "simulate --out b --seed 9").status, 0);
  for (const char* f : {"color.png", "flir.png", "ladar.png"})
    EXPECT_EQ(slurp(dir.file(std::string("a/") + f)), slurp(dir.file(std::string("b/") + f))) << f;
}

TEST(SimulateCli, RefusesBadInput) {
  TempDir dir;
  expect_refused(run(dir, "simulate --out f --vehicle hovercraft"), "hovercraft");
  expect_refused(run(dir, "simulate --out f --model missing.obj"), "missing.obj");
  dir.write("garbage.obj", "this is not a mesh\n");
  expect_refused(run(dir, "simulate --out f --model garbage.obj"), "garbage.obj");
  expect_refused(run(dir, "simulate --out f --range 400"), "range");
  expect_refused(run(dir, "simulate --out f --height-above-ground -1"), "height_above_ground");
  expect_refused(run(dir, "simulate --out f --count 0"), "--count");
  expect_refused(run(dir, "simulate --out f --time 25:00"), "--time");
  EXPECT_FALSE(fs::exists(dir.file("f")));
  // An output folder holding someone else's files is left exactly as it was.
  fs::create_directories(dir.file("mine"));
  dir.write("mine/notes.txt", "keep me");
  expect_refused(run(dir, "simulate --out mine"), "other files");
  expect_refused(run(dir, "simulate --out mine --count 2"), "other files");
  EXPECT_EQ(slurp(dir.file("mine/notes.txt")), "keep me");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.file("mine")), fs::directory_iterator()), 1);
}

TEST(SimulateCli, DatasetOfFramesWithProgress) {
  TempDir dir;
  const Result r = run(dir, "simulate --out set --count 3 --seed 2");
  ASSERT_EQ(r.status, 0) << r.err;
  for (const char* f : {"set/frame-0000/scene.yaml", "set/frame-0001/scene.yaml", "set/frame-0002/scene.yaml"})
    EXPECT_TRUE(fs::exists(dir.file(f))) << f;
  EXPECT_NE(r.err.find("3/3"), std::string::npos);
  EXPECT_NE(r.out.find("frames per second"), std::string::npos);
  // Running again into the same dataset replaces it.
  EXPECT_EQ(run(dir, "simulate --out set --count 3 --seed 2").status, 0);
}

TEST(RenderCli, RefusesBadInput) {
  TempDir dir;
  const std::string example = std::string(MODELVIEW_SOURCE_DIR) + "/data/scenes/fort-carson.yaml";
  expect_refused(run(dir, "render " + quote(example) + " --view nonsense --out x.png"), "unknown display");
  // The example scene has no data files: overlays need the color image.
  expect_refused(run(dir, "render " + quote(example) + " --view color-overlay --out x.png"), "needs the color sensor's data");
  expect_refused(run(dir, "render " + quote(example) + " --view model --out x.png --size 0x10"), "--size");
  expect_refused(run(dir, "render " + quote(example) + " --view model"), "--out");
  expect_refused(run(dir, "render missing.yaml --view model --out x.png"), "missing.yaml");
  dir.write("bad_palette.txt", "1 2\n");
  expect_refused(run(dir, "render " + quote(example) + " --view model --out x.png --palette bad_palette.txt"), "line 1");
  EXPECT_FALSE(fs::exists(dir.file("x.png")));
  // The model alone needs no data.
  EXPECT_EQ(run(dir, "render " + quote(example) + " --view model --out model.png --size 200x100").status, 0);
}

}  // namespace

namespace {
using namespace mv_cli_test;

// Rewrites frame/scene.yaml with `from` replaced by `to` (the first occurrence).
void edit_scene(const TempDir& dir, const std::string& from, const std::string& to) {
  std::string text = slurp(dir.file("frame/scene.yaml"));
  const auto at = text.find(from);
  ASSERT_NE(at, std::string::npos) << from;
  text.replace(at, from.size(), to);
  dir.write("frame/scene.yaml", text);
}

TEST(MatchCli, RefinesAPerturbedStartAndWritesALoadableResultAndTrace) {
  TempDir dir;
  ASSERT_EQ(run(dir, "simulate --out frame --seed 3").status, 0);
  const Result r = run(dir, "match frame/scene.yaml --init perturb --seed 5 --out result.yaml --trace trace.jsonl");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("against the truth"), std::string::npos) << r.out;
  const Result info = run(dir, "info result.yaml");
  EXPECT_EQ(info.status, 0);
  // The result records what the match found; its position error is the distance
  // between the result's and the truth's object positions in the platform frame.
  const mv::Scene result = mv::load_scene(dir.file("result.yaml"));
  ASSERT_TRUE(result.match);
  EXPECT_EQ(result.match->model, result.models.at(0).name);
  EXPECT_TRUE(result.match->verdict == "matched" || result.match->verdict == "ambiguous") << result.match->verdict;
  EXPECT_GT(result.match->sigma.count("dx"), 0u);
  ASSERT_TRUE(result.truth);
  const mv::Rigid3 found = result.platform_from_world * result.models.at(0).world_from_model;
  const mv::Rigid3 truth = result.truth->platform_from_world * result.truth->world_from_model.at(0);
  EXPECT_NEAR(result.match->errors.at("position_m"), (found.translation - truth.translation).norm(), 1e-6);
  EXPECT_LT(result.match->errors.at("position_m"), 0.25);
  EXPECT_NE(info.out.find("match result: " + result.match->model + " " + result.match->verdict), std::string::npos) << info.out;
  const std::string trace = slurp(dir.file("trace.jsonl"));
  EXPECT_GT(std::count(trace.begin(), trace.end(), '\n'), 1);
  EXPECT_EQ(run(dir, "render frame/scene.yaml --trace trace.jsonl --step 1 --view range-vs-model --out step1.png --size 320x200").status, 0);
  EXPECT_TRUE(fs::exists(dir.file("step1.png")));
  const Result beyond = run(dir, "render frame/scene.yaml --trace trace.jsonl --step 100000 --view model --out x.png");
  expect_refused(beyond, "no step 100000");
}

TEST(MatchCli, RefusesScenesItCannotMatchAndWritesNothing) {
  TempDir dir;
  ASSERT_EQ(run(dir, "simulate --out frame --seed 3").status, 0);
  const std::string scene = slurp(dir.file("frame/scene.yaml"));
  // The model moved 500 m sideways: outside every sensor's view.
  edit_scene(dir, "translation: [0, 0, 100]", "translation: [500, 0, 100]");
  expect_refused(run(dir, "match frame/scene.yaml --out result.yaml"), "view");
  EXPECT_FALSE(fs::exists(dir.file("result.yaml")));
  // No model at all.
  dir.write("frame/scene.yaml", scene.substr(0, scene.find("models:")));
  expect_refused(run(dir, "match frame/scene.yaml --out result.yaml"), "model");
  EXPECT_FALSE(fs::exists(dir.file("result.yaml")));
  // All-empty range data: every LADAR pixel "no return".
  dir.write("frame/scene.yaml", scene);
  mv::save_range_image(dir.file("frame/ladar.png"), mv::RangeImage::no_returns(120, 24), mv::RangeUnits{});
  expect_refused(run(dir, "match frame/scene.yaml --out result.yaml"), "no returns");
  EXPECT_FALSE(fs::exists(dir.file("result.yaml")));
  expect_refused(run(dir, "match frame/scene.yaml --init sideways --out result.yaml"), "--init");
}

TEST(SimulateCli, KittiFramesImportAndRenderAsKitti) {
  TempDir dir;
  const Result sim = run(dir, "simulate --format kitti --out kitti --count 2 --seed 7 --lidar-azimuth-step 0.2");
  ASSERT_EQ(sim.status, 0) << sim.err;
  for (const char* id : {"000000", "000001"})
    for (const std::string f : {"velodyne/%.bin", "image_2/%.png", "calib/%.txt", "label_2/%.txt", "truth/%.json"}) {
      std::string name = f;
      name.replace(name.find('%'), 1, id);
      EXPECT_TRUE(fs::file_size(dir.file("kitti/" + name)) > 0) << name;
    }
  const Result imported = run(dir, "import kitti kitti --frame 000001 --out scene/scene.yaml");
  ASSERT_EQ(imported.status, 0) << imported.err;
  EXPECT_NE(imported.out.find("labelled vehicles as models"), std::string::npos) << imported.out;
  EXPECT_EQ(imported.out.find(" 0 labelled vehicles"), std::string::npos) << imported.out;
  const Result shown = run(dir, "render scene/scene.yaml --view lidar-over-color --out loc.png");
  ASSERT_EQ(shown.status, 0) << shown.err;
  EXPECT_TRUE(fs::file_size(dir.file("loc.png")) > 0);
  // Matched (the lidar fit), every fit is followed by its confidence: a verdict and the
  // 1-sigma of its centre and heading.
  const Result fitted = run(dir, "match scene/scene.yaml --init truth --out fit.yaml");
  ASSERT_EQ(fitted.status, 0) << fitted.err;
  std::size_t fits = 0, confidences = 0;
  for (std::size_t at = fitted.out.find(" points, error "); at != std::string::npos; at = fitted.out.find(" points, error ", at + 1))
    ++fits;
  for (const char* verdict : {"confidence: matched (1-sigma x ", "confidence: ambiguous (1-sigma x ", "confidence: no match (1-sigma x "})
    for (std::size_t at = fitted.out.find(verdict); at != std::string::npos; at = fitted.out.find(verdict, at + 1)) ++confidences;
  EXPECT_GT(fits, 0u) << fitted.out;
  EXPECT_EQ(confidences, fits) << fitted.out;
  // Refusals: lidar flags without --format kitti, a bad lidar value, a foreign folder.
  expect_refused(run(dir, "simulate --out f --lidar-beams 32"), "--format kitti");
  expect_refused(run(dir, "simulate --format kitti --out f --lidar-dropout 2"), "lidar.dropout");
  expect_refused(run(dir, "simulate --format kitti --out f --range 90"), "4-60 m");
  fs::create_directories(dir.file("mine"));
  dir.write("mine/notes.txt", "keep me");
  expect_refused(run(dir, "simulate --format kitti --out mine"), "other files");
  EXPECT_EQ(slurp(dir.file("mine/notes.txt")), "keep me");
}

// `modelview match` on a KITTI-format frame from the simulator, re-imported with its
// simulated vehicle as the model (a library naming the built-in): every vehicle fitted
// to the lidar points from starts a metre and 15 degrees off lands on the exact truth.
TEST(SimulateCli, MatchOnASimulatedKittiFrameRecoversTheTruth) {
  TempDir dir;
  const Result sim = run(dir, "simulate --format kitti --out kitti --count 1 --seed 5 --lidar-azimuth-step 0.2");
  ASSERT_EQ(sim.status, 0) << sim.err;
  dir.write("lib.yaml", "modelview_models: 1\nmodels:\n  - name: vehicle\n    source: builtin:apc\n");
  const Result imported = run(dir, "import kitti kitti --frame 000000 --library lib.yaml --out scene/scene.yaml");
  ASSERT_EQ(imported.status, 0) << imported.err;
  int checked = 0;
  for (const char* seed : {"1", "2", "3"}) {
    SCOPED_TRACE(seed);
    const Result m = run(dir, std::string("match scene/scene.yaml --init perturb --seed ") + seed + " --out scene/fit.yaml");
    ASSERT_EQ(m.status, 0) << m.err;
    EXPECT_NE(m.out.find("lidar fit"), std::string::npos) << m.out;
    const mv::Scene fit = mv::load_scene(dir.file("scene/fit.yaml"));
    ASSERT_TRUE(fit.truth);
    ASSERT_FALSE(fit.models.empty());
    for (std::size_t i = 0; i < fit.models.size(); ++i) {
      if (fit.models[i].source != "builtin:apc") continue;
      const Eigen::Vector3d d = fit.models[i].world_from_model.translation - fit.truth->world_from_model[i].translation;
      EXPECT_LT(std::hypot(d.x(), d.z()), 0.05) << fit.models[i].name << ": " << d.transpose();
      EXPECT_LT(fit.models[i].world_from_model.rotation.angularDistance(fit.truth->world_from_model[i].rotation), 0.5 * M_PI / 180);
      ++checked;
    }
  }
  EXPECT_GE(checked, 3);  // a vehicle each seed
}

// `match --align-cameras` on a lidar scene: with one vehicle the camera is skipped by
// default (kept as it was); allowed one, the camera's extrinsic written to the result
// scene is the scene's turned by what the command reports, the lidar's mounting is kept,
// and the camera's centre stays put (rotation mode).
TEST(SimulateCli, MatchAlignsTheCameraToTheFittedVehiclesOutlines) {
  TempDir dir;
  const Result sim = run(dir, "simulate --format kitti --out kitti --vehicle apc --range 14 --heading 30 --seed 5 --lidar-azimuth-step 0.2");
  ASSERT_EQ(sim.status, 0) << sim.err;
  dir.write("lib.yaml", "modelview_models: 1\nmodels:\n  - name: vehicle\n    source: builtin:apc\n");
  ASSERT_EQ(run(dir, "import kitti kitti --frame 000000 --library lib.yaml --out scene/scene.yaml").status, 0);
  // One vehicle: by default too few to align to, the camera skipped and kept.
  const Result one = run(dir, "match scene/scene.yaml --init truth --out kept.yaml --align-cameras rotation");
  ASSERT_EQ(one.status, 0) << one.err;
  EXPECT_NE(one.out.find("camera cam2 not aligned (1 matched fit(s) in view; kept as it was)"), std::string::npos) << one.out;
  EXPECT_NE(one.out.find("at least 2 needed"), std::string::npos) << one.out;
  {
    const mv::Rig rb = mv::load_scene(dir.file("scene/scene.yaml")).rig(), rk = mv::load_scene(dir.file("kept.yaml")).rig();
    for (std::size_t i = 0; i < rb.sensors().size(); ++i)
      EXPECT_TRUE(rk.sensor_from_world(i).rotation.isApprox(rb.sensor_from_world(i).rotation, 1e-12)) << i;
  }
  const Result m = run(dir, "match scene/scene.yaml --init truth --out fit.yaml --align-cameras rotation --align-min-vehicles 1");
  ASSERT_EQ(m.status, 0) << m.err;
  const std::size_t at = m.out.find("camera cam2 aligned (rotation) to 1 vehicle(s)");
  ASSERT_NE(at, std::string::npos) << m.out;
  const std::size_t turned = m.out.find("turned ", at);
  ASSERT_NE(turned, std::string::npos) << m.out;
  const double reported_deg = std::stod(m.out.substr(turned + 7));
  const mv::Scene before = mv::load_scene(dir.file("scene/scene.yaml")), after = mv::load_scene(dir.file("fit.yaml"));
  const mv::Rig rb = before.rig(), ra = after.rig();
  std::size_t cam = 0, lidar = 0;
  for (std::size_t i = 0; i < rb.sensors().size(); ++i) (rb.sensor(i).kind == mv::SensorKind::range ? lidar : cam) = i;
  const mv::Rigid3 eb = rb.sensor_from_world(cam) * rb.sensor_from_world(lidar).inverse();
  const mv::Rigid3 ea = ra.sensor_from_world(cam) * ra.sensor_from_world(lidar).inverse();
  EXPECT_NEAR(ea.rotation.angularDistance(eb.rotation) * 180 / M_PI, reported_deg, 0.001) << m.out;
  EXPECT_LT(reported_deg, 1.0);  // from the true extrinsic, no more than a small drift
  EXPECT_LT((ea.inverse().translation - eb.inverse().translation).norm(), 1e-6);
  EXPECT_TRUE(ra.sensor_from_world(lidar).translation.isApprox(rb.sensor_from_world(lidar).translation, 1e-9));
  // Not a lidar scene: refused, naming the flag.
  ASSERT_EQ(run(dir, "simulate --out frames --range 100 --heading 30 --seed 2").status, 0);
  const Result paper = run(dir, "match frames/scene.yaml --init truth --out p.yaml --align-cameras rotation");
  EXPECT_EQ(paper.status, 2) << paper.out;
  EXPECT_NE(paper.err.find("--align-cameras"), std::string::npos) << paper.err;
}

// `modelview recognize` on an imported KITTI-format frame: the vehicle found with no pose
// given, named among the built-ins, and written as the result scene's model at its pose;
// `match --init detect` on it and on a paper-rig frame.
TEST(SimulateCli, RecognizeNamesTheVehicleAndWritesItsPoseAndMatchDetectsIt) {
  TempDir dir;
  const Result sim = run(dir, "simulate --format kitti --out kitti --vehicle apc --range 14 --heading 30 --seed 5 --lidar-azimuth-step 0.2");
  ASSERT_EQ(sim.status, 0) << sim.err;
  dir.write("lib.yaml", "modelview_models: 1\nmodels:\n  - name: vehicle\n    source: builtin:apc\n");
  ASSERT_EQ(run(dir, "import kitti kitti --frame 000000 --library lib.yaml --out scene/scene.yaml").status, 0);
  const Result r = run(dir, "recognize scene/scene.yaml --models builtin:tank,builtin:apc,builtin:truck --out r.yaml --scene-out rs.yaml");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("1. apc"), std::string::npos) << r.out;
  const std::string text = slurp(dir.file("r.yaml"));
  EXPECT_NE(text.find("modelview_recognition: 1"), std::string::npos) << text;
  EXPECT_NE(text.find("model: apc"), std::string::npos) << text;
  const mv::Scene truth = mv::load_scene(dir.file("scene/scene.yaml")), found = mv::load_scene(dir.file("rs.yaml"));
  ASSERT_EQ(found.models.size(), 1u);
  EXPECT_EQ(found.models[0].name, "apc-0");
  ASSERT_TRUE(truth.truth && truth.truth->world_from_model.size() == 1);
  const mv::Rigid3& t = truth.truth->world_from_model[0];
  const mv::Rigid3& f = found.models[0].world_from_model;
  EXPECT_LT(std::hypot(f.translation.x() - t.translation.x(), f.translation.z() - t.translation.z()), 0.3);
  const double turn_deg = f.rotation.angularDistance(t.rotation) * 180 / M_PI;
  EXPECT_TRUE(turn_deg < 5 || turn_deg > 175) << turn_deg;  // a lidar may not tell front from back: "ambiguous" then
  // match --init detect on the same frame: the scene's model fitted where it was found.
  const Result detect = run(dir, "match scene/scene.yaml --init detect --out detected.yaml");
  ASSERT_EQ(detect.status, 0) << detect.err;
  const std::size_t centre = detect.out.find("against the truth: centre ");
  ASSERT_NE(centre, std::string::npos) << detect.out;
  EXPECT_LT(std::stod(detect.out.substr(centre + 26)), 0.3) << detect.out;
  // Bad input: a missing model file, an output that is an input, a scene without range data.
  expect_refused(run(dir, "recognize scene/scene.yaml --models missing.obj --out x.yaml"), "missing.obj");
  expect_refused(run(dir, "recognize scene/scene.yaml --models builtin:apc --out scene/scene.yaml"), "--out");
  expect_refused(run(dir, "recognize scene/scene.yaml --models builtin:nothing --out x.yaml"), "nothing");
  // The paper's rig, no pose given: the APC found in the LADAR image, then coregistered
  // with colour, FLIR and LADAR from there.
  ASSERT_EQ(run(dir, "simulate --out paper --vehicle apc --range 90 --seed 4").status, 0);
  const Result paper = run(dir, "match paper/scene.yaml --init detect --out paper-fit.yaml");
  ASSERT_EQ(paper.status, 0) << paper.err;
  const std::size_t position = paper.out.find("against the truth: position ");
  ASSERT_NE(position, std::string::npos) << paper.out;
  EXPECT_LT(std::stod(paper.out.substr(position + 28)), 0.3) << paper.out;
  ASSERT_EQ(run(dir, "simulate --out frames --range 100 --heading 30 --seed 2").status, 0);
  dir.write("optical.yaml", "modelview_scene: 2\nsensors: []\nmodels: []\n");
  EXPECT_EQ(run(dir, "recognize optical.yaml --models builtin:apc --out x.yaml").status, 2);
  EXPECT_FALSE(fs::exists(dir.file("x.yaml")));
}

}  // namespace
