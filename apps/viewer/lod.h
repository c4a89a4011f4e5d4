// apps/viewer/lod.h
// Level of detail while a 3-D view moves: a display with many range rectangles is
// drawn from a subset of them, each grown so the subset still covers about the same
// area; the full display is drawn again once the view stops. GPU-free.
#pragma once

#include <cstddef>

#include "view/drawables.h"

namespace mv::viewer {

// A copy of `display` whose quad batches together hold at most about `max_quads`
// quads: when they hold more, every k-th quad of each batch is kept (k = ceil(total /
// max_quads)) and scaled about its centroid by sqrt(k), so k times fewer rectangles
// cover about the same area. Everything else is copied unchanged. Returns the display
// unchanged when it already has at most max_quads quads.
Display decimate_quads(const Display& display, std::size_t max_quads);

std::size_t quad_count(const Display& display);

}  // namespace mv::viewer
