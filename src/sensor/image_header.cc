// The width and height an image file declares, read from its header without
// decoding (sensor/image.h image_header_size): so read_image_file can refuse an
// image bomb before OpenCV allocates it.
#include <cctype>
#include <cstdint>

#include "sensor/image.h"

namespace mv {
namespace {

std::uint32_t be16(std::string_view d, std::size_t at) {
  return (std::uint32_t(std::uint8_t(d[at])) << 8) | std::uint8_t(d[at + 1]);
}
std::uint32_t be32(std::string_view d, std::size_t at) { return (be16(d, at) << 16) | be16(d, at + 2); }
std::uint32_t le16(std::string_view d, std::size_t at) {
  return (std::uint32_t(std::uint8_t(d[at + 1])) << 8) | std::uint8_t(d[at]);
}
std::uint32_t le32(std::string_view d, std::size_t at) { return (le16(d, at + 2) << 16) | le16(d, at); }

// PNG: the IHDR chunk must come first (PNG spec 5.6), width and height big-endian.
std::optional<ImageHeaderSize> png(std::string_view d) {
  if (d.size() < 24 || d.substr(12, 4) != "IHDR") return std::nullopt;
  return ImageHeaderSize{be32(d, 16), be32(d, 20)};
}

// JPEG: walk the marker segments to the first start-of-frame (SOF0-15 but DHT C4,
// JPG C8 and DAC CC), whose payload holds precision, height, width.
std::optional<ImageHeaderSize> jpeg(std::string_view d) {
  std::size_t at = 2;
  while (at + 4 <= d.size()) {
    if (std::uint8_t(d[at]) != 0xFF) return std::nullopt;
    const std::uint8_t marker = std::uint8_t(d[at + 1]);
    if (marker == 0xFF) {  // fill byte
      ++at;
      continue;
    }
    if (marker == 0xD8 || (marker >= 0xD0 && marker <= 0xD7) || marker == 0x01) {  // no payload
      at += 2;
      continue;
    }
    const std::uint32_t length = be16(d, at + 2);
    if (length < 2) return std::nullopt;
    if (marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC) {
      if (at + 9 > d.size()) return std::nullopt;
      return ImageHeaderSize{be16(d, at + 7), be16(d, at + 5)};
    }
    if (marker == 0xD9 || marker == 0xDA) return std::nullopt;  // end or scan data before any frame header
    at += 2 + length;
  }
  return std::nullopt;
}

// BMP: BITMAPINFOHEADER (or later) width and height, signed; negative height = top-down.
std::optional<ImageHeaderSize> bmp(std::string_view d) {
  if (d.size() < 26) return std::nullopt;
  const std::uint32_t header = le32(d, 14);
  if (header == 12) return ImageHeaderSize{le16(d, 18), le16(d, 20)};  // OS/2 BITMAPCOREHEADER
  if (header < 40) return std::nullopt;
  const auto w = static_cast<std::int32_t>(le32(d, 18)), h = static_cast<std::int32_t>(le32(d, 22));
  return ImageHeaderSize{w, h < 0 ? -static_cast<long long>(h) : h};
}

// PNM (P1-P6): "P6", then width, height (and maxval) as decimal tokens with '#' comments.
std::optional<ImageHeaderSize> pnm(std::string_view d) {
  std::size_t at = 2;
  long long v[2] = {0, 0};
  for (long long& value : v) {
    for (;;) {  // whitespace and comments
      while (at < d.size() && std::isspace(static_cast<unsigned char>(d[at]))) ++at;
      if (at < d.size() && d[at] == '#') {
        while (at < d.size() && d[at] != '\n') ++at;
        continue;
      }
      break;
    }
    if (at >= d.size() || !std::isdigit(static_cast<unsigned char>(d[at]))) return std::nullopt;
    while (at < d.size() && std::isdigit(static_cast<unsigned char>(d[at]))) {
      if (value > (1LL << 40)) return std::nullopt;
      value = value * 10 + (d[at++] - '0');
    }
  }
  return ImageHeaderSize{v[0], v[1]};
}

// TIFF: the first image file directory's ImageWidth (256) and ImageLength (257).
std::optional<ImageHeaderSize> tiff(std::string_view d) {
  if (d.size() < 8) return std::nullopt;
  const bool little = d[0] == 'I';
  auto u16 = [&](std::size_t at) { return little ? le16(d, at) : be16(d, at); };
  auto u32 = [&](std::size_t at) { return little ? le32(d, at) : be32(d, at); };
  const std::size_t ifd = u32(4);
  if (ifd + 2 > d.size()) return std::nullopt;
  const std::uint32_t entries = u16(ifd);
  long long width = -1, height = -1;
  for (std::uint32_t i = 0; i < entries; ++i) {
    const std::size_t e = ifd + 2 + std::size_t{12} * i;
    if (e + 12 > d.size()) return std::nullopt;
    const std::uint32_t tag = u16(e), type = u16(e + 2);
    if (tag != 256 && tag != 257) continue;
    const long long value = type == 3 ? u16(e + 8) : type == 4 ? u32(e + 8) : -1;  // SHORT or LONG
    if (value < 0) return std::nullopt;
    (tag == 256 ? width : height) = value;
  }
  if (width < 0 || height < 0) return std::nullopt;
  return ImageHeaderSize{width, height};
}

}  // namespace

std::optional<ImageHeaderSize> image_header_size(std::string_view d) {
  using namespace std::string_view_literals;
  if (d.starts_with("\x89PNG\r\n\x1a\n"sv)) return png(d);
  if (d.starts_with("\xff\xd8"sv)) return jpeg(d);
  if (d.starts_with("BM"sv)) return bmp(d);
  if (d.size() >= 2 && d[0] == 'P' && d[1] >= '1' && d[1] <= '6') return pnm(d);
  if (d.starts_with("II*\0"sv) || d.starts_with("MM\0*"sv)) return tiff(d);
  return std::nullopt;
}

}  // namespace mv
