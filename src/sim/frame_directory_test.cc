#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <fstream>

#include "geometry/error.h"
#include "geometry/file_io.h"
#include "scene/scene.h"
#include "sensor/image.h"
#include "sensor/range_image.h"
#include "sim/frame_directory.h"

namespace mv {
namespace {
namespace fs = std::filesystem;

std::string fresh_dir(const std::string& name) {
  const fs::path p = fs::path(::testing::TempDir()) / ("mv_sim_" + name);
  fs::remove_all(p);
  return p.string();
}

const SimFrame& frame() {
  static const SimFrame f = [] {
    SimOptions o;
    o.seed = 21;
    o.vehicles[0].builtin = "tank";
    return simulate_frame(o);
  }();
  return f;
}

bool same_bytes(const cv::Mat& a, const cv::Mat& b) {
  return a.type() == b.type() && a.size() == b.size() && std::memcmp(a.data, b.data, a.total() * a.elemSize()) == 0;
}

TEST(FrameDirectory, SceneFileLoadsBackTheImagesAndTruth) {
  const std::string dir = fresh_dir("roundtrip");
  const SimFrame& f = frame();
  write_frame_directory(f, dir);
  const Scene scene = load_scene(dir + "/scene.yaml");
  ASSERT_EQ(scene.sensors.size(), 3u);
  ASSERT_EQ(scene.models.size(), 1u);
  EXPECT_EQ(scene.models[0].source, "builtin:tank");
  ASSERT_TRUE(scene.truth);
  EXPECT_TRUE(scene.truth->platform_from_world.is_approx(f.rig.platform_from_world(), 1e-12));
  EXPECT_TRUE(scene.truth->world_from_model.at(0).is_approx(f.world_from_model[0], 1e-12));
  EXPECT_TRUE(scene.truth->sensor_from_platform.at("ladar").is_approx(f.rig.sensor(f.range_sensor).sensor_from_platform));
  const SceneData data = load_scene_data(scene);
  EXPECT_TRUE(same_bytes(data.images.at("color"), f.color.rgb));
  EXPECT_TRUE(same_bytes(data.images.at("flir"), f.thermal.image));
  const RangeImage& r = data.ranges.at("ladar");
  int returns = 0;
  for (int v = 0; v < r.height; ++v)
    for (int u = 0; u < r.width; ++u) {
      ASSERT_EQ(r.has_return(u, v), f.range.measured.has_return(u, v));
      if (!r.has_return(u, v)) continue;
      ++returns;
      EXPECT_NEAR(r.at(u, v), f.range.measured.at(u, v), 1e-4);
    }
  EXPECT_GT(returns, 2000);
  // Truth: masks and the noise-free range (5 mm steps).
  const cv::Mat mask = load_image(dir + "/truth_mask_color.png", SensorKind::thermal, 720, 480);
  EXPECT_TRUE(same_bytes(mask, f.color.mask));
  const RangeImage truth = load_range_image(dir + "/truth_range_ladar.png", truth_range_units(), 120, 24);
  for (int v = 0; v < truth.height; ++v)
    for (int u = 0; u < truth.width; ++u) {
      ASSERT_EQ(truth.has_return(u, v), f.range.truth.has_return(u, v));
      if (truth.has_return(u, v)) {
        EXPECT_NEAR(truth.at(u, v), f.range.truth.at(u, v), 0.0026);
      }
    }
  const std::string json = read_file(dir + "/truth.json");
  EXPECT_NE(json.find("\"xy_offset_m\""), std::string::npos);
  EXPECT_NE(json.find("\"seed\": 21"), std::string::npos);
}

TEST(FrameDirectory, OverwritesAPreviousFrameButRefusesOtherFiles) {
  const std::string dir = fresh_dir("refuse");
  write_frame_directory(frame(), dir);
  EXPECT_NO_THROW(write_frame_directory(frame(), dir));  // a previous frame directory
  // A foreign file: refused, and nothing in the directory changes.
  write_file_atomically(dir + "/notes.txt", "mine");
  const auto before = fs::last_write_time(dir + "/scene.yaml");
  try {
    write_frame_directory(frame(), dir);
    FAIL() << "wrote into a directory with other files";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), dir);
    EXPECT_NE(e.problem().find("notes.txt"), std::string::npos);
  }
  EXPECT_EQ(read_file(dir + "/notes.txt"), "mine");
  EXPECT_EQ(fs::last_write_time(dir + "/scene.yaml"), before);
  // A directory with only a foreign file: no frame file appears.
  const std::string other = fresh_dir("other");
  fs::create_directories(other);
  write_file_atomically(other + "/data.csv", "1,2");
  EXPECT_THROW(write_frame_directory(frame(), other), InputError);
  EXPECT_FALSE(fs::exists(other + "/scene.yaml"));
  EXPECT_FALSE(fs::exists(other + "/color.png"));
  // A path that is a file.
  EXPECT_THROW(write_frame_directory(frame(), other + "/data.csv"), InputError);
}

}  // namespace
}  // namespace mv
