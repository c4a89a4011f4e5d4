#include "geometry/spinning_lidar.h"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "geometry/error.h"

namespace mv {
namespace {

constexpr double kDeg = std::numbers::pi / 180;

// The column of p's cell, -1 when it has none.
int col_of(const SpinningLidar& l, const Eigen::Vector3d& p) {
  const auto cell = l.cell_of(p);
  return cell ? cell->col : -1;
}

SpinningLidar hdl64() { return SpinningLidar::full_turn(SpinningLidar::even_beams(64, 2.0, -24.9), 2048); }

TEST(SpinningLidar, EvenBeamsRunFromTopToBottom) {
  const std::vector<double> b = SpinningLidar::even_beams(64, 2.0, -24.9);
  ASSERT_EQ(b.size(), 64u);
  EXPECT_NEAR(b.front(), 2.0 * kDeg, 1e-15);
  EXPECT_NEAR(b.back(), -24.9 * kDeg, 1e-15);
  EXPECT_NEAR(b[1] - b[0], -26.9 / 63 * kDeg, 1e-15);
}

TEST(SpinningLidar, ForwardIsTheMiddleColumnAndLeftIsAQuarterTurnBefore) {
  const SpinningLidar l = hdl64();
  // Straight ahead, level: azimuth 0 is column 1024 of 2048 (start pi, clockwise);
  // level lies between beams 4 (+0.29 deg) and 5 (-0.13 deg), nearer 5.
  const auto ahead = l.cell_of({10, 0, 0});
  ASSERT_TRUE(ahead);
  EXPECT_EQ(ahead->col, 1024);
  EXPECT_EQ(ahead->row, 5);
  EXPECT_DOUBLE_EQ(ahead->range_m, 10);
  // Left (+y) is azimuth +90 deg: clockwise from pi, a quarter turn = 512 columns.
  EXPECT_EQ(col_of(l, {0, 10, 0}), 512);
  EXPECT_EQ(col_of(l, {0, -10, 0}), 1536);
  // Straight behind is the seam: column 0 on either side of it.
  EXPECT_EQ(col_of(l, {-10, 1e-6, 0}), 0);
  EXPECT_EQ(col_of(l, {-10, -1e-6, 0}), 0);
  // Above the top beam by more than half a spacing, below the bottom one, the origin.
  EXPECT_FALSE(l.cell_of({10, 0, 10 * std::tan(3 * kDeg)}));
  EXPECT_FALSE(l.cell_of({10, 0, -10 * std::tan(26 * kDeg)}));
  EXPECT_FALSE(l.cell_of({0, 0, 0}));
}

TEST(SpinningLidar, CellCentresRoundTripThroughTheRay) {
  const SpinningLidar l = hdl64();
  std::mt19937 rng(7);
  std::uniform_int_distribution<int> row(0, 63), col(0, 2047);
  std::uniform_real_distribution<double> range(1, 100);
  for (int k = 0; k < 2000; ++k) {
    const int r = row(rng), c = col(rng);
    const double d = range(rng);
    const Eigen::Vector3d p = d * l.ray(r, c);
    EXPECT_NEAR(l.ray(r, c).norm(), 1.0, 1e-12);
    const auto cell = l.cell_of(p);
    ASSERT_TRUE(cell);
    EXPECT_EQ(cell->row, r);
    EXPECT_EQ(cell->col, c);
    EXPECT_NEAR(cell->range_m, d, 1e-9);
  }
}

TEST(SpinningLidar, APartialSweepRefusesAzimuthsOutsideIt) {
  // A 90 degree sweep counter-clockwise from -45 deg: 90 columns of 1 degree.
  SpinningLidar l;
  l.beam_elevation_rad = SpinningLidar::even_beams(16, 15, -15);
  l.azimuth_start_rad = -44.5 * kDeg;
  l.azimuth_step_rad = 1 * kDeg;
  l.azimuth_count = 90;
  l.clockwise = false;
  l.validate();
  // Column c is centred on -44.5 + c degrees: azimuth 0 is the edge of columns 44, 45.
  EXPECT_EQ(col_of(l, {10, 10 * std::tan(0.2 * kDeg), 0}), 45);
  EXPECT_EQ(col_of(l, {10, -10 * std::tan(0.2 * kDeg), 0}), 44);
  EXPECT_EQ(col_of(l, {10, 10 * std::tan(44.9 * kDeg), 0}), 89);
  EXPECT_FALSE(l.cell_of({10, 10 * std::tan(45.1 * kDeg), 0}));
  EXPECT_FALSE(l.cell_of({-10, 0, 0}));
  EXPECT_EQ(col_of(l, {10, -10 * std::tan(44.9 * kDeg), 0}), 0);
  EXPECT_FALSE(l.cell_of({10, -10 * std::tan(45.1 * kDeg), 0}));
}

TEST(SpinningLidar, ValidateNamesTheField) {
  const auto rejects = [](SpinningLidar l, const std::string& field) {
    try {
      l.validate();
      ADD_FAILURE() << field << " accepted";
    } catch (const InputError& e) {
      EXPECT_EQ(e.key(), field) << e.what();
    }
  };
  EXPECT_NO_THROW(hdl64().validate());
  SpinningLidar l = hdl64();
  l.beam_elevation_rad = {0.1, 0.2};
  rejects(l, "beam_elevation_rad");
  l = hdl64();
  l.beam_elevation_rad.clear();
  rejects(l, "beam_elevation_rad");
  l = hdl64();
  l.azimuth_step_rad = 0;
  rejects(l, "azimuth_step_rad");
  l = hdl64();
  l.azimuth_count = 4096;  // two turns
  rejects(l, "azimuth_count");
  l = hdl64();
  l.max_range_m = NAN;
  rejects(l, "max_range_m");
}

}  // namespace
}  // namespace mv
