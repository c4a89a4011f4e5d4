// view/drawables.h
// What a ModelView display shows, as plain data a renderer uploads in one go.
// No OpenGL here: the same Display renders in the viewer window, in a headless PNG
// export and in a test.
//
// A Display has
//   * images: the pictures it uses (background, textures), cv::Mat of CV_8UC1 (gray),
//     CV_8UC3 in RGB order (not OpenCV's usual BGR) or CV_8UC4 RGBA;
//   * a 2-D layer in the display's pixel frame: u right, v down, pixel centres at
//     integers, so the width x height display spans [-0.5, width - 0.5] x
//     [-0.5, height - 0.5]: a background image stretched over exactly that rectangle,
//     line segments and points;
//   * a 3-D layer in the world frame (metres) seen through `camera`: flat triangles,
//     triangles textured from one of `images`, quads (filled or outline), line
//     segments and points.
// Drawing order: clear, background image, 3-D layer (depth-tested; filled surfaces are
// pushed back slightly so edges lying on them stay visible), 2-D lines, 2-D points.
// Alpha blends over what is already drawn.
//
// Every batch stores flat vectors (structure of arrays, float) so a renderer uploads
// each vector as one buffer, and building 250,000 range quads is a few push_backs each.
#pragma once

#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "view/orbit_camera.h"

namespace mv {

// Linear RGBA, each in [0, 1]; a = 1 is opaque.
struct Rgba {
  float r = 0, g = 0, b = 0, a = 1;
  bool operator==(const Rgba&) const = default;
};
static_assert(sizeof(Rgba) == 4 * sizeof(float), "Rgba uploads as a packed vec4");

// Line segments. Point is Eigen::Vector2f (2-D layer, pixels) or Eigen::Vector3f (3-D
// layer, world metres). Widths are in output pixels (1 = one pixel wide) and segments
// get square caps of half the width, so a 1-px segment between two pixel centres covers
// exactly the pixels from one end to the other.
template <class Point>
struct LineSegments {
  std::vector<Point> endpoints;  // 2 per segment: a0, b0, a1, b1, ...
  std::vector<Rgba> colors;      // 1 per segment
  std::vector<float> widths;     // 1 per segment, pixels

  void add(const Point& a, const Point& b, const Rgba& color, float width = 1) {
    endpoints.push_back(a);
    endpoints.push_back(b);
    colors.push_back(color);
    widths.push_back(width);
  }
  void reserve(std::size_t segments) {
    endpoints.reserve(2 * segments);
    colors.reserve(segments);
    widths.reserve(segments);
  }
  std::size_t size() const { return colors.size(); }
  bool empty() const { return colors.empty(); }
};

// Points drawn as screen-aligned squares `pixel_size` output pixels across, centred on
// the point (pixel_size 1 at a pixel centre covers exactly that pixel).
template <class Point>
struct PointSet {
  std::vector<Point> positions;
  std::vector<Rgba> colors;  // 1 per point
  float pixel_size = 3;      // pixels

  void add(const Point& p, const Rgba& color) {
    positions.push_back(p);
    colors.push_back(color);
  }
  std::size_t size() const { return colors.size(); }
  bool empty() const { return colors.empty(); }
};

using Lines2D = LineSegments<Eigen::Vector2f>;
using Lines3D = LineSegments<Eigen::Vector3f>;
using Points2D = PointSet<Eigen::Vector2f>;
using Points3D = PointSet<Eigen::Vector3f>;

// Flat-colored triangles in the world frame (metres).
struct Triangles {
  std::vector<Eigen::Vector3f> vertices;  // 3 per triangle
  std::vector<Rgba> colors;               // 1 per triangle

  void add(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c, const Rgba& color) {
    vertices.push_back(a);
    vertices.push_back(b);
    vertices.push_back(c);
    colors.push_back(color);
  }
  std::size_t size() const { return colors.size(); }
  bool empty() const { return colors.empty(); }
};

// Triangles textured from Display::images[image] (paper §6.1.2, image over model).
// Texture coordinates are image pixel coordinates (u right, v down, pixel centres at
// integers) — what eq 8 / eq 11 produce — not normalised [0, 1] coordinates.
struct TexturedTriangles {
  int image = 0;                          // index into Display::images
  std::vector<Eigen::Vector3f> vertices;  // 3 per triangle, world metres
  std::vector<Eigen::Vector2f> texels;    // 1 per vertex, image pixels
  bool smooth = false;                    // bilinear when true; nearest shows the pixel grid
  float opacity = 1;                      // multiplies the texel alpha

  void add(const Eigen::Vector3f& a, const Eigen::Vector3f& b, const Eigen::Vector3f& c,
           const Eigen::Vector2f& ta, const Eigen::Vector2f& tb, const Eigen::Vector2f& tc) {
    vertices.insert(vertices.end(), {a, b, c});
    texels.insert(texels.end(), {ta, tb, tc});
  }
  std::size_t size() const { return vertices.size() / 3; }
  bool empty() const { return vertices.empty(); }
};

enum class QuadStyle { filled, outline };

// Planar quadrilaterals in the world frame, e.g. range pixels as 3-D rectangles (eq 16).
// Corners go around the boundary (0-1-2-3); filled quads draw as triangles 012 and 023,
// outlines as the four edges 01, 12, 23, 30 of `outline_width` pixels. An outline width of
// exactly 1 is a hairline drawn by the GPU's own line rasterizer (several times faster
// for a 250,000-quad range display; a corner pixel may go to the neighbouring edge and
// MSAA antialiases it); any other width is drawn as square-capped strips like Lines3D.
struct Quads {
  std::vector<Eigen::Vector3f> corners;  // 4 per quad, metres
  std::vector<Rgba> colors;              // 1 per quad
  QuadStyle style = QuadStyle::filled;
  float outline_width = 1;               // pixels, outline style only

  void add(const Eigen::Vector3f& c0, const Eigen::Vector3f& c1, const Eigen::Vector3f& c2,
           const Eigen::Vector3f& c3, const Rgba& color) {
    corners.insert(corners.end(), {c0, c1, c2, c3});
    colors.push_back(color);
  }
  void reserve(std::size_t quads) {
    corners.reserve(4 * quads);
    colors.reserve(quads);
  }
  std::size_t size() const { return colors.size(); }
  bool empty() const { return colors.empty(); }
};

// The 2-D layer, in the display's pixel frame.
struct Layer2D {
  int background_image = -1;  // index into Display::images; -1 = none
  Lines2D lines;
  Points2D points;
};

// The 3-D layer, in the world frame. Drawn in this order: triangles, textured, filled
// quads, lines, outline quads, points.
struct Layer3D {
  Triangles triangles;
  std::vector<TexturedTriangles> textured;
  std::vector<Quads> quads;
  Lines3D lines;
  Points3D points;

  bool empty() const;
};

struct Display {
  std::string title;
  int width = 0;   // logical size, pixels: the 2-D layer's frame and the aspect a
  int height = 0;  // renderer letterboxes to
  Rgba clear_color{0, 0, 0, 1};
  std::vector<cv::Mat> images;
  Layer2D overlay;  // background image under, lines and points over the 3-D layer
  Layer3D scene;
  // Sees `scene`. A SensorCamera's image should be width x height so 3-D points land
  // on the same pixels as the 2-D layer's.
  Camera camera = OrbitCamera{};
  // Where this display's 2-D frame starts in the sensor image it shows (pixels): (0, 0)
  // unless it is a crop, as a zoomed overlay is. Sensor pixel = frame pixel + origin.
  Eigen::Vector2i image_origin = Eigen::Vector2i::Zero();
};

// Throws InputError("<display TITLE>", key, what) unless the display is drawable: positive
// size; every image CV_8UC1/3/4 and non-empty; every batch's vectors consistently sized;
// image indices in range; widths and sizes positive and finite; a SensorCamera with valid
// intrinsics and 0 < near < far; an OrbitCamera with positive distance and a field of
// view in (0, pi). Keys look like "scene.quads[2].colors".
void validate(const Display& display);

}  // namespace mv
