#include "view/drawables.h"

#include <cmath>
#include <numbers>

#include "geometry/error.h"

namespace mv {

bool Layer3D::empty() const {
  if (!triangles.empty() || !lines.empty() || !points.empty()) return false;
  for (const auto& t : textured)
    if (!t.empty()) return false;
  for (const auto& q : quads)
    if (!q.empty()) return false;
  return true;
}

namespace {

struct Checker {
  std::string file;

  void require(bool ok, const std::string& key, const std::string& what) const {
    if (!ok) throw InputError(file, key, what);
  }
  void count(std::size_t have, std::size_t want, const std::string& key) const {
    require(have == want, key, "has " + std::to_string(have) + " entries, expected " + std::to_string(want));
  }
  void positive(float value, const std::string& key) const {
    require(std::isfinite(value) && value > 0, key, "must be positive and finite");
  }
  void image_index(int index, std::size_t images, const std::string& key) const {
    require(index >= 0 && static_cast<std::size_t>(index) < images, key,
            "image index " + std::to_string(index) + " out of range (display has " + std::to_string(images) +
                " images)");
  }
  template <class Point>
  void lines(const LineSegments<Point>& l, const std::string& key) const {
    count(l.endpoints.size(), 2 * l.colors.size(), key + ".endpoints");
    count(l.widths.size(), l.colors.size(), key + ".widths");
    for (std::size_t i = 0; i < l.widths.size(); ++i) positive(l.widths[i], key + ".widths[" + std::to_string(i) + "]");
  }
  template <class Point>
  void points(const PointSet<Point>& p, const std::string& key) const {
    count(p.positions.size(), p.colors.size(), key + ".positions");
    positive(p.pixel_size, key + ".pixel_size");
  }
};

}  // namespace

void validate(const Display& d) {
  const Checker c{"<display " + d.title + ">"};
  c.require(d.width > 0 && d.height > 0, "size",
            "must be positive, got " + std::to_string(d.width) + "x" + std::to_string(d.height));
  for (std::size_t i = 0; i < d.images.size(); ++i) {
    const cv::Mat& m = d.images[i];
    const std::string key = "images[" + std::to_string(i) + "]";
    c.require(!m.empty(), key, "is empty");
    c.require(m.dims == 2 && (m.type() == CV_8UC1 || m.type() == CV_8UC3 || m.type() == CV_8UC4), key,
              "must be 8-bit gray, RGB or RGBA");
  }
  if (d.overlay.background_image != -1)
    c.image_index(d.overlay.background_image, d.images.size(), "overlay.background_image");
  c.lines(d.overlay.lines, "overlay.lines");
  c.points(d.overlay.points, "overlay.points");

  const Layer3D& s = d.scene;
  c.count(s.triangles.vertices.size(), 3 * s.triangles.colors.size(), "scene.triangles.vertices");
  for (std::size_t i = 0; i < s.textured.size(); ++i) {
    const auto& t = s.textured[i];
    const std::string key = "scene.textured[" + std::to_string(i) + "]";
    c.image_index(t.image, d.images.size(), key + ".image");
    c.require(t.vertices.size() % 3 == 0, key + ".vertices", "count must be a multiple of 3");
    c.count(t.texels.size(), t.vertices.size(), key + ".texels");
    c.require(std::isfinite(t.opacity) && t.opacity >= 0 && t.opacity <= 1, key + ".opacity", "must be in [0, 1]");
  }
  for (std::size_t i = 0; i < s.quads.size(); ++i) {
    const auto& q = s.quads[i];
    const std::string key = "scene.quads[" + std::to_string(i) + "]";
    c.count(q.corners.size(), 4 * q.colors.size(), key + ".corners");
    if (q.style == QuadStyle::outline) c.positive(q.outline_width, key + ".outline_width");
  }
  c.lines(s.lines, "scene.lines");
  c.points(s.points, "scene.points");

  if (const auto* orbit = std::get_if<OrbitCamera>(&d.camera)) {
    c.require(std::isfinite(orbit->distance) && orbit->distance > 0, "camera.distance", "must be positive");
    c.require(orbit->vertical_fov > 0 && orbit->vertical_fov < std::numbers::pi, "camera.vertical_fov",
              "must be in (0, pi) radians");
    c.require(orbit->near_factor > 0 && orbit->far_factor > orbit->near_factor, "camera.near_factor",
              "need 0 < near_factor < far_factor");
    c.require(orbit->point_of_interest.allFinite() && std::isfinite(orbit->azimuth) &&
                  std::isfinite(orbit->elevation),
              "camera", "angles and point of interest must be finite");
  } else {
    const auto& sensor = std::get<SensorCamera>(d.camera);
    validate(sensor.intrinsics, c.file, "camera.intrinsics");
    c.require(sensor.sensor_from_world.is_finite(), "camera.sensor_from_world", "must be finite");
    c.require(sensor.near_plane > 0 && sensor.far_plane > sensor.near_plane, "camera.near_plane",
              "need 0 < near_plane < far_plane");
  }
}

}  // namespace mv
