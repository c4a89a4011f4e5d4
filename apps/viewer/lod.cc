#include "apps/viewer/lod.h"

#include <cmath>

namespace mv::viewer {

std::size_t quad_count(const Display& d) {
  std::size_t n = 0;
  for (const Quads& q : d.scene.quads) n += q.size();
  return n;
}

Display decimate_quads(const Display& display, std::size_t max_quads) {
  const std::size_t total = quad_count(display);
  if (max_quads == 0 || total <= max_quads) return display;
  const std::size_t k = (total + max_quads - 1) / max_quads;
  const float grow = static_cast<float>(std::sqrt(static_cast<double>(k)));
  Display out = display;  // images, 2-D layer, triangles and the camera as they are
  for (std::size_t b = 0; b < display.scene.quads.size(); ++b) {
    const Quads& in = display.scene.quads[b];
    Quads& q = out.scene.quads[b];
    q.corners.clear();
    q.colors.clear();
    q.reserve(in.size() / k + 1);
    for (std::size_t i = 0; i < in.size(); i += k) {
      const Eigen::Vector3f* c = &in.corners[4 * i];
      const Eigen::Vector3f centre = 0.25f * (c[0] + c[1] + c[2] + c[3]);
      auto g = [&](int j) -> Eigen::Vector3f { return centre + grow * (c[j] - centre); };
      q.add(g(0), g(1), g(2), g(3), in.colors[i]);
    }
  }
  return out;
}

}  // namespace mv::viewer
