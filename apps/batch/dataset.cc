#include "apps/batch/dataset.h"

#include <algorithm>
#include <cctype>
#include <optional>
#include <filesystem>
#include <fstream>
#include <cmath>
#include <set>
#include <sstream>

#include "geometry/error.h"

namespace mv::batch {
namespace fs = std::filesystem;
namespace {

bool is_scene_file(const fs::path& p) {
  const std::string e = p.extension().string();
  return e == ".yaml" || e == ".yml";
}

// A list entry or folder entry as a frame: a scene file, or a folder holding scene.yaml.
std::optional<std::string> scene_of(const fs::path& p) {
  std::error_code ec;
  if (fs::is_directory(p, ec)) {
    const fs::path s = p / "scene.yaml";
    if (fs::is_regular_file(s, ec)) return s.string();
    return std::nullopt;
  }
  if (fs::is_regular_file(p, ec) && is_scene_file(p)) return p.string();
  return std::nullopt;
}

std::vector<DatasetFrame> list_folder(const fs::path& root) {
  std::vector<DatasetFrame> out;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(root, ec)) {
    if (const auto scene = scene_of(entry.path())) out.push_back({entry.path().filename().string(), *scene});
  }
  if (ec) throw InputError(root.string(), "frames", "cannot be listed: " + ec.message());
  std::sort(out.begin(), out.end(), [](const DatasetFrame& a, const DatasetFrame& b) { return a.id < b.id; });
  return out;
}

std::vector<DatasetFrame> list_file(const fs::path& list) {
  std::ifstream in(list, std::ios::binary);
  if (!in) throw InputError(list.string(), "frames", "cannot be read");
  std::vector<DatasetFrame> out;
  std::set<std::string> seen;
  std::string line;
  std::size_t n = 0;
  while (std::getline(in, line)) {
    if (++n > 10'000'000) throw InputError(list.string(), "frames", "has more than 10,000,000 lines");
    if (line.size() > 4096) throw InputError(list.string(), "line " + std::to_string(n), "is longer than 4,096 bytes");
    if (const auto hash = line.find('#'); hash != std::string::npos) line.erase(hash);
    while (!line.empty() && std::isspace(static_cast<unsigned char>(line.back()))) line.pop_back();
    std::size_t start = 0;
    while (start < line.size() && std::isspace(static_cast<unsigned char>(line[start]))) ++start;
    line.erase(0, start);
    if (line.empty()) continue;
    if (line.find('\0') != std::string::npos) throw InputError(list.string(), "line " + std::to_string(n), "holds a NUL byte");
    const fs::path p = fs::path(line).is_absolute() ? fs::path(line) : list.parent_path() / line;
    const auto scene = scene_of(p);
    if (!scene)
      throw InputError(list.string(), "line " + std::to_string(n), "'" + line + "' is neither a scene file (.yaml) nor a frame folder");
    if (!seen.insert(line).second) throw InputError(list.string(), "line " + std::to_string(n), "'" + line + "' is listed twice");
    out.push_back({line, *scene});
  }
  return out;
}

}  // namespace

std::vector<DatasetFrame> list_dataset(const std::string& dataset) {
  std::error_code ec;
  const fs::path root(dataset);
  if (!fs::exists(root, ec)) throw InputError(dataset, "frames", "does not exist");
  std::vector<DatasetFrame> out = fs::is_directory(root, ec) ? list_folder(root) : list_file(root);
  if (out.empty()) throw InputError(dataset, "frames", "holds no frame (frame folders with scene.yaml, or scene files)");
  return out;
}

nlohmann::json frame_metadata_from_text(const std::string& text) {
  nlohmann::json out = nlohmann::json::object();
  const nlohmann::json t = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!t.is_object()) return out;
  for (const char* key : {"range_m", "heading_deg", "time_hours"})
    if (t.contains(key) && t[key].is_number() && std::isfinite(t[key].get<double>())) out[key] = t[key];
  return out;
}

nlohmann::json frame_metadata(const std::string& scene_path) {
  const fs::path truth = fs::path(scene_path).parent_path() / "truth.json";
  std::error_code ec;
  const auto size = fs::file_size(truth, ec);
  if (ec || size > (4u << 20)) return nlohmann::json::object();
  std::ifstream in(truth, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  return frame_metadata_from_text(text.str());
}

}  // namespace mv::batch
