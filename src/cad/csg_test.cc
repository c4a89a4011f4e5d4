// CSG evaluation against closed forms: volumes and bounds of boolean results (mm),
// every region closed and consistently oriented.
#include "cad/csg.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <string>

#include "geometry/error.h"

namespace mv::brlcad {
namespace {

constexpr double kPi = std::numbers::pi;

const char* kHeader = "title {csg test}\nunits mm\n";

std::string box(const std::string& name, double x0, double y0, double z0, double x1, double y1, double z1) {
  auto v = [](double x, double y, double z) {
    return "{" + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(z) + "}";
  };
  return "put {" + name + "} arb8 V1 " + v(x0, y0, z0) + " V2 " + v(x1, y0, z0) + " V3 " + v(x1, y1, z0) + " V4 " +
         v(x0, y1, z0) + " V5 " + v(x0, y0, z1) + " V6 " + v(x1, y0, z1) + " V7 " + v(x1, y1, z1) + " V8 " +
         v(x0, y1, z1) + "\n";
}

struct Evaluated {
  std::vector<RegionMesh> regions;
  CsgReport report;
};

Evaluated evaluate(const std::string& text, const std::string& object) {
  const Database db = parse_asc(text, "test.asc");
  Evaluated e;
  e.regions = evaluate_object(db, object, CsgOptions{}, "test.asc", &e.report);
  return e;
}

Eigen::AlignedBox3d bounds(const TriangleMesh& m) {
  Eigen::AlignedBox3d b;
  for (const Eigen::Vector3d& p : m.positions) b.extend(p);
  return b;
}

// One closed region whose volume is within 0.5% of `volume` and whose bounds are
// within 0.5% of the box's size of [lo, hi].
void expect_solid(const Evaluated& e, double volume, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  ASSERT_EQ(e.regions.size(), 1u);
  const TriangleMesh& m = e.regions[0].mesh;
  ASSERT_FALSE(m.triangles.empty());
  EXPECT_TRUE(is_closed_and_oriented(m));
  EXPECT_TRUE(e.regions[0].closed);
  EXPECT_EQ(e.regions[0].booleans_failed, 0);
  EXPECT_NEAR(mesh_volume(m), volume, 0.005 * volume);
  const Eigen::AlignedBox3d b = bounds(m);
  const double tol = 0.005 * (hi - lo).maxCoeff();
  for (int i = 0; i < 3; ++i) {
    EXPECT_NEAR(b.min()[i], lo[i], tol) << "axis " << i;
    EXPECT_NEAR(b.max()[i], hi[i], tol) << "axis " << i;
  }
}

TEST(Csg, BoxMinusCylinderThroughIt) {
  const Evaluated e = evaluate(std::string(kHeader) + box("box.s", 0, 0, 0, 100, 100, 100) +
                                   "put {hole.s} tgc V {50 50 -10} H {0 0 120} A {20 0 0} B {0 20 0} C {20 0 0} D {0 20 0}\n"
                                   "put {part.r} comb region yes tree {- {l box.s} {l hole.s}}\n",
                               "part.r");
  expect_solid(e, 1e6 - kPi * 20 * 20 * 100, {0, 0, 0}, {100, 100, 100});
  EXPECT_EQ(e.report.booleans, 1u);
}

TEST(Csg, FlushHoleWithCoincidentCapsIsResolvedExactly) {
  // The cylinder's caps lie exactly in the box's top and bottom faces: the case CSG
  // models are full of, which a tolerance-based boolean gets wrong.
  const Evaluated e = evaluate(std::string(kHeader) + box("box.s", 0, 0, 0, 100, 100, 100) +
                                   "put {hole.s} tgc V {50 50 0} H {0 0 100} A {20 0 0} B {0 20 0} C {20 0 0} D {0 20 0}\n"
                                   "put {part.r} comb region yes tree {- {l box.s} {l hole.s}}\n",
                               "part.r");
  expect_solid(e, 1e6 - kPi * 20 * 20 * 100, {0, 0, 0}, {100, 100, 100});
}

// A tube written as BRL-CAD descriptions write it: outer minus a coaxial inner of the
// same base and height, here a truncated cone (radii 40 -> 30, bore 25 -> 15) tilted off
// the axes, with a second, narrower coaxial cutter inside the first and a cross hole.
// The bore is tessellated directly (no boolean for it); the volume is the frustums'.
TEST(Csg, CoaxialTubeIsBoredWithoutABoolean) {
  const auto frustum = [](double r0, double r1, double h) { return kPi * h * (r0 * r0 + r0 * r1 + r1 * r1) / 3; };
  // Axis along (0, 0.6, 0.8), length 100; a, b perpendicular to it and to each other.
  const std::string tgc = "tgc V {10 20 30} H {0 60 80} ";
  const auto ends = [](double r0, double r1) {
    const auto vec = [](double x, double y, double z) {
      return "{" + std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(z) + "}";
    };
    return "A " + vec(r0, 0, 0) + " B " + vec(0, 0.8 * r0, -0.6 * r0) + " C " + vec(r1, 0, 0) + " D " +
           vec(0, 0.8 * r1, -0.6 * r1) + "\n";
  };
  const std::string text = std::string(kHeader) + "put {outer.s} " + tgc + ends(40, 30) + "put {inner.s} " + tgc +
                           ends(25, 15) + "put {thin.s} " + tgc + ends(10, 5) +
                           "put {tube.r} comb region yes tree {- {- {l outer.s} {l inner.s}} {l thin.s}}\n";
  const Evaluated e = evaluate(text, "tube.r");
  ASSERT_EQ(e.regions.size(), 1u);
  const TriangleMesh& m = e.regions[0].mesh;
  EXPECT_TRUE(is_closed_and_oriented(m));
  EXPECT_EQ(e.report.booleans, 0u);
  const double volume = frustum(40, 30, 100) - frustum(25, 15, 100);
  EXPECT_NEAR(mesh_volume(m), volume, 0.005 * volume);

  // A bore as wide as the outer at both ends leaves nothing; one that breaks through
  // one end only is a boolean as before.
  const Evaluated gone = evaluate(std::string(kHeader) + "put {outer.s} " + tgc + ends(40, 30) + "put {same.s} " +
                                      tgc + ends(40, 30) + "put {r} comb region yes tree {- {l outer.s} {l same.s}}\n",
                                  "r");
  ASSERT_EQ(gone.regions.size(), 1u);
  EXPECT_TRUE(gone.regions[0].mesh.triangles.empty());
  const Evaluated through = evaluate(std::string(kHeader) + "put {outer.s} " + tgc + ends(40, 30) +
                                         "put {wide.s} " + tgc + ends(20, 35) +
                                         "put {r} comb region yes tree {- {l outer.s} {l wide.s}}\n",
                                     "r");
  EXPECT_EQ(through.report.booleans, 1u);
}

TEST(Csg, TwoBoxesSharingAFaceUniteIntoOneSolid) {
  const Evaluated e = evaluate(std::string(kHeader) + box("a.s", 0, 0, 0, 100, 50, 20) + box("b.s", 100, 0, 0, 160, 50, 20) +
                                   "put {part.r} comb region yes tree {u {l a.s} {l b.s}}\n",
                               "part.r");
  expect_solid(e, 160.0 * 50 * 20, {0, 0, 0}, {160, 50, 20});
  EXPECT_EQ(e.report.booleans, 1u);  // touching bounds: corefined, not concatenated
}

TEST(Csg, IntersectionOfTwoSpheresIsALens) {
  const double r = 50, d = 60;  // lens volume pi (4r + d)(2r - d)^2 / 12
  const Evaluated e = evaluate(std::string(kHeader) +
                                   "put {a.s} ell V {0 0 0} A {50 0 0} B {0 50 0} C {0 0 50}\n"
                                   "put {b.s} ell V {60 0 0} A {50 0 0} B {0 50 0} C {0 0 50}\n"
                                   "put {lens.r} comb region yes tree {+ {l a.s} {l b.s}}\n",
                               "lens.r");
  // The lens spans x in [d - r, r] and its rim radius is sqrt(r^2 - (d/2)^2) = 40.
  expect_solid(e, kPi * (4 * r + d) * (2 * r - d) * (2 * r - d) / 12, {d - r, -40, -40}, {r, 40, 40});
}

TEST(Csg, TorusRegion) {
  const Evaluated e = evaluate(std::string(kHeader) + "put {t.s} tor V {10 20 30} H {0 0 1} r_a 80 r_h 15\n"
                                                      "put {t.r} comb region yes tree {l t.s}\n",
                               "t.r");
  expect_solid(e, 2 * kPi * kPi * 80 * 15 * 15, {10 - 95, 20 - 95, 30 - 15}, {10 + 95, 20 + 95, 30 + 15});
}

TEST(Csg, Arb8WedgeWithRepeatedVertices) {
  // ARB6: a triangular prism 100 long (x), base 60 (y), height 40 (z) over y = 0.
  const Evaluated e =
      evaluate(std::string(kHeader) +
                   "put {w.s} arb8 V1 {0 0 0} V2 {100 0 0} V3 {100 60 0} V4 {0 60 0} V5 {0 0 40} V6 {100 0 40} V7 {100 0 40} "
                   "V8 {0 0 40}\nput {w.r} comb region yes tree {l w.s}\n",
               "w.r");
  expect_solid(e, 0.5 * 60 * 40 * 100, {0, 0, 0}, {100, 60, 40});
}

TEST(Csg, PipeWithANinetyDegreeBend) {
  // Centre line (0,0,0) -> (100,0,0) -> (100,100,0), bend radius 30: two straight runs
  // of 100 - 30 and a quarter circle of radius 30.
  const double od = 20, bend = 30, length = 2 * (100 - bend) + kPi / 2 * bend;
  const Evaluated e = evaluate(std::string(kHeader) +
                                   "put {p.s} pipe V0 {0 0 0} O0 20 I0 0 R0 30 V1 {100 0 0} O1 20 I1 0 R1 30 "
                                   "V2 {100 100 0} O2 20 I2 0 R2 30\nput {p.r} comb region yes tree {l p.s}\n",
                               "p.r");
  expect_solid(e, kPi / 4 * od * od * length, {0, -10, -10}, {110, 100, 10});
}

TEST(Csg, PlacementMatricesComposeDownTheTree) {
  // The region is placed by a group's matrix: translated by (1000, 0, 0), scaled by 2
  // through the homogeneous element (1/0.5).
  const Evaluated e = evaluate(std::string(kHeader) + box("b.s", 0, 0, 0, 10, 20, 30) +
                                   "put {b.r} comb region yes tree {l b.s}\n"
                                   "put {g} comb region no tree {l b.r {1 0 0 500 0 1 0 0 0 0 1 0 0 0 0 0.5}}\n",
                               "g");
  expect_solid(e, 8 * 10 * 20 * 30, {1000, 0, 0}, {1020, 40, 60});
}

TEST(Csg, SubtractionAboveRegionLevelCutsEveryRegionBelow) {
  const Evaluated e = evaluate(std::string(kHeader) + box("a.s", 0, 0, 0, 10, 10, 10) + box("b.s", 20, 0, 0, 30, 10, 10) +
                                   box("cut.s", 5, -1, -1, 25, 11, 11) +
                                   "put {a.r} comb region yes tree {l a.s}\nput {b.r} comb region yes tree {l b.s}\n"
                                   "put {g} comb region no tree {- {u {l a.r} {l b.r}} {l cut.s}}\n",
                               "g");
  ASSERT_EQ(e.regions.size(), 2u);
  for (const RegionMesh& r : e.regions) EXPECT_NEAR(mesh_volume(r.mesh), 500.0, 1e-6) << r.name;
}

TEST(Csg, AirRegionsAreSpaceNotMaterial) {
  const Evaluated e = evaluate(std::string(kHeader) + box("hull.s", 0, 0, 0, 10, 10, 10) + box("air.s", 1, 1, 1, 9, 9, 9) +
                                   "put {hull.r} comb region yes tree {l hull.s}\nput {crew.r} comb region yes tree {l air.s}\n"
                                   "attr set {crew.r} {region} {R} {aircode} {2}\n"
                                   "put {g} comb region no tree {u {l hull.r} {l crew.r}}\n",
                               "g");
  ASSERT_EQ(e.regions.size(), 1u);
  EXPECT_EQ(e.regions[0].name, "hull.r");
}

TEST(Csg, DisjointOperandsAreDecidedWithoutCorefinement) {
  const Evaluated e = evaluate(std::string(kHeader) + box("a.s", 0, 0, 0, 10, 10, 10) + box("far.s", 50, 0, 0, 60, 10, 10) +
                                   "put {r} comb region yes tree {- {u {l a.s} {l far.s}} {l far.s}}\n",
                               "r");
  // (a u far) - far: the union concatenates (apart), the subtraction then overlaps.
  ASSERT_EQ(e.regions.size(), 1u);
  EXPECT_NEAR(mesh_volume(e.regions[0].mesh), 1000.0, 1e-6);
  EXPECT_EQ(e.report.booleans_skipped, 1u);
  EXPECT_EQ(e.report.booleans, 1u);
}

TEST(Csg, RegionSharedByTwoObjectsAtTheSamePlacementIsEvaluatedOnce) {
  // Like the M35's all.g and cab.g: both groups hold the cab region. Group g2 also
  // holds it moved by 100 mm, which is a different solid and stays.
  const Database db = parse_asc(std::string(kHeader) + box("cab.s", 0, 0, 0, 10, 10, 10) +
                                    box("bed.s", 20, 0, 0, 30, 10, 10) +
                                    "put {cab.r} comb region yes tree {l cab.s}\nput {bed.r} comb region yes tree {l bed.s}\n"
                                    "put {g1} comb region no tree {u {l cab.r} {l bed.r}}\n"
                                    "put {g2} comb region no tree {u {l cab.r} {l cab.r {1 0 0 100 0 1 0 0 0 0 1 0 0 0 0 1}}}\n",
                                "test.asc");
  CsgReport report;
  const std::vector<RegionMesh> out = evaluate_objects(db, {"g1", "g2"}, CsgOptions{}, "test.asc", &report);
  ASSERT_EQ(out.size(), 3u);
  EXPECT_EQ(report.duplicate_regions, 1u);
  EXPECT_EQ(report.regions, 3u);
  EXPECT_EQ(out[0].path, "g1/cab.r");  // the first object's path names the shared one
  EXPECT_EQ(out[1].name, "bed.r");
  EXPECT_EQ(out[2].name, "cab.r");
  EXPECT_NEAR(bounds(out[2].mesh).min().x(), 100.0, 1e-9);
  for (const RegionMesh& r : out) EXPECT_NEAR(mesh_volume(r.mesh), 1000.0, 1e-6) << r.path;
}

TEST(Csg, UnknownObjectAndLimitsAreInputErrors) {
  const Database db = parse_asc(std::string(kHeader) + box("a.s", 0, 0, 0, 10, 10, 10) +
                                    "put {r} comb region yes tree {u {l a.s} {l a.s}}\n",
                                "test.asc");
  EXPECT_THROW(evaluate_object(db, "nothing", CsgOptions{}, "test.asc"), InputError);
  CsgOptions few;
  few.max_leaf_instances = 1;
  EXPECT_THROW(evaluate_object(db, "r", few, "test.asc"), InputError);
  CsgOptions bad;
  bad.threads = -1;
  EXPECT_THROW(bad.validate(), InputError);
}

}  // namespace
}  // namespace mv::brlcad
