#include "gl/png_export.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <vector>

#include "geometry/error.h"
#include "geometry/file_io.h"

namespace mv {

void save_png(const cv::Mat& image, const std::string& path) {
  if (image.empty() || image.depth() != CV_8U || (image.channels() != 1 && image.channels() != 3 && image.channels() != 4))
    throw InputError(path, "", "PNG export needs a non-empty 8-bit gray, RGB or RGBA image");
  // OpenCV encodes BGR(A); our images are RGB(A).
  cv::Mat bgr;
  if (image.channels() == 3)
    cv::cvtColor(image, bgr, cv::COLOR_RGB2BGR);
  else if (image.channels() == 4)
    cv::cvtColor(image, bgr, cv::COLOR_RGBA2BGRA);
  else
    bgr = image;
  std::vector<unsigned char> bytes;
  bool encoded = false;
  try {
    encoded = cv::imencode(".png", bgr, bytes);
  } catch (const cv::Exception& e) {
    throw InputError(path, "", std::string("PNG encoding failed: ") + e.what());
  }
  if (!encoded) throw InputError(path, "", "PNG encoding failed");
  write_file_atomically(path, std::string(bytes.begin(), bytes.end()));
}

cv::Mat export_png(HeadlessRenderer& renderer, const Display& display, int width, int height,
                   const std::string& path) {
  cv::Mat rgb = renderer.render(display, width, height);
  save_png(rgb, path);
  return rgb;
}

cv::Mat export_png(const Display& display, int width, int height, const std::string& path, int samples) {
  HeadlessRenderer renderer(samples);
  return export_png(renderer, display, width, height, path);
}

}  // namespace mv
