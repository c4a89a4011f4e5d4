#include "geometry/spinning_lidar.h"

#include <algorithm>
#include <cmath>
#include <numbers>

#include "geometry/error.h"

namespace mv {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

// Angle wrapped into [0, 2 pi).
double wrapped(double a) {
  a = std::fmod(a, kTwoPi);
  return a < 0 ? a + kTwoPi : a;
}

}  // namespace

void SpinningLidar::validate() const {
  const auto bad = [](const char* field, const std::string& what) { throw InputError("<lidar>", field, what); };
  if (beam_elevation_rad.empty() || beam_elevation_rad.size() > 1024)
    bad("beam_elevation_rad", "needs 1 to 1024 beams, has " + std::to_string(beam_elevation_rad.size()));
  for (std::size_t i = 0; i < beam_elevation_rad.size(); ++i) {
    const double e = beam_elevation_rad[i];
    if (!(std::isfinite(e) && std::abs(e) < std::numbers::pi / 2))
      bad("beam_elevation_rad", "beam " + std::to_string(i) + ": elevation must be finite, within (-90, 90) degrees");
    if (i > 0 && !(e < beam_elevation_rad[i - 1]))
      bad("beam_elevation_rad", "beam " + std::to_string(i) + ": elevations must decrease from row 0 down");
  }
  if (!(std::isfinite(azimuth_start_rad))) bad("azimuth_start_rad", "must be finite");
  if (!(std::isfinite(azimuth_step_rad) && azimuth_step_rad > 0)) bad("azimuth_step_rad", "must be finite and > 0");
  if (azimuth_count < 1 || azimuth_count > 65536) bad("azimuth_count", "must be 1 to 65536");
  if (azimuth_count * azimuth_step_rad > kTwoPi * (1 + 1e-9))
    bad("azimuth_count", "count x step is more than one turn");
  if (!(std::isfinite(max_range_m) && max_range_m > 0)) bad("max_range_m", "must be finite and > 0");
}

std::vector<double> SpinningLidar::even_beams(int rows, double top_deg, double bottom_deg) {
  std::vector<double> out(static_cast<std::size_t>(std::max(rows, 0)));
  for (int i = 0; i < rows; ++i) {
    const double t = rows == 1 ? 0.0 : static_cast<double>(i) / (rows - 1);
    out[static_cast<std::size_t>(i)] = (top_deg + t * (bottom_deg - top_deg)) * std::numbers::pi / 180;
  }
  return out;
}

SpinningLidar SpinningLidar::full_turn(std::vector<double> beams, int cols, double max_range_m) {
  SpinningLidar l;
  l.beam_elevation_rad = std::move(beams);
  l.azimuth_start_rad = std::numbers::pi;
  l.azimuth_count = cols;
  l.azimuth_step_rad = cols > 0 ? kTwoPi / cols : 0;
  l.clockwise = true;
  l.max_range_m = max_range_m;
  return l;
}

double SpinningLidar::azimuth_of_col(double col) const {
  return azimuth_start_rad + (clockwise ? -1 : 1) * col * azimuth_step_rad;
}

std::optional<SpinningLidar::Cell> SpinningLidar::cell_of(const Eigen::Vector3d& p) const {
  const double flat = std::hypot(p.x(), p.y());
  const double range = std::hypot(flat, p.z());
  if (!(range > 0) || !std::isfinite(range)) return std::nullopt;
  const double elevation = std::atan2(p.z(), flat);
  const std::vector<double>& b = beam_elevation_rad;
  // The first beam at or below the elevation (the table decreases).
  const auto below = std::lower_bound(b.begin(), b.end(), elevation, std::greater<>());
  int row;
  if (below == b.begin()) {
    row = 0;
  } else if (below == b.end()) {
    row = rows() - 1;
  } else {
    const int i = static_cast<int>(below - b.begin());
    row = (b[i - 1] - elevation) <= (elevation - b[i]) ? i - 1 : i;
  }
  if (b.size() > 1) {  // outside the fan by more than half the outer spacing
    const double top_half = (b[0] - b[1]) / 2, bottom_half = (b[b.size() - 2] - b.back()) / 2;
    if (elevation > b[0] + top_half || elevation < b.back() - bottom_half) return std::nullopt;
  }
  const std::optional<int> col = col_of_azimuth(std::atan2(p.y(), p.x()));
  if (!col) return std::nullopt;
  return Cell{row, *col, range};
}

std::optional<int> SpinningLidar::col_of_azimuth(double azimuth) const {
  if (!std::isfinite(azimuth)) return std::nullopt;
  // Measured from the first column's leading edge, half a step before its centre.
  const double from_edge =
      wrapped((clockwise ? azimuth_start_rad - azimuth : azimuth - azimuth_start_rad) + azimuth_step_rad / 2);
  auto col = static_cast<long>(std::floor(from_edge / azimuth_step_rad));
  const bool full = azimuth_count * azimuth_step_rad > kTwoPi * (1 - 1e-9);
  if (full && col >= azimuth_count) col = 0;  // rounding at the seam (a full turn's last edge is column 0's)
  if (col < 0 || col >= azimuth_count) return std::nullopt;
  return static_cast<int>(col);
}

Eigen::Vector3d SpinningLidar::ray(double row, double col) const {
  const double r = std::clamp(row, 0.0, static_cast<double>(rows() - 1));
  const int i = std::min(static_cast<int>(r), rows() - 1);
  const double f = r - i;
  const double elevation = i + 1 < rows() ? (1 - f) * beam_elevation_rad[i] + f * beam_elevation_rad[i + 1]
                                          : beam_elevation_rad[i];
  const double azimuth = azimuth_of_col(col);
  return {std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth), std::sin(elevation)};
}

}  // namespace mv
