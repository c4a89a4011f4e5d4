// view/palette.h
// Color palettes for range data (paper §6.2: gray scale or pseudo-color values
// rescaled to the selected depth range; built-in palettes and palettes loaded from a
// user file — format in docs/palette-format.md).
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "view/drawables.h"

namespace mv {

struct Palette {
  std::string name;
  std::vector<Rgba> entries;  // at least 2; entry 0 is the near end of the depth range

  // Color at t in [0, 1] (clamped), interpolating linearly between entries.
  Rgba at(double t) const;
};

std::vector<std::string> builtin_palette_names();  // "gray", "pseudo", "hot", "terrain"
// Throws InputError("<palette>", name, "unknown palette ...; known: ...").
Palette builtin_palette(std::string_view name);

// Reads a palette file: one color per line as three numbers "r g b", either all in
// [0, 255] (integers) or all in [0, 1]; '#' starts a comment; blank lines ignored; at
// least 2 colors. Throws InputError(path, "line N", problem) on any bad line.
Palette load_palette(const std::string& path);

}  // namespace mv
