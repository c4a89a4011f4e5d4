// Tests of view/scene_views.h's displays that need no GL: what they put in a Display.
#include "view/scene_views.h"

#include <gtest/gtest.h>

#include <string>

#include "model/import.h"
#include "model/reduce.h"
#include "model/test_support.h"

namespace mv {
namespace {

TEST(SceneViews, ReducedModelIsTheMatchersReductionAtTheCameraFootprint) {
  // A 9,000-triangle sphere of 2 m diameter in the default scene: 100 m in front of the
  // colour camera (su 978, sv 947), so one pixel there is 100 / 978 m.
  const test::Soup s = test::uv_sphere(1.0, 48, 96);
  const Model fine =
      build_brep("sphere", s.positions, s.triangles, std::vector<int>(s.triangles.size(), 0), {Surface{"hull", Material{}}});
  SceneData data;
  data.models.push_back(fine);
  const Scene scene = default_scene();
  ASSERT_NEAR((scene.platform_from_world * scene.models.at(0).world_from_model).translation.z(), 100.0, 1e-9);
  SceneViews views(scene, data);
  ASSERT_EQ(views.unavailable_reason("model-reduced"), "");
  ReductionOptions o;
  o.footprint_m = 100.0 / 978.0;
  const Model expected = reduce_model(fine, o);
  ASSERT_LT(expected.triangle_count() * 4, fine.triangle_count());
  ViewOptions vo;
  vo.width = 64, vo.height = 48;
  const Display d = views.build("model-reduced", vo);
  EXPECT_NE(d.title.find("model reduced to 0.102 m (" + std::to_string(expected.triangle_count()) + " triangles"),
            std::string::npos)
      << d.title;
  EXPECT_NE(d.title.find("the mesh has " + std::to_string(fine.triangle_count())), std::string::npos) << d.title;
}

}  // namespace
}  // namespace mv
