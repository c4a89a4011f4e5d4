// sensor/range_image.h
// LADAR range images: metres along each pixel's ray (the D of eq 13-16), with the
// file encoding converted at this I/O boundary only (paper §3.2).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "geometry/fort_carson.h"

namespace mv {

// How a range image file (16-bit single-channel PNG) encodes range.
//   raw_counts:  range_m = raw * max_range_m / max_raw (paper §3.2: raw * 1074/4095 ft);
//                0 means "no return" (dropout, or nothing within the maximum range);
//                values above max_raw are invalid.
//   millimetres: range_m = value / 1000; 0 means "no return" (max 65.535 m).
struct RangeUnits {
  enum class Encoding { raw_counts, millimetres } encoding = Encoding::raw_counts;
  double max_range_m = fort_carson::kLadarMaxRangeFt * fort_carson::kMetresPerFoot;  // range of max_raw (raw_counts only)
  int max_raw = fort_carson::kLadarMaxRaw;  // largest raw count (12-bit LADAR; raw_counts only)
  bool operator==(const RangeUnits&) const = default;
};

// Throws InputError(file, "range_units...", ...) unless max_range_m is finite and
// positive and max_raw is in [1, 65535] (checked for raw_counts only).
void validate(const RangeUnits& units, const std::string& file = "<range units>");

// A range image: width x height pixels, row-major (index v * width + u), each the
// distance in metres from the sensor origin along the pixel's ray; NaN = no return.
struct RangeImage {
  int width = 0, height = 0;
  std::vector<float> range_m;

  // width x height pixels, all "no return".
  static RangeImage no_returns(int width, int height);
  // Range at column u, row v (metres, NaN = no return). Throws std::out_of_range
  // outside the image.
  float at(int u, int v) const;
  bool has_return(int u, int v) const;
  std::size_t return_count() const;
};

// Reads a 16-bit single-channel image (PNG) and converts it to metres. Throws
// InputError(path, ...) for a missing, empty, truncated or undecodable file, an
// image that is not 16-bit single channel, the wrong size, or (raw_counts) a count
// above units.max_raw ("pixel (u, v): count 4200 above max_raw 4095").
RangeImage load_range_image(const std::string& path, const RangeUnits& units, int expected_width,
                            int expected_height);

// Writes `image` as a 16-bit single-channel image (format by extension: .png, .tif,
// .pgm), atomically. Each range rounds to the nearest count (or millimetre); NaN and
// ranges beyond the largest encodable range become 0 (no return); a positive range
// that would round to 0 is written as 1 so that it stays a return. Throws
// InputError(path, ...) for a negative range, a range_m whose size is not
// width x height, or a failed write.
void save_range_image(const std::string& path, const RangeImage& image, const RangeUnits& units);

// One sample's encoding, as save_range_image does it (0 = no return). Throws
// InputError("<range units>", ...) for a negative range or invalid units.
std::uint16_t range_to_raw(double range_m, const RangeUnits& units);
// Metres for one stored sample; NaN for 0 (no return). Throws
// InputError("<range units>", ...) for a raw count above max_raw or invalid units.
double raw_to_range(std::uint16_t raw, const RangeUnits& units);

}  // namespace mv
