#include "sensor/image.h"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <string_view>
#include <vector>

#include "geometry/error.h"
#include "geometry/file_io.h"

namespace mv {
namespace {

bool starts_with_bytes(const std::string& data, std::string_view prefix) {
  return data.size() >= prefix.size() && std::string_view(data).substr(0, prefix.size()) == prefix;
}

// OpenCV decodes some truncated PNG/JPEG files into partly grey images without any
// error, so completeness is checked on the bytes before decoding.
void require_complete(const std::string& path, const std::string& data) {
  using namespace std::string_view_literals;
  if (starts_with_bytes(data, "\x89PNG\r\n\x1a\n"sv)) {
    // IEND: zero length, type "IEND", 4 CRC bytes. Trailing bytes after it are tolerated.
    const std::size_t at = data.rfind("\0\0\0\0IEND"sv);
    if (at == std::string::npos || at + 12 > data.size())
      throw InputError(path, "truncated PNG: no IEND chunk at the end of the file");
  } else if (starts_with_bytes(data, "\xff\xd8"sv)) {
    // Only look near the end so an EXIF thumbnail's own EOI does not count.
    const std::size_t tail = std::min<std::size_t>(data.size(), 1024);
    if (std::string_view(data).substr(data.size() - tail).rfind("\xff\xd9"sv) == std::string_view::npos)
      throw InputError(path, "truncated JPEG: no end-of-image marker at the end of the file");
  }
}

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

std::string size_text(int w, int h) { return std::to_string(w) + "x" + std::to_string(h); }

// Grey and grey+alpha files come back with 1 or 2 channels; only the grey matters.
cv::Mat first_channel(const cv::Mat& m) {
  if (m.channels() == 1) return m;
  cv::Mat c;
  cv::extractChannel(m, c, 0);
  return c;
}

}  // namespace

cv::Mat read_image_file(const std::string& path, int expected_width, int expected_height) {
  const std::string data = read_file(path);
  const auto header = image_header_size(data);
  if (!header)
    throw InputError(path, "not an image this reader knows (expected PNG, JPEG, BMP, PGM/PPM or TIFF), or its header is cut short");
  if (header->width <= 0 || header->height <= 0)
    throw InputError(path, "image header declares no pixels (" + std::to_string(header->width) + "x" +
                               std::to_string(header->height) + ")");
  if (expected_width > 0 && expected_height > 0 && (header->width != expected_width || header->height != expected_height))
    throw InputError(path, "image is " + std::to_string(header->width) + "x" + std::to_string(header->height) +
                               " but the intrinsics say " + size_text(expected_width, expected_height));
  if (header->width > kMaxImageSide || header->height > kMaxImageSide || header->width * header->height > kMaxImagePixels)
    throw InputError(path, "image is " + std::to_string(header->width) + "x" + std::to_string(header->height) +
                               ", larger than this reader accepts (" + std::to_string(kMaxImageSide) + " pixels a side, " +
                               std::to_string(kMaxImagePixels >> 20) + " Mpx)");
  require_complete(path, data);
  cv::Mat decoded;
  try {
    const cv::Mat bytes(1, static_cast<int>(data.size()), CV_8UC1, const_cast<char*>(data.data()));
    decoded = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
  } catch (const cv::Exception& e) {
    throw InputError(path, std::string("cannot decode image: ") + e.what());
  }
  if (decoded.empty()) throw InputError(path, "cannot decode image (unknown format or corrupt data)");
  if (decoded.cols != header->width || decoded.rows != header->height)
    throw InputError(path, "decoded image is " + size_text(decoded.cols, decoded.rows) + " but its header says " +
                               std::to_string(header->width) + "x" + std::to_string(header->height));
  if (decoded.depth() != CV_8U && decoded.depth() != CV_16U)
    throw InputError(path, "unsupported sample depth: expected 8- or 16-bit integer samples");
  if (decoded.channels() > 4)
    throw InputError(path, "unsupported channel count " + std::to_string(decoded.channels()));
  return decoded;
}

void check_image_size(const std::string& path, const cv::Mat& image, int expected_width, int expected_height) {
  if (image.cols != expected_width || image.rows != expected_height)
    throw InputError(path, "image is " + size_text(image.cols, image.rows) + " but the intrinsics say " +
                               size_text(expected_width, expected_height));
}

cv::Mat load_image(const std::string& path, SensorKind kind, int expected_width, int expected_height) {
  const cv::Mat stored = read_image_file(path, expected_width, expected_height);
  check_image_size(path, stored, expected_width, expected_height);
  cv::Mat out;
  if (kind == SensorKind::color) {
    switch (stored.channels()) {
      case 1:
      case 2: cv::cvtColor(first_channel(stored), out, cv::COLOR_GRAY2RGB); break;
      case 3: cv::cvtColor(stored, out, cv::COLOR_BGR2RGB); break;
      default: cv::cvtColor(stored, out, cv::COLOR_BGRA2RGB); break;
    }
    if (out.depth() == CV_16U) out.convertTo(out, CV_8U, 1.0 / 257.0);
  } else {
    switch (stored.channels()) {
      case 1:
      case 2: out = first_channel(stored); break;
      case 3: cv::cvtColor(stored, out, cv::COLOR_BGR2GRAY); break;
      default: cv::cvtColor(stored, out, cv::COLOR_BGRA2GRAY); break;
    }
  }
  return out;
}

void write_image_file(const std::string& path, const cv::Mat& image) {
  if (image.empty()) throw InputError(path, "cannot write an empty image");
  if (image.depth() != CV_8U && image.depth() != CV_16U)
    throw InputError(path, "cannot write: only 8- and 16-bit integer images are supported");
  if (image.channels() != 1 && image.channels() != 3)
    throw InputError(path, "cannot write a " + std::to_string(image.channels()) + "-channel image: expected 1 or 3");
  const std::string ext = lower_extension(path);
  static constexpr std::string_view kEightBit[] = {".jpg", ".jpeg", ".bmp"};
  static constexpr std::string_view kSixteenBit[] = {".png", ".tif", ".tiff", ".pgm", ".ppm", ".pnm"};
  const bool eight_only = std::find(std::begin(kEightBit), std::end(kEightBit), ext) != std::end(kEightBit);
  const bool any_depth = std::find(std::begin(kSixteenBit), std::end(kSixteenBit), ext) != std::end(kSixteenBit);
  if (!eight_only && !any_depth)
    throw InputError(path, "unsupported image extension '" + ext + "' (use .png, .jpg, .tif, .bmp, .pgm or .ppm)");
  // OpenCV would silently saturate 16-bit samples into an 8-bit format.
  if (eight_only && image.depth() == CV_16U) throw InputError(path, "format " + ext + " cannot hold 16-bit samples");
  if (ext == ".pgm" && image.channels() != 1) throw InputError(path, ".pgm holds 1-channel images only");
  if (ext == ".ppm" && image.channels() != 3) throw InputError(path, ".ppm holds 3-channel images only");
  std::vector<unsigned char> buffer;
  try {
    if (!cv::imencode(ext, image, buffer)) throw InputError(path, "cannot encode image as " + ext);
  } catch (const cv::Exception& e) {
    throw InputError(path, std::string("cannot encode image: ") + e.what());
  }
  write_file_atomically(path, std::string(buffer.begin(), buffer.end()));
}

void save_image(const std::string& path, const cv::Mat& image) {
  if (image.empty() || image.channels() != 3) {
    write_image_file(path, image);
    return;
  }
  cv::Mat bgr;
  cv::cvtColor(image, bgr, cv::COLOR_RGB2BGR);
  write_image_file(path, bgr);
}

}  // namespace mv
