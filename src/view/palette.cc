#include "view/palette.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "geometry/error.h"
#include "geometry/file_io.h"

namespace mv {

Rgba Palette::at(double t) const {
  if (entries.empty()) return {};
  if (!(t > 0)) return entries.front();  // also NaN
  if (t >= 1) return entries.back();
  const double x = t * (entries.size() - 1);
  const std::size_t i = static_cast<std::size_t>(x);
  const float f = static_cast<float>(x - i);
  const Rgba& a = entries[i];
  const Rgba& b = entries[std::min(i + 1, entries.size() - 1)];
  return {a.r + f * (b.r - a.r), a.g + f * (b.g - a.g), a.b + f * (b.b - a.b), a.a + f * (b.a - a.a)};
}

std::vector<std::string> builtin_palette_names() {
  return {"gray", "pseudo", "hot", "terrain", "white-hot", "black-hot", "ironbow"};
}

Palette builtin_palette(std::string_view name) {
  if (name == "gray") return {"gray", {{1, 1, 1, 1}, {0.1f, 0.1f, 0.1f, 1}}};
  // Near = red through yellow, green, cyan to far = blue: the classic range pseudo-color.
  if (name == "pseudo")
    return {"pseudo", {{1, 0, 0, 1}, {1, 1, 0, 1}, {0, 1, 0, 1}, {0, 1, 1, 1}, {0, 0, 1, 1}}};
  if (name == "hot") return {"hot", {{1, 1, 1, 1}, {1, 1, 0, 1}, {1, 0, 0, 1}, {0.2f, 0, 0, 1}}};
  if (name == "terrain")
    return {"terrain", {{0.95f, 0.95f, 0.85f, 1}, {0.6f, 0.45f, 0.3f, 1}, {0.3f, 0.6f, 0.25f, 1}, {0.1f, 0.25f, 0.5f, 1}}};
  // Thermal palettes, entry 0 the cold end: white-hot and black-hot as thermal cameras
  // show counts, ironbow (black, indigo, magenta, orange, yellow, white) as FLIR's.
  if (name == "white-hot") return {"white-hot", {{0, 0, 0, 1}, {1, 1, 1, 1}}};
  if (name == "black-hot") return {"black-hot", {{1, 1, 1, 1}, {0, 0, 0, 1}}};
  if (name == "ironbow")
    return {"ironbow",
            {{0, 0, 0, 1}, {0.13f, 0.04f, 0.45f, 1}, {0.55f, 0.05f, 0.58f, 1}, {0.85f, 0.25f, 0.25f, 1},
             {0.98f, 0.55f, 0.05f, 1}, {1, 0.85f, 0.2f, 1}, {1, 1, 1, 1}}};
  std::string known;
  for (const auto& n : builtin_palette_names()) known += (known.empty() ? "" : ", ") + n;
  throw InputError("<palette>", std::string(name), "unknown palette; known: " + known);
}

Palette load_palette(const std::string& path) {
  const std::string text = read_file(path, std::uintmax_t{1} << 20);  // a palette is a few hundred lines
  std::istringstream in(text);
  std::string line;
  std::vector<std::array<double, 3>> rows;
  int line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    if (line.find_first_not_of(" \t\r") == std::string::npos) continue;
    std::istringstream fields(line);
    std::array<double, 3> rgb{};
    std::string extra;
    if (!(fields >> rgb[0] >> rgb[1] >> rgb[2]))
      throw InputError(path, "line " + std::to_string(line_no), "expected three numbers \"r g b\"");
    if (fields >> extra) throw InputError(path, "line " + std::to_string(line_no), "more than three values");
    for (double c : rgb)
      if (!std::isfinite(c) || c < 0 || c > 255)
        throw InputError(path, "line " + std::to_string(line_no), "color components must be in [0, 255] or [0, 1]");
    rows.push_back(rgb);
  }
  if (rows.size() < 2) throw InputError(path, "a palette needs at least 2 colors (got " + std::to_string(rows.size()) + ")");
  bool unit = true;
  for (const auto& r : rows)
    for (double c : r) unit = unit && c <= 1.0;
  const double scale = unit ? 1.0 : 1.0 / 255.0;
  Palette p;
  p.name = path;
  for (const auto& r : rows)
    p.entries.push_back({static_cast<float>(r[0] * scale), static_cast<float>(r[1] * scale), static_cast<float>(r[2] * scale), 1});
  return p;
}

}  // namespace mv
