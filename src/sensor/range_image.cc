#include "sensor/range_image.h"

#include <cmath>
#include <limits>
#include <opencv2/core.hpp>
#include <stdexcept>

#include "geometry/error.h"
#include "sensor/image.h"

namespace mv {
namespace {

constexpr const char* kUnitsFile = "<range units>";
constexpr double kMillimetresPerMetre = 1000.0;
constexpr int kMaxMillimetres = std::numeric_limits<std::uint16_t>::max();

// Per-pixel conversions after validate(units); the public ones add the checks.
double metres_per_count(const RangeUnits& units) {
  return units.encoding == RangeUnits::Encoding::millimetres ? 1.0 / kMillimetresPerMetre
                                                             : units.max_range_m / units.max_raw;
}
int max_count(const RangeUnits& units) {
  return units.encoding == RangeUnits::Encoding::millimetres ? kMaxMillimetres : units.max_raw;
}

// Requires range_m >= 0 or NaN.
std::uint16_t encode(double range_m, const RangeUnits& units) {
  if (!(range_m > 0)) return 0;  // NaN or exactly 0: no return
  const double counts = std::round(range_m / metres_per_count(units));
  if (!(counts <= max_count(units))) return 0;  // beyond the encodable maximum (or +inf)
  return static_cast<std::uint16_t>(std::max(1.0, counts));
}

double decode(std::uint16_t raw, const RangeUnits& units) {
  if (raw == 0) return std::numeric_limits<double>::quiet_NaN();
  return raw * metres_per_count(units);
}

}  // namespace

void validate(const RangeUnits& units, const std::string& file) {
  if (units.encoding == RangeUnits::Encoding::millimetres) return;
  if (!std::isfinite(units.max_range_m) || units.max_range_m <= 0)
    throw InputError(file, "range_units.max_range_m", "must be finite and positive");
  if (units.max_raw < 1 || units.max_raw > kMaxMillimetres)
    throw InputError(file, "range_units.max_raw", "must be in [1, 65535], got " + std::to_string(units.max_raw));
}

RangeImage RangeImage::no_returns(int width, int height) {
  if (width < 0 || height < 0) throw std::invalid_argument("RangeImage::no_returns: negative size");
  RangeImage r;
  r.width = width;
  r.height = height;
  r.range_m.assign(static_cast<std::size_t>(width) * static_cast<std::size_t>(height),
                   std::numeric_limits<float>::quiet_NaN());
  return r;
}

float RangeImage::at(int u, int v) const {
  if (u < 0 || v < 0 || u >= width || v >= height)
    throw std::out_of_range("RangeImage::at(" + std::to_string(u) + ", " + std::to_string(v) + ") outside " +
                            std::to_string(width) + "x" + std::to_string(height));
  return range_m.at(static_cast<std::size_t>(v) * static_cast<std::size_t>(width) + static_cast<std::size_t>(u));
}

bool RangeImage::has_return(int u, int v) const { return !std::isnan(at(u, v)); }

std::size_t RangeImage::return_count() const {
  std::size_t n = 0;
  for (float r : range_m) n += std::isnan(r) ? 0 : 1;
  return n;
}

std::uint16_t range_to_raw(double range_m, const RangeUnits& units) {
  validate(units);
  if (range_m < 0) throw InputError(kUnitsFile, "range", "negative range " + std::to_string(range_m) + " m");
  return encode(range_m, units);
}

double raw_to_range(std::uint16_t raw, const RangeUnits& units) {
  validate(units);
  if (raw > max_count(units))
    throw InputError(kUnitsFile, "raw", "count " + std::to_string(raw) + " above max_raw " + std::to_string(units.max_raw));
  return decode(raw, units);
}

RangeImage load_range_image(const std::string& path, const RangeUnits& units, int expected_width,
                            int expected_height) {
  validate(units, path);
  const cv::Mat stored = read_image_file(path, expected_width, expected_height);
  if (stored.depth() != CV_16U || stored.channels() != 1)
    throw InputError(path, std::string("range image must be 16-bit single channel, this one is ") +
                               (stored.depth() == CV_16U ? "16" : "8") + "-bit with " +
                               std::to_string(stored.channels()) + " channel(s)");
  check_image_size(path, stored, expected_width, expected_height);
  RangeImage out = RangeImage::no_returns(stored.cols, stored.rows);
  const int limit = max_count(units);
  for (int v = 0; v < stored.rows; ++v) {
    const auto* row = stored.ptr<std::uint16_t>(v);
    for (int u = 0; u < stored.cols; ++u) {
      if (row[u] > limit)
        throw InputError(path, "pixel (" + std::to_string(u) + ", " + std::to_string(v) + "): count " +
                                   std::to_string(row[u]) + " above max_raw " + std::to_string(limit));
      out.range_m[static_cast<std::size_t>(v) * stored.cols + u] = static_cast<float>(decode(row[u], units));
    }
  }
  return out;
}

void save_range_image(const std::string& path, const RangeImage& image, const RangeUnits& units) {
  validate(units, path);
  if (image.width <= 0 || image.height <= 0)
    throw InputError(path, "range image has no pixels (" + std::to_string(image.width) + "x" +
                               std::to_string(image.height) + ")");
  if (image.range_m.size() != static_cast<std::size_t>(image.width) * static_cast<std::size_t>(image.height))
    throw InputError(path, "range image holds " + std::to_string(image.range_m.size()) + " values for " +
                               std::to_string(image.width) + "x" + std::to_string(image.height) + " pixels");
  cv::Mat stored(image.height, image.width, CV_16UC1);
  for (int v = 0; v < image.height; ++v) {
    auto* row = stored.ptr<std::uint16_t>(v);
    for (int u = 0; u < image.width; ++u) {
      const float r = image.range_m[static_cast<std::size_t>(v) * image.width + u];
      if (r < 0)
        throw InputError(path, "pixel (" + std::to_string(u) + ", " + std::to_string(v) + "): negative range " +
                                   std::to_string(r) + " m");
      row[u] = encode(r, units);
    }
  }
  write_image_file(path, stored);
}

}  // namespace mv
