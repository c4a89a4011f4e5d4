#include "model/mesh_preflight.h"

#include <algorithm>
#include <charconv>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string_view>
#include <vector>

#include "geometry/error.h"
#include "geometry/file_io.h"
#include "model/ply_structure.h"

namespace mv {
namespace {

using json = nlohmann::json;

std::uint64_t saturating_add(std::uint64_t a, std::uint64_t b) { return a > UINT64_MAX - b ? UINT64_MAX : a + b; }
std::uint64_t saturating_mul(std::uint64_t a, std::uint64_t b) {
  return a != 0 && b > UINT64_MAX / a ? UINT64_MAX : a * b;
}

// Deepest nesting of [ and { outside strings; stops early past `limit`.
int json_depth(std::string_view text, int limit) {
  int depth = 0, deepest = 0;
  bool in_string = false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (in_string) {
      if (c == '\\') ++i;
      else if (c == '"') in_string = false;
      continue;
    }
    if (c == '"') in_string = true;
    else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
      if (deepest > limit) return deepest;
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

// An index into `array_name` of `doc`, or throws.
std::size_t checked_index(const std::string& path, const json& value, const json& doc, const char* array_name,
                          const std::string& key) {
  const std::size_t size = doc.contains(array_name) && doc[array_name].is_array() ? doc[array_name].size() : 0;
  if (!value.is_number_unsigned() || value.get<std::uint64_t>() >= size)
    throw InputError(path, key, "index " + value.dump() + " is out of range (" + array_name + " has " + std::to_string(size) + ")");
  return static_cast<std::size_t>(value.get<std::uint64_t>());
}

std::uint64_t accessor_count(const std::string& path, const json& doc, const json& index, const std::string& key) {
  const json& a = doc["accessors"][checked_index(path, index, doc, "accessors", key)];
  if (!a.is_object() || !a.contains("count") || !a["count"].is_number_unsigned())
    throw InputError(path, key, "accessor has no count");
  return a["count"].get<std::uint64_t>();
}

// Triangles one instance of mesh `m` holds (indexed: indices / 3; else positions / 3).
// `lists_only` is cleared when a primitive is not a triangle list (mode 4, the default).
std::uint64_t mesh_triangles(const std::string& path, const json& doc, std::size_t m, bool& lists_only) {
  const json& mesh = doc["meshes"][m];
  const std::string key = "meshes[" + std::to_string(m) + "]";
  if (!mesh.is_object() || !mesh.contains("primitives") || !mesh["primitives"].is_array())
    throw InputError(path, key, "mesh has no primitives array");
  std::uint64_t total = 0;
  for (std::size_t p = 0; p < mesh["primitives"].size(); ++p) {
    const json& prim = mesh["primitives"][p];
    const std::string pkey = key + ".primitives[" + std::to_string(p) + "]";
    if (!prim.is_object()) throw InputError(path, pkey, "primitive is not an object");
    if (prim.contains("mode") && prim["mode"] != 4) lists_only = false;
    if (prim.contains("indices")) total = saturating_add(total, accessor_count(path, doc, prim["indices"], pkey + ".indices") / 3);
    else if (prim.contains("attributes") && prim["attributes"].is_object() && prim["attributes"].contains("POSITION"))
      total = saturating_add(total, accessor_count(path, doc, prim["attributes"]["POSITION"], pkey + ".attributes.POSITION") / 3);
  }
  return total;
}

MeshPreflight check_gltf_json(const std::string& path, std::string_view text, const MeshLimits& limits) {
  if (json_depth(text, limits.max_json_depth) > limits.max_json_depth)
    throw InputError(path, "JSON is nested more than " + std::to_string(limits.max_json_depth) + " levels deep");
  json doc;
  try {
    doc = json::parse(text.begin(), text.end());
  } catch (const json::exception& e) {
    throw InputError(path, std::string("not valid glTF JSON: ") + e.what());
  }
  if (!doc.is_object()) throw InputError(path, "glTF JSON must be an object");
  const json nodes = doc.contains("nodes") ? doc["nodes"] : json::array();
  if (!nodes.is_array()) throw InputError(path, "nodes", "must be an array");
  const std::size_t n = nodes.size();
  std::vector<std::vector<std::size_t>> children(n);
  std::vector<int> parents(n, 0);
  std::vector<std::int64_t> mesh_of(n, -1);
  for (std::size_t i = 0; i < n; ++i) {
    const std::string key = "nodes[" + std::to_string(i) + "]";
    const json& node = nodes[i];
    if (!node.is_object()) throw InputError(path, key, "node is not an object");
    if (node.contains("children")) {
      if (!node["children"].is_array()) throw InputError(path, key + ".children", "must be an array");
      for (const json& c : node["children"]) {
        const std::size_t ci = checked_index(path, c, doc, "nodes", key + ".children");
        children[i].push_back(ci);
        ++parents[ci];
      }
    }
    if (node.contains("mesh")) mesh_of[i] = static_cast<std::int64_t>(checked_index(path, node["mesh"], doc, "meshes", key + ".mesh"));
  }
  // Roots: the scenes' nodes, and any node without a parent (assimp imports those too).
  std::vector<std::size_t> roots;
  std::size_t scene_roots = 0;
  if (doc.contains("scenes") && doc["scenes"].is_array())
    for (std::size_t s = 0; s < doc["scenes"].size(); ++s) {
      const json& scene = doc["scenes"][s];
      if (scene.is_object() && scene.contains("nodes") && scene["nodes"].is_array())
        for (const json& r : scene["nodes"])
          roots.push_back(checked_index(path, r, doc, "nodes", "scenes[" + std::to_string(s) + "].nodes"));
    }
  scene_roots = roots.size();
  for (std::size_t i = 0; i < n; ++i)
    if (parents[i] == 0) roots.push_back(i);
  // assimp imports the default scene only; the triangle count can be checked against
  // its result when that scene is the file's one scene and holds every parentless node.
  std::vector<std::size_t> scene_set(roots.begin(), roots.begin() + scene_roots), orphan_set(roots.begin() + scene_roots, roots.end());
  std::sort(scene_set.begin(), scene_set.end());
  std::sort(orphan_set.begin(), orphan_set.end());
  const bool one_scene = doc.contains("scenes") && doc["scenes"].is_array() && doc["scenes"].size() == 1 &&
                         std::adjacent_find(scene_set.begin(), scene_set.end()) == scene_set.end() && scene_set == orphan_set;
  std::sort(roots.begin(), roots.end());
  roots.erase(std::unique(roots.begin(), roots.end()), roots.end());

  // Depth-first from every root with an explicit stack: depth and cycles. A DAG
  // revisits shared nodes, so instance counts are summed by dynamic programming
  // over a topological order instead of by walking the expanded tree.
  std::vector<int> state(n, 0);  // 0 new, 1 on the stack, 2 done
  std::vector<std::size_t> order;  // post-order
  std::vector<int> depth_below(n, 1);
  for (const std::size_t root : roots) {
    if (state[root] == 2) continue;
    std::vector<std::pair<std::size_t, std::size_t>> stack{{root, 0}};
    state[root] = 1;
    while (!stack.empty()) {
      auto& [node, next] = stack.back();
      if (stack.size() > static_cast<std::size_t>(limits.max_node_depth))
        throw InputError(path, "nodes", "the node tree is more than " + std::to_string(limits.max_node_depth) + " levels deep");
      if (next < children[node].size()) {
        const std::size_t c = children[node][next++];
        if (state[c] == 1) throw InputError(path, "nodes[" + std::to_string(c) + "]", "the node graph has a cycle through this node");
        if (state[c] == 0) {
          state[c] = 1;
          stack.emplace_back(c, 0);
        }
        continue;
      }
      for (const std::size_t c : children[node]) depth_below[node] = std::max(depth_below[node], depth_below[c] + 1);
      if (depth_below[node] > limits.max_node_depth)
        throw InputError(path, "nodes", "the node tree is more than " + std::to_string(limits.max_node_depth) + " levels deep");
      state[node] = 2;
      order.push_back(node);
      stack.pop_back();
    }
  }
  std::vector<std::uint64_t> instances(n, 0);
  for (const std::size_t r : roots) instances[r] = saturating_add(instances[r], 1);
  std::uint64_t total_instances = 0, total_triangles = 0;
  bool lists_only = true;
  std::vector<std::int64_t> triangles_of_mesh(doc.contains("meshes") && doc["meshes"].is_array() ? doc["meshes"].size() : 0, -1);
  for (auto it = order.rbegin(); it != order.rend(); ++it) {  // parents before children
    const std::size_t node = *it;
    total_instances = saturating_add(total_instances, instances[node]);
    for (const std::size_t c : children[node]) instances[c] = saturating_add(instances[c], instances[node]);
    if (mesh_of[node] >= 0) {
      std::int64_t& t = triangles_of_mesh[static_cast<std::size_t>(mesh_of[node])];
      if (t < 0)
        t = static_cast<std::int64_t>(std::min<std::uint64_t>(mesh_triangles(path, doc, mesh_of[node], lists_only), INT64_MAX));
      total_triangles = saturating_add(total_triangles, saturating_mul(instances[node], static_cast<std::uint64_t>(t)));
    }
  }
  if (total_instances > limits.max_node_instances)
    throw InputError(path, "nodes", "the node graph expands to " + std::to_string(total_instances) + " node instances (limit " +
                                        std::to_string(limits.max_node_instances) + ")");
  if (total_triangles > limits.max_triangles)
    throw InputError(path, "meshes", "the model instantiates " + std::to_string(total_triangles) + " triangles (limit " +
                                         std::to_string(limits.max_triangles) + ")");
  MeshPreflight out;
  if (lists_only && one_scene) out.declared_triangles = total_triangles;
  return out;
}

std::uint32_t le32(std::string_view d, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<unsigned char>(d[at + i]);
  return v;
}

MeshPreflight check_glb(const std::string& path, std::string_view data, const MeshLimits& limits) {
  if (data.size() < 20 || data.substr(0, 4) != "glTF") throw InputError(path, "not a GLB file (no glTF header)");
  const std::uint32_t json_length = le32(data, 12);
  if (data.substr(16, 4) != "JSON" || json_length > data.size() - 20)
    throw InputError(path, "GLB's first chunk must be JSON and fit in the file");
  return check_gltf_json(path, data.substr(20, json_length), limits);
}

// Whitespace-separated tokens with line numbers, '#' comments removed (OFF, PLY header).
struct Tokens {
  std::string_view text;
  std::size_t at = 0;
  int line = 1;
  bool next(std::string_view& out) {
    for (;;) {
      while (at < text.size() && std::isspace(static_cast<unsigned char>(text[at]))) line += text[at++] == '\n';
      if (at < text.size() && text[at] == '#') {
        while (at < text.size() && text[at] != '\n') ++at;
        continue;
      }
      break;
    }
    if (at >= text.size()) return false;
    const std::size_t start = at;
    while (at < text.size() && !std::isspace(static_cast<unsigned char>(text[at]))) ++at;
    out = text.substr(start, at - start);
    return true;
  }
};

std::uint64_t count_token(const std::string& path, Tokens& t, const char* what) {
  std::string_view s;
  if (!t.next(s)) throw InputError(path, "line " + std::to_string(t.line), std::string("missing the ") + what);
  std::uint64_t v = 0;
  for (char c : s) {
    if (c < '0' || c > '9' || v > UINT64_MAX / 10 - 10)
      throw InputError(path, "line " + std::to_string(t.line), std::string("the ") + what + " must be a whole number, got '" + std::string(s) + "'");
    v = v * 10 + static_cast<unsigned>(c - '0');
  }
  return v;
}

void check_off(const std::string& path, std::string_view data) {
  Tokens t{data};
  std::string_view magic;
  // The header word on its own: assimp reads "OFF6666 7" as a count of 6666.
  if (!t.next(magic) || (magic != "OFF" && magic != "COFF" && magic != "NOFF" && magic != "CNOFF"))
    throw InputError(path, "line 1", "OFF file must start with the word OFF, COFF, NOFF or CNOFF");
  const std::uint64_t nv = count_token(path, t, "vertex count"), nf = count_token(path, t, "face count");
  count_token(path, t, "edge count");
  // Each vertex needs at least 3 numbers of 2 bytes, each face at least 4.
  if (nv > data.size() / 6 || nf > data.size() / 8)
    throw InputError(path, "line 2", "declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                                         " faces, more than a file of " + size_text(data.size()) + " can hold");
  // One vertex a line (colours may follow the coordinates), then one face a line.
  auto skip_line = [&] {
    const std::size_t end = data.find('\n', t.at);
    t.at = end == std::string_view::npos ? data.size() : end;
  };
  skip_line();
  std::string_view s;
  for (std::uint64_t v = 0; v < nv; ++v) {
    if (!t.next(s)) throw InputError(path, "line " + std::to_string(t.line), "file ends before vertex " + std::to_string(v));
    skip_line();
  }
  for (std::uint64_t f = 0; f < nf; ++f) {
    const std::uint64_t k = count_token(path, t, "face's vertex count");
    const int line = t.line;
    if (k > nv + 1) throw InputError(path, "line " + std::to_string(line), "face " + std::to_string(f) + " has " + std::to_string(k) + " vertices, more than the file's " + std::to_string(nv));
    for (std::uint64_t i = 0; i < k; ++i) {
      const std::uint64_t idx = count_token(path, t, "face vertex index");
      if (idx >= nv)
        throw InputError(path, "line " + std::to_string(line), "face " + std::to_string(f) + ": vertex index " + std::to_string(idx) +
                                                                   " is out of range (the file has " + std::to_string(nv) + " vertices)");
    }
    skip_line();  // colours may follow the indices
  }
}

// ASCII STL: solid <name> (facet normal n n n / outer loop / vertex x y z x3 / endloop /
// endfacet)* endsolid, repeated. assimp throws on a cut facet, and leaks as it does.
void check_ascii_stl(const std::string& path, std::string_view data) {
  Tokens t{data};
  std::string_view w;
  auto got = [&](bool read) { return read ? "'" + std::string(w.substr(0, 20)) + "'" : std::string("the end of the file"); };
  auto expect = [&](std::string_view word) {
    const bool read = t.next(w);
    if (!read || w != word)
      throw InputError(path, "line " + std::to_string(t.line), "ASCII STL: expected '" + std::string(word) + "', got " + got(read));
  };
  auto number = [&] {
    double v = 0;
    const bool read = t.next(w);
    if (!read || std::from_chars(w.data(), w.data() + w.size(), v).ptr != w.data() + w.size())
      throw InputError(path, "line " + std::to_string(t.line), "ASCII STL: expected a number, got " + got(read));
  };
  bool any = false;
  while (t.next(w)) {
    if (w != "solid") throw InputError(path, "line " + std::to_string(t.line), "ASCII STL: expected 'solid', got '" + std::string(w.substr(0, 20)) + "'");
    const std::size_t end = data.find('\n', t.at);  // the solid's name
    t.at = end == std::string_view::npos ? data.size() : end;
    for (;;) {
      if (!t.next(w)) throw InputError(path, "line " + std::to_string(t.line), "ASCII STL: file ends before 'endsolid'");
      if (w == "endsolid") {
        const std::size_t name_end = data.find('\n', t.at);
        t.at = name_end == std::string_view::npos ? data.size() : name_end;
        break;
      }
      if (w != "facet") throw InputError(path, "line " + std::to_string(t.line), "ASCII STL: expected 'facet' or 'endsolid', got '" + std::string(w.substr(0, 20)) + "'");
      expect("normal");
      for (int i = 0; i < 3; ++i) number();
      expect("outer");
      expect("loop");
      for (int v = 0; v < 3; ++v) {
        expect("vertex");
        for (int i = 0; i < 3; ++i) number();
      }
      expect("endloop");
      expect("endfacet");
      any = true;
    }
  }
  if (!any) throw InputError(path, "ASCII STL holds no facets");
}

void check_binary_stl(const std::string& path, std::string_view data) {
  if (data.size() < 84) return;  // assimp refuses it
  const std::uint64_t count = le32(data, 80);
  if (84 + count * 50 > data.size())
    throw InputError(path, "binary STL declares " + std::to_string(count) + " triangles, more than the file holds");
}

}  // namespace

std::string mesh_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

MeshPreflight preflight_mesh_file(const std::string& path, const MeshLimits& limits) {
  const std::string ext = mesh_extension(path);
  static constexpr std::string_view kFormats[] = {".obj", ".ply", ".stl", ".off", ".gltf", ".glb"};
  if (std::find(std::begin(kFormats), std::end(kFormats), ext) == std::end(kFormats))
    throw InputError(path, "unsupported mesh format '" + ext + "' (ModelView reads .obj, .ply, .stl, .off, .gltf and .glb)");
  if (ext == ".obj") {  // nothing of its structure is checked here: only its size
    require_readable_file(path, limits.max_file_bytes);
    return {};
  }
  const std::string data = read_file(path, limits.max_file_bytes);
  if (ext == ".gltf") return check_gltf_json(path, data, limits);
  if (ext == ".glb") return check_glb(path, data, limits);
  if (ext == ".ply") {
    MeshPreflight out;
    out.ply = read_ply(path, data);
    return out;
  }
  if (ext == ".off") check_off(path, data);
  else if (ext == ".stl") {
    // assimp's own test: "solid" at the start and the size not that of a binary file.
    const bool binary = data.size() >= 84 && 84 + std::uint64_t{le32(data, 80)} * 50 == data.size();
    if (std::string_view(data).starts_with("solid") && !binary) check_ascii_stl(path, data);
    else check_binary_stl(path, data);
  }
  return {};
}

}  // namespace mv
