#include "model/ply_structure.h"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstring>
#include <optional>
#include <vector>

#include "geometry/error.h"
#include "geometry/file_io.h"
#include "geometry/text_words.h"

namespace mv {
namespace {

enum class Format { ascii, little, big };

struct Type {
  int bytes = 0;
  bool integer = true, is_signed = false;
};

std::optional<Type> type_named(std::string_view n) {
  if (n == "char" || n == "int8") return Type{1, true, true};
  if (n == "uchar" || n == "uint8") return Type{1, true, false};
  if (n == "short" || n == "int16") return Type{2, true, true};
  if (n == "ushort" || n == "uint16") return Type{2, true, false};
  if (n == "int" || n == "int32") return Type{4, true, true};
  if (n == "uint" || n == "uint32") return Type{4, true, false};
  if (n == "float" || n == "float32") return Type{4, false, true};
  if (n == "double" || n == "float64") return Type{8, false, true};
  return std::nullopt;
}

struct Property {
  std::string name;
  Type type;                  // the value type (a list's items)
  std::optional<Type> count;  // a list's count type
};

struct Element {
  std::string name;
  std::uint64_t count = 0;
  std::vector<Property> properties;
};

bool is_index_list(const Property& p) { return p.count && (p.name == "vertex_indices" || p.name == "vertex_index"); }

class Checker {
 public:
  Checker(const std::string& path, std::string_view data) : path_(path), data_(data) {}

  void run() {
    header();
    const Element* vertex = find("vertex");
    if (!vertex) fail("", "PLY file has no vertex element");
    for (const char* axis : {"x", "y", "z"})
      if (std::none_of(vertex->properties.begin(), vertex->properties.end(), [&](const Property& p) { return p.name == axis && !p.count; }))
        fail("", std::string("the vertex element has no scalar property ") + axis);
    // Elements other than vertex and face, and face lists other than the vertex indices,
    // are refused: assimp reads them by name and crashed on a face list it did not know.
    for (const Element& e : elements_) {
      if (e.name != "vertex" && e.name != "face")
        fail("", "PLY element '" + e.name.substr(0, 40) + "' is not one ModelView reads (vertex, face)");
      for (const Property& p : e.properties) {
        if (!p.count) continue;
        if (e.name != "face" || !is_index_list(p))
          fail("", "PLY list property '" + p.name.substr(0, 40) + "' of " + e.name +
                       " is not one ModelView reads (face vertex_indices or vertex_index)");
      }
    }
    if (vertex->count > kMaxPlyVertices) fail("", "the file declares " + std::to_string(vertex->count) + " vertices (limit " + std::to_string(kMaxPlyVertices) + ")");
    if (const Element* face = find("face"); face && face->count > kMaxPlyFaces)
      fail("", "the file declares " + std::to_string(face->count) + " faces (limit " + std::to_string(kMaxPlyFaces) + ")");
    if (const Element* face = find("face");
        face && std::count_if(face->properties.begin(), face->properties.end(), [](const Property& p) { return p.count.has_value(); }) != 1)
      fail("", "the face element must have exactly one list property (vertex_indices)");
    vertices_ = vertex->count;
    if (format_ == Format::ascii) ascii_body();
    else binary_body();
  }

 private:
  [[noreturn]] void fail(const std::string& where, const std::string& what) const { throw InputError(path_, where, what); }
  std::string line_key(std::uint64_t n) const { return "line " + std::to_string(n); }
  const Element* find(std::string_view name) const {
    for (const Element& e : elements_)
      if (e.name == name) return &e;
    return nullptr;
  }

  void header() {
    constexpr std::size_t kHeaderWindow = 64 << 10;
    const std::string_view window = data_.substr(0, std::min(data_.size(), kHeaderWindow));
    // The line must be exactly "end_header" ("end_headere 12" is not it): assimp and
    // this check must agree on where the body starts.
    std::size_t end = std::string_view::npos;
    for (std::size_t at = window.find("\nend_header"); at != std::string_view::npos; at = window.find("\nend_header", at + 1)) {
      const std::string_view rest = window.substr(at + 11);
      if (rest.empty() || rest.starts_with("\n") || rest.starts_with("\r\n")) {
        end = at;
        break;
      }
    }
    if (!window.starts_with("ply") || end == std::string_view::npos)
      fail("", "PLY header must start with 'ply' and end with an end_header line within the first 64 KB");
    std::size_t at = 0;
    bool format_seen = false;
    while (at <= end) {
      const std::size_t nl = data_.find('\n', at);
      const std::string_view line = data_.substr(at, nl - at);
      ++line_;
      at = nl + 1;
      const auto w = words_of(line);
      if (line_ == 1) {
        if (w.size() != 1 || w[0] != "ply") fail(line_key(line_), "the first line must be 'ply'");
        continue;
      }
      if (w.empty()) fail(line_key(line_), "blank line in the PLY header");
      if (w[0] == "comment" || w[0] == "obj_info") continue;
      if (w[0] == "format") {
        if (w.size() != 3 || w[2] != "1.0") fail(line_key(line_), "format line must read 'format <ascii|binary_little_endian|binary_big_endian> 1.0'");
        if (w[1] == "ascii") format_ = Format::ascii;
        else if (w[1] == "binary_little_endian") format_ = Format::little;
        else if (w[1] == "binary_big_endian") format_ = Format::big;
        else fail(line_key(line_), "unknown PLY format '" + std::string(w[1]) + "'");
        format_seen = true;
      } else if (w[0] == "element") {
        std::uint64_t count = 0;
        if (w.size() != 3 || std::from_chars(w[2].data(), w[2].data() + w[2].size(), count).ptr != w[2].data() + w[2].size())
          fail(line_key(line_), "element line must read 'element <name> <count>'");
        elements_.push_back({std::string(w[1]), count, {}});
      } else if (w[0] == "property") {
        if (elements_.empty()) fail(line_key(line_), "property before any element");
        Property p;
        if (w.size() == 5 && w[1] == "list") {
          const auto c = type_named(w[2]), t = type_named(w[3]);
          if (!c || !t || !c->integer) fail(line_key(line_), "list property must read 'property list <integer type> <type> <name>'");
          p = {std::string(w[4]), *t, *c};
        } else if (w.size() == 3) {
          const auto t = type_named(w[1]);
          if (!t) fail(line_key(line_), "unknown property type '" + std::string(w[1]) + "'");
          p = {std::string(w[2]), *t, std::nullopt};
        } else {
          fail(line_key(line_), "property line must read 'property <type> <name>' or 'property list <type> <type> <name>'");
        }
        elements_.back().properties.push_back(p);
      } else if (w[0] == "end_header") {
        break;
      } else {
        fail(line_key(line_), "unknown PLY header line '" + std::string(line.substr(0, 40)) + "'");
      }
    }
    if (!format_seen) fail("", "PLY header has no format line");
    ++line_;  // the end_header line (the loop stops at the newline before it)
    body_ = end + 1 + std::strlen("end_header");
    if (body_ < data_.size() && data_[body_] == '\r') ++body_;
    if (body_ < data_.size() && data_[body_] == '\n') ++body_;
    std::uint64_t items = 0;
    for (const Element& e : elements_) items += e.count;
    if (items > data_.size() - std::min(data_.size(), body_))
      fail("", "the header declares " + std::to_string(items) + " elements, more than the " +
                   size_text(data_.size() - std::min(data_.size(), body_)) + " after it can hold");
  }

  void check_index(const Element& e, std::uint64_t item, const Property& p, double index, std::uint64_t list_size,
                   const std::string& where) const {
    if (!is_index_list(p) || e.name != "face") return;
    if (list_size < 3) fail(where, "face " + std::to_string(item) + " has " + std::to_string(list_size) + " vertices; a face needs 3 or more");
    if (!(index >= 0 && index < static_cast<double>(vertices_)))
      fail(where, "face " + std::to_string(item) + ": vertex index " + std::to_string(static_cast<long long>(index)) +
                      " is out of range (the file has " + std::to_string(vertices_) + " vertices)");
  }

  // The values ModelView keeps: vertex x, y, z and the face index lists.
  void keep_scalar(const Element& e, const Property& p, double v) {
    if (e.name != "vertex") return;
    if (p.name == "intensity" || p.name == "reflectance" || p.name == "scalar_intensity") {
      if (mesh_.intensity.size() < mesh_.positions.size()) mesh_.intensity.push_back(static_cast<float>(v));
      return;
    }
    const int axis = p.name == "x" ? 0 : p.name == "y" ? 1 : p.name == "z" ? 2 : -1;
    if (axis < 0) return;
    if (axis == 0) mesh_.positions.emplace_back(0, 0, 0);
    if (mesh_.positions.empty()) fail("", "the vertex element must list x before y and z");
    mesh_.positions.back()[axis] = v;
  }
  void keep_index(const Element& e, std::uint64_t item, const Property& p, double index, std::uint64_t list_size,
                  const std::string& where) {
    check_index(e, item, p, index, list_size, where);
    if (e.name == "face" && is_index_list(p)) mesh_.indices.push_back(static_cast<std::uint32_t>(index));
  }
  void end_list(const Element& e, const Property& p) {
    if (e.name == "face" && is_index_list(p)) mesh_.face_ends.push_back(mesh_.indices.size());
  }

 public:
  PlyMesh take_mesh() { return std::move(mesh_); }

 private:
  void ascii_body() {
    std::size_t at = body_;
    for (const Element& e : elements_)
      for (std::uint64_t item = 0; item < e.count; ++item) {
        // One element a line; blank lines are skipped.
        std::vector<std::string_view> w;
        while (w.empty()) {
          if (at >= data_.size()) fail(line_key(line_), "file ends before " + e.name + " " + std::to_string(item));
          std::size_t nl = data_.find('\n', at);
          if (nl == std::string_view::npos) nl = data_.size();
          w = words_of(data_.substr(at, nl - at));
          at = nl + 1;
          ++line_;
        }
        const std::string where = line_key(line_);
        std::size_t k = 0;
        auto value = [&](const Type& t) {
          if (k >= w.size()) fail(where, e.name + " " + std::to_string(item) + " has too few values");
          const std::string_view s = w[k++];
          double v = 0;
          const char* end = nullptr;
          if (t.integer) {
            long long i = 0;
            end = std::from_chars(s.data(), s.data() + s.size(), i).ptr;
            v = static_cast<double>(i);
            if (!t.is_signed && i < 0) end = nullptr;
          } else {
            end = std::from_chars(s.data(), s.data() + s.size(), v).ptr;
          }
          if (end != s.data() + s.size()) fail(where, "'" + std::string(s.substr(0, 20)) + "' is not a number of type " + (t.integer ? "integer" : "real"));
          return v;
        };
        for (const Property& p : e.properties) {
          if (!p.count) {
            keep_scalar(e, p, value(p.type));
            continue;
          }
          const double n = value(*p.count);
          if (n < 0 || n > static_cast<double>(w.size())) fail(where, "list of " + std::to_string(static_cast<long long>(n)) + " values on a line of " + std::to_string(w.size()));
          for (std::uint64_t j = 0; j < static_cast<std::uint64_t>(n); ++j) keep_index(e, item, p, value(p.type), static_cast<std::uint64_t>(n), where);
          if (n == 0) check_index(e, item, p, 0, 0, where);
          end_list(e, p);
        }
        if (k != w.size()) fail(where, e.name + " " + std::to_string(item) + " has " + std::to_string(w.size()) + " values, the header says " + std::to_string(k));
      }
  }

  double read_binary(std::size_t& at, const Type& t, const std::string& what) const {
    if (at + static_cast<std::size_t>(t.bytes) > data_.size()) fail("", "file ends inside " + what);
    unsigned char b[8];
    std::memcpy(b, data_.data() + at, static_cast<std::size_t>(t.bytes));
    if (format_ == Format::big) std::reverse(b, b + t.bytes);
    at += static_cast<std::size_t>(t.bytes);
    if (!t.integer) {
      if (t.bytes == 4) {
        float f;
        std::memcpy(&f, b, 4);
        return f;
      }
      double d;
      std::memcpy(&d, b, 8);
      return d;
    }
    std::uint64_t u = 0;
    for (int i = t.bytes - 1; i >= 0; --i) u = (u << 8) | b[i];
    if (t.is_signed && (u >> (8 * t.bytes - 1)) & 1) return static_cast<double>(u) - static_cast<double>(std::uint64_t{1} << (8 * t.bytes - 1)) * 2;
    return static_cast<double>(u);
  }

  void binary_body() {
    std::size_t at = body_;
    for (const Element& e : elements_)
      for (std::uint64_t item = 0; item < e.count; ++item) {
        const std::string what = e.name + " " + std::to_string(item);
        for (const Property& p : e.properties) {
          if (!p.count) {
            keep_scalar(e, p, read_binary(at, p.type, what));
            continue;
          }
          const double n = read_binary(at, *p.count, what);
          if (n < 0 || n * p.type.bytes > static_cast<double>(data_.size() - at)) fail("", what + ": a list of " + std::to_string(static_cast<long long>(n)) + " values runs past the end of the file");
          for (std::uint64_t j = 0; j < static_cast<std::uint64_t>(n); ++j) keep_index(e, item, p, read_binary(at, p.type, what), static_cast<std::uint64_t>(n), "");
          if (n == 0) check_index(e, item, p, 0, 0, "");
          end_list(e, p);
        }
      }
  }

  const std::string& path_;
  std::string_view data_;
  Format format_ = Format::ascii;
  std::vector<Element> elements_;
  std::size_t body_ = 0;
  std::uint64_t line_ = 0, vertices_ = 0;
  PlyMesh mesh_;
};

[[noreturn]] void fail_no_faces(const std::string& path) { throw InputError(path, "the PLY file has no faces"); }

}  // namespace

PlyMesh read_ply(const std::string& path, std::string_view data) {
  Checker checker(path, data);
  checker.run();
  PlyMesh mesh = checker.take_mesh();
  if (mesh.face_ends.empty()) fail_no_faces(path);
  return mesh;
}

PlyMesh read_ply_points(const std::string& path, std::string_view data) {
  Checker checker(path, data);
  checker.run();
  PlyMesh mesh = checker.take_mesh();
  if (mesh.positions.empty()) throw InputError(path, "the PLY file has no vertices");
  // A file listing intensity before x would leave one value short; keep none then.
  if (mesh.intensity.size() != mesh.positions.size()) mesh.intensity.clear();
  return mesh;
}

}  // namespace mv
