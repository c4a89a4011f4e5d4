// gl/png_export.h
// A Display rendered headless and saved as PNG, written atomically (a temporary beside
// the target, then renamed), so a reader never sees half an image.
#pragma once

#include <opencv2/core.hpp>
#include <string>

#include "gl/renderer.h"
#include "view/drawables.h"

namespace mv {

// Writes an RGB8 (CV_8UC3, RGB order), gray8 or RGBA8 image as PNG. Throws
// InputError(path, ...) when it cannot encode or write (the old file stays).
void save_png(const cv::Mat& image, const std::string& path);

// Renders `display` into width x height pixels with `renderer` and saves it; returns the
// RGB image written. Throws InputError from validation, rendering or writing.
cv::Mat export_png(HeadlessRenderer& renderer, const Display& display, int width, int height,
                   const std::string& path);
// Same with a one-off headless renderer; throws InputError("<gl>", "", "no EGL display: ...")
// when no context can be made.
cv::Mat export_png(const Display& display, int width, int height, const std::string& path, int samples = 4);

}  // namespace mv
