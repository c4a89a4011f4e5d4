// sensor/image.h
// Reading and writing sensor images (OpenCV matrices).
//
// Color images are cv::Mat CV_8UC3 in RGB order (OpenCV's own files are BGR; the
// swap happens here, at the I/O boundary, and nowhere else). Thermal images are
// CV_8UC1 or CV_16UC1 (grey levels; the thermal meaning belongs to sim/ and
// fusion/). Row v, column u is pixel (u, v) with pixel centres at integers.
#pragma once

#include <opencv2/core.hpp>
#include <string>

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
cv::Mat read_image_file(const std::string& path);
// Throws InputError(path, "image is WxH but the intrinsics say W'xH'") on a mismatch.
void check_image_size(const std::string& path, const cv::Mat& image, int expected_width, int expected_height);
// Encodes `image` exactly as given (no channel swap) by the extension of `path` and
// writes it atomically. Throws InputError(path, ...) as save_image.
void write_image_file(const std::string& path, const cv::Mat& image);

}  // namespace mv
