// sensor/image.h
// Reading and writing sensor images (OpenCV matrices).
//
// Color images are cv::Mat CV_8UC3 in RGB order (OpenCV's own files are BGR; the
// swap happens here, at the I/O boundary, and nowhere else). Thermal images are
// CV_8UC1 or CV_16UC1 (grey levels; the thermal meaning belongs to sim/ and
// fusion/). Row v, column u is pixel (u, v) with pixel centres at integers.
#pragma once

#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <string_view>

#include "sensor/rig.h"

namespace mv {

// Loads the image of a sensor of `kind` and checks it is expected_width x
// expected_height pixels (the sensor's intrinsics).
//   color:   -> CV_8UC3 RGB. A grey file is expanded to RGB (equal channels), an alpha
//            channel is dropped, 16-bit samples are scaled to 8 bits (/257).
//   thermal: -> CV_8UC1 or CV_16UC1 as stored. A 3- or 4-channel file is converted to
//            grey (ITU-R 601 luma), keeping its 8 or 16 bits.
//   range:   treated like thermal (the raw single-channel file, e.g. for display);
//            load_range_image (sensor/range_image.h) gives metres.
// Throws InputError(path, ...) for a missing file, a directory, an empty, truncated
// or undecodable file, a sample depth other than 8 or 16 bits, or the wrong size
// ("image is 640x480 but the intrinsics say 720x480").
cv::Mat load_image(const std::string& path, SensorKind kind, int expected_width, int expected_height);

// Writes an image in the format its extension names (.png, .jpg/.jpeg, .tif/.tiff,
// .bmp, .pgm/.ppm), atomically (write_atomically). 3-channel images are taken as
// RGB and written as the file format's BGR; 1-channel images as grey. Throws
// InputError(path, ...) for an empty image, an unsupported extension or channel
// count, a depth the format cannot hold (e.g. 16-bit JPEG), or a failed write.
void save_image(const std::string& path, const cv::Mat& image);

// The pieces load_image / save_image and range_image.h share.
// Reads and decodes a whole image file as stored (cv::IMREAD_UNCHANGED, so channel
// order is OpenCV's BGR). A PNG must end in its IEND chunk and a JPEG in its EOI
// marker, because OpenCV decodes some truncated files partially without an error.
// Throws InputError(path, ...) as load_image.
// Limits before work: the width and height are read from the file's header and
// checked against `expected_width` x `expected_height` (when both are > 0) and
// against kMaxImageSide and kMaxImagePixels before anything is decoded, so an image
// bomb (a small file declaring 32768x32768) is refused without decoding it. Formats
// whose header this reader knows: PNG, JPEG, BMP, PGM/PPM/PBM, TIFF; others are refused.
cv::Mat read_image_file(const std::string& path, int expected_width = 0, int expected_height = 0);

inline constexpr int kMaxImageSide = 16384;               // pixels, either side
inline constexpr long long kMaxImagePixels = 1LL << 26;   // 64 Mpx: 256 MB as RGBA8

// The width and height an image file's header declares; empty when the format is
// not one of those above or the header is cut short. Nothing is decoded.
struct ImageHeaderSize {
  long long width = 0, height = 0;
};
std::optional<ImageHeaderSize> image_header_size(std::string_view data);
// Throws InputError(path, "image is WxH but the intrinsics say W'xH'") on a mismatch.
void check_image_size(const std::string& path, const cv::Mat& image, int expected_width, int expected_height);
// Encodes `image` exactly as given (no channel swap) by the extension of `path` and
// writes it atomically. Throws InputError(path, ...) as save_image.
void write_image_file(const std::string& path, const cv::Mat& image);

}  // namespace mv
