// Region evaluations in worker processes: results come back intact, and a worker that
// crashes, hangs or reports bad input costs only its region (cad/csg_workers.h); a
// real CGAL 5.5 corefinement that never ends is abandoned after the time limit.
#include "cad/csg_workers.h"

#include <gtest/gtest.h>

#include <csignal>
#include <cstdlib>
#include <string>
#include <unistd.h>

#include "cad/csg.h"
#include "geometry/error.h"

namespace mv::brlcad {
namespace {

using detail::evaluate_in_workers;
using detail::WorkerLimits;

RegionMesh numbered(std::size_t i) {
  RegionMesh r;
  r.mesh.positions = {{double(i), 0.5, -1.25}, {1e-300, 3.0, 7.0}, {0, 0, double(i) / 3}};
  r.mesh.triangles = {{0, 1, 2}};
  r.triangles_tessellated = 10 + i;
  r.booleans = int(i);
  r.booleans_failed = 1;
  r.closed = false;
  return r;
}

RegionMesh fallen_back(std::size_t i, const std::string& why) {
  RegionMesh r;
  r.triangles_tessellated = 1000 + i;
  r.failure = why;
  return r;
}

TEST(CsgWorkers, ResultsComeBackBitForBit) {
  WorkerLimits limits;
  limits.workers = 3;
  const std::vector<RegionMesh> out = evaluate_in_workers(7, numbered, fallen_back, limits);
  ASSERT_EQ(out.size(), 7u);
  for (std::size_t i = 0; i < out.size(); ++i) {
    const RegionMesh want = numbered(i);
    EXPECT_EQ(out[i].mesh.positions, want.mesh.positions);
    EXPECT_EQ(out[i].mesh.triangles, want.mesh.triangles);
    EXPECT_EQ(out[i].triangles_tessellated, want.triangles_tessellated);
    EXPECT_EQ(out[i].booleans, want.booleans);
    EXPECT_EQ(out[i].booleans_failed, 1);
    EXPECT_FALSE(out[i].closed);
    EXPECT_TRUE(out[i].failure.empty());
  }
}

TEST(CsgWorkers, CrashAndHangCostOnlyTheirRegion) {
  WorkerLimits limits;
  limits.workers = 2;
  limits.seconds_per_region = 2;  // ample for the quick regions on a loaded machine
  const auto evaluate = [](std::size_t i) {
    if (i == 1) std::abort();  // a kernel crash
    if (i == 3)
      for (;;) ::pause();  // a kernel that never returns
    if (i == 4) ::_exit(0);  // a worker that quits mid-task
    return numbered(i);
  };
  const std::vector<RegionMesh> out = evaluate_in_workers(6, evaluate, fallen_back, limits);
  ASSERT_EQ(out.size(), 6u);
  for (const std::size_t i : {0u, 2u, 5u}) {
    EXPECT_TRUE(out[i].failure.empty()) << i;
    EXPECT_EQ(out[i].mesh.positions, numbered(i).mesh.positions) << i;
  }
  for (const std::size_t i : {1u, 3u, 4u}) {
    EXPECT_FALSE(out[i].failure.empty()) << i;
    EXPECT_EQ(out[i].triangles_tessellated, 1000 + i) << i;  // the fallback's
  }
  EXPECT_NE(out[3].failure.find("within 2 s"), std::string::npos) << out[3].failure;
}

TEST(CsgWorkers, InputErrorsAreThrownHereWithTheirMessage) {
  const auto evaluate = [](std::size_t i) -> RegionMesh {
    if (i == 2) throw InputError("tank.asc", "line 7", "tor: zero normal H");
    return numbered(i);
  };
  try {
    evaluate_in_workers(4, evaluate, fallen_back, WorkerLimits{});
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "tank.asc");
    EXPECT_EQ(e.key(), "line 7");
    EXPECT_EQ(e.problem(), "tor: zero normal H");
  }
}

// Two boxes of the M35 (../shared/data/brlcad-vehicles/m35.asc, region r737 with one
// of its cutters): faces 1.5e-4 mm from coplanar and corners 2.4e-4 mm apart. CGAL 5.5's
// corefinement loops forever on them (in append_patches_to_triangle_mesh). The region
// comes back after the limit without the boolean: the base box, closed.
TEST(CsgWorkers, ABooleanThatNeverEndsIsAbandonedAfterTheLimit) {
  const std::string text =
      "I 4 v4\nm35 excerpt\n"
      "S 20 s737 737 4.892039062500e+03 -5.956298828125e+02 8.216899414063e+02 0.000000000000e+00 1.191260009766e+03 0.000000000000e+00 0.000000000000e+00 1.191260009766e+03 2.286000061035e+02 0.000000000000e+00 0.000000000000e+00 2.286000061035e+02 -7.493031311035e+01 0.000000000000e+00 0.000000000000e+00 -7.493031311035e+01 1.191260009766e+03 0.000000000000e+00 -7.493031311035e+01 1.191260009766e+03 2.286000061035e+02 -7.493031311035e+01 0.000000000000e+00 2.286000061035e+02\n"
      "S 20 s739 739 4.892039062500e+03 5.956298828125e+02 1.050289794922e+03 -1.706880340576e+02 4.838701171875e+02 0.000000000000e+00 -1.706880340576e+02 4.838701171875e+02 -2.286000061035e+02 0.000000000000e+00 0.000000000000e+00 -2.286000061035e+02 -7.950212097168e+01 -2.489204406738e+01 0.000000000000e+00 -2.501901550293e+02 4.589780273438e+02 0.000000000000e+00 -2.501901550293e+02 4.589780273438e+02 -2.286000061035e+02 -7.950212097168e+01 -2.489204406738e+01 -2.286000061035e+02\n"
      "C Y r737 1 0 2 737 1 100 0 0 0 0\n"
      "M u s737 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1 0\n"
      "M - s739 1 0 0 0 0 1 0 0 0 0 1 0 0 0 0 1 0\n";
  const Database db = parse_asc(text, "m35.asc");
  CsgOptions options;
  options.region_seconds = 1;
  CsgReport report;
  const std::vector<RegionMesh> out = evaluate_object(db, "r737", options, "m35.asc", &report);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_EQ(report.abandoned_regions, 1u);
  ASSERT_EQ(report.abandoned.size(), 1u);
  EXPECT_NE(report.abandoned[0].find("r737: its booleans did not finish within 1 s"), std::string::npos)
      << report.abandoned[0];
  EXPECT_EQ(out[0].booleans_failed, 1);
  EXPECT_TRUE(is_closed_and_oriented(out[0].mesh));
  const double box = (4892.0390625 - 4817.10874938965) * (595.6301269534999 + 595.6298828125) *
                     (1050.2899475098 - 821.6899414063);
  EXPECT_NEAR(mesh_volume(out[0].mesh), box, 1e-6 * box);
}

}  // namespace
}  // namespace mv::brlcad
