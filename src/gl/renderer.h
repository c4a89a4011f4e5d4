// gl/renderer.h
// One OpenGL 3.3 core renderer for view/drawables.h. It knows drawables, not ModelView:
// what to draw comes in a Display; how it looks on the GPU is decided here.
//
// Each batch uploads its vectors as one buffer each per frame and draws with one call:
// line segments, points and wide quad outlines are instanced and expand to screen-space
// rectangles in the vertex shader (so widths work in core profile, where wide GL lines
// are not guaranteed; segments crossing the near plane are clipped in the shader before
// the expansion); filled quads and hairline (width 1) outlines are indexed triangles and
// GL lines over the uploaded corners, each corner transformed once.
//
// Coordinates: a Viewport is in framebuffer pixels with OpenGL's origin at the
// bottom-left corner. The display's logical rectangle is letterboxed into it (largest
// rectangle of the display's aspect, centred); the bars get the clear color.
#pragma once

#include <memory>
#include <opencv2/core.hpp>
#include <string>

#include "view/drawables.h"

namespace mv {

struct Viewport {
  int x = 0, y = 0;           // lower-left corner, framebuffer pixels
  int width = 0, height = 0;  // pixels
  bool operator==(const Viewport&) const = default;
};

// The largest viewport of aspect content_width : content_height centred in `area`
// (sizes rounded to whole pixels; the full area when the aspects agree).
Viewport fit_viewport(int content_width, int content_height, const Viewport& area);

class Renderer {
 public:
  // Needs the GL 3.3 core context it will draw with to be current (now, on every draw,
  // and when it is destroyed). Throws InputError("<gl>", "", ...) if a shader fails.
  Renderer();
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // Validates the display (InputError, see view/drawables.h), then draws it into the
  // currently bound framebuffer inside `area`, which it clears first. Leaves depth test,
  // blending and scissor disabled on return (so an ImGui pass can follow).
  void draw(const Display& display, const Viewport& area);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A headless context, renderer and offscreen framebuffer (color RGBA8 + depth 24,
// multisampled when samples > 1, resolved before reading), for tests and PNG export.
class HeadlessRenderer {
 public:
  // samples: MSAA samples per pixel (1 = none; clamped to GL_MAX_SAMPLES).
  // Throws InputError("<gl>", "", "no EGL display: ...") when no context can be made.
  explicit HeadlessRenderer(int samples = 4);
  ~HeadlessRenderer();
  HeadlessRenderer(const HeadlessRenderer&) = delete;
  HeadlessRenderer& operator=(const HeadlessRenderer&) = delete;

  // The display drawn into a width x height image: CV_8UC3, RGB order, row 0 at the top
  // (image v down, as in the display's 2-D layer).
  cv::Mat render(const Display& display, int width, int height);
  // Draws without reading back (for benchmarks); glFinish'ed so the time is spent.
  void draw_only(const Display& display, int width, int height);

  const std::string& description() const;  // GL renderer and version
  int samples() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One-shot convenience: a fresh HeadlessRenderer (context creation costs tens of
// milliseconds; keep a HeadlessRenderer for repeated renders).
cv::Mat render_to_image(const Display& display, int width, int height, int samples = 4);

}  // namespace mv
