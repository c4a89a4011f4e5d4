#include "view/drawables.h"

#include <gtest/gtest.h>

#include "geometry/error.h"
#include "geometry/fort_carson.h"

namespace mv {
namespace {

Display small_display() {
  Display d;
  d.title = "t";
  d.width = 64;
  d.height = 48;
  d.images.push_back(cv::Mat(48, 64, CV_8UC3, cv::Scalar(1, 2, 3)));
  d.overlay.background_image = 0;
  d.overlay.lines.add({0, 0}, {10, 10}, {1, 0, 0, 1}, 2);
  d.scene.quads.emplace_back().add({0, 0, 0}, {1, 0, 0}, {1, 1, 0}, {0, 1, 0}, {0, 0, 1, 1});
  auto& t = d.scene.textured.emplace_back();
  t.add({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0}, {63, 0}, {0, 47});
  return d;
}

// Returns the key of the InputError validate() throws, or "" when it accepts.
std::string rejected_key(const Display& d) {
  try {
    validate(d);
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "<display " + d.title + ">");
    return e.key();
  }
  return "";
}

TEST(Drawables, BuildersKeepTheVectorsInStep) {
  Quads q;
  q.reserve(250'000);
  for (int i = 0; i < 250'000; ++i)
    q.add({0, 0, float(i)}, {1, 0, float(i)}, {1, 1, float(i)}, {0, 1, float(i)}, {1, 1, 1, 1});
  EXPECT_EQ(q.size(), 250'000u);
  EXPECT_EQ(q.corners.size(), 1'000'000u);
  EXPECT_EQ(q.corners[4 * 7 + 2], Eigen::Vector3f(1, 1, 7));
  Lines3D l;
  l.add({1, 2, 3}, {4, 5, 6}, {0, 1, 0, 1}, 3);
  EXPECT_EQ(l.endpoints[1], Eigen::Vector3f(4, 5, 6));
  EXPECT_EQ(l.widths[0], 3.0f);
}

TEST(Drawables, ValidDisplayIsAccepted) { EXPECT_EQ(rejected_key(small_display()), ""); }

TEST(Drawables, ValidationNamesTheOffendingKey) {
  Display d = small_display();
  d.scene.quads[0].colors.push_back({});
  EXPECT_EQ(rejected_key(d), "scene.quads[0].corners");

  d = small_display();
  d.scene.textured[0].image = 3;
  EXPECT_EQ(rejected_key(d), "scene.textured[0].image");

  d = small_display();
  d.overlay.lines.widths[0] = 0;
  EXPECT_EQ(rejected_key(d), "overlay.lines.widths[0]");

  d = small_display();
  d.images[0] = cv::Mat(4, 4, CV_32FC1);
  EXPECT_EQ(rejected_key(d), "images[0]");

  d = small_display();
  d.width = 0;
  EXPECT_EQ(rejected_key(d), "size");

  d = small_display();
  std::get<OrbitCamera>(d.camera).distance = 0;
  EXPECT_EQ(rejected_key(d), "camera.distance");

  d = small_display();
  SensorCamera s;
  s.intrinsics = fort_carson::flir();
  s.intrinsics.su = -1;
  d.camera = s;
  EXPECT_EQ(rejected_key(d), "camera.intrinsics.su");
}

TEST(Drawables, EmptyLayer3DReportsEmpty) {
  Layer3D l;
  EXPECT_TRUE(l.empty());
  l.quads.emplace_back();
  EXPECT_TRUE(l.empty());
  l.points.add({0, 0, 0}, {});
  EXPECT_FALSE(l.empty());
}

}  // namespace
}  // namespace mv
