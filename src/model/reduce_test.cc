#include "model/reduce.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "geometry/error.h"
#include "model/import.h"
#include "model/test_support.h"

namespace mv {
namespace {

using test::Soup;

Model model_of(const Soup& s) {
  return build_brep("soup", s.positions, s.triangles, std::vector<int>(s.triangles.size(), 0), {Surface{"hull", Material{}}});
}

TEST(ReduceModel, AFineSphereLosesMostTrianglesButStaysWithinTheTolerance) {
  const Model fine = model_of(test::uv_sphere(1.0, 48, 96));
  ReductionOptions o;
  o.footprint_m = 0.1;  // tolerance 0.25 footprints = 2.5 cm
  ReductionReport r;
  const Model coarse = reduce_model(fine, o, &r);
  EXPECT_TRUE(r.reduced);
  EXPECT_LT(r.median_edge_m, 0.1);  // 6.5 cm facets
  EXPECT_EQ(r.triangles_before, fine.triangle_count());
  EXPECT_EQ(r.triangles_after, coarse.triangle_count());
  EXPECT_LT(r.triangles_after * 4, r.triangles_before) << r.triangles_before << " -> " << r.triangles_after;
  EXPECT_LT(r.edges_after, r.edges_before);
  // Collapses keep original vertices, so the surface lies inside the sphere; how deep is
  // bounded by meshoptimizer's quadric error (distances to the original faces' planes),
  // an estimate rather than a strict bound: triangle centres may lie up to 1.5x deeper.
  for (const Face& f : coarse.faces)
    for (const auto& t : f.triangles) {
      const Eigen::Vector3d c = (coarse.vertices[t[0]] + coarse.vertices[t[1]] + coarse.vertices[t[2]]) / 3.0;
      EXPECT_GT(c.norm(), 1.0 - 1.5 * 0.025);
    }
  // Still closed and outward: the enclosed volume is the sphere's within a few percent.
  const double v = test::signed_volume(coarse.vertices, test::all_triangles(coarse));
  EXPECT_NEAR(v, 4.0 / 3.0 * std::numbers::pi, 0.05 * 4.0 / 3.0 * std::numbers::pi);
}

TEST(ReduceModel, APartBelowTwoFootprintsIsDroppedAndTheBodyKept) {
  Soup s = test::box_soup({-2, 0, -1}, {2, 2, 1});
  const Soup tiny = test::box_soup({2.2, 1, 0}, {2.25, 1.05, 0.05});  // a 5 cm mirror, 8.7 cm diagonal
  const int base = static_cast<int>(s.positions.size());
  s.positions.insert(s.positions.end(), tiny.positions.begin(), tiny.positions.end());
  for (auto t : tiny.triangles) s.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  ReductionOptions o;
  o.footprint_m = 0.1;  // parts below 0.2 m go
  o.coarse_median_edge_footprints = 0;  // reduce even though the body's edges are long
  ReductionReport r;
  const Model m = reduce_model(model_of(s), o, &r);
  EXPECT_EQ(r.parts_dropped, 1u);
  EXPECT_EQ(m.faces.size(), 6u);
  EXPECT_EQ(m.edges.size(), 12u);
  EXPECT_TRUE(m.bbox_max().isApprox(Eigen::Vector3d(2, 2, 1), 1e-12)) << m.bbox_max().transpose();
  EXPECT_NEAR(test::signed_volume(m.vertices, test::all_triangles(m)), 16.0, 1e-9);
}

TEST(ReduceModel, AModelSmallerThanItsFootprintIsKeptAsItWas) {
  const Model small = model_of(test::box_soup({0, 0, 0}, {0.05, 0.05, 0.05}));
  ReductionOptions o;
  o.footprint_m = 1.0;
  ReductionReport r;
  const Model m = reduce_model(small, o, &r);
  EXPECT_EQ(r.parts_dropped, 1u);
  EXPECT_EQ(m.triangle_count(), small.triangle_count());
  EXPECT_EQ(m.faces.size(), 6u);
}

TEST(ReduceModel, AModelWhoseEdgesAreLongerThanTheFootprintIsAlreadyCoarse) {
  Soup s = test::box_soup({-2, 0, -1}, {2, 2, 1});  // 2-4 m edges (median 2 m)
  const Model m = model_of(s);
  ReductionOptions o;
  o.footprint_m = 1.9;
  ReductionReport r;
  reduce_model(m, o, &r);
  EXPECT_FALSE(r.reduced);
  EXPECT_NEAR(r.median_edge_m, 2.0, 1e-12);
  o.footprint_m = 2.1;  // now the median edge is below one footprint
  reduce_model(m, o, &r);
  EXPECT_TRUE(r.reduced);
}

TEST(ReduceModel, BadOptionsAreNamed) {
  const Model box = model_of(test::box_soup({0, 0, 0}, {1, 1, 1}));
  ReductionOptions o;
  o.footprint_m = 0;
  EXPECT_THROW(reduce_model(box, o), InputError);
  o.footprint_m = 0.1;
  o.merge_angle_deg = 90;
  try {
    reduce_model(box, o);
    FAIL() << "a 90 degree merge angle was accepted";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("merge_angle_deg"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace mv
