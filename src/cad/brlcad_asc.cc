// cad/brlcad_asc.cc: the reader of BRL-CAD ASCII databases (cad/brlcad_db.h). This
// file picks the format and makes the checks that need the whole file (members that
// exist, no cycles); brlcad_asc_v4.cc and brlcad_asc_v5.cc parse the two formats.
#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <unordered_map>
#include <unordered_set>
#include <utility>

#include "cad/brlcad_asc_internal.h"
#include "cad/brlcad_db.h"
#include "geometry/error.h"
#include "geometry/file_io.h"

namespace mv::brlcad {

const char* kind_name(const Shape& shape) {
  struct Visitor {
    const char* operator()(const Arb8&) const { return "arb8"; }
    const char* operator()(const Tgc&) const { return "tgc"; }
    const char* operator()(const Ell&) const { return "ell"; }
    const char* operator()(const Tor&) const { return "tor"; }
    const char* operator()(const Pipe&) const { return "pipe"; }
    const char* operator()(const Arbn&) const { return "arbn"; }
    const char* operator()(const HalfSpace&) const { return "half"; }
  };
  return std::visit(Visitor{}, shape);
}

Tree::~Tree() {
  // Each subtree is rotated into a chain hanging off `right` and unlinked node by node,
  // so every node is destroyed childless (its own ~Tree does nothing) and no memory is
  // needed on the way: O(nodes) time, O(1) stack, cannot throw.
  for (std::unique_ptr<Tree>* start : {&left, &right}) {
    std::unique_ptr<Tree> node = std::move(*start);
    while (node) {
      if (node->left) {
        std::unique_ptr<Tree> l = std::move(node->left);
        node->left = std::move(l->right);
        l->right = std::move(node);
        node = std::move(l);
      } else {
        std::unique_ptr<Tree> next = std::move(node->right);
        node.reset();
        node = std::move(next);
      }
    }
  }
}

namespace {

// Calls f(leaf) for every leaf of `tree`, with an explicit stack.
template <class F>
void for_each_leaf(const Tree* tree, F&& f) {
  std::vector<const Tree*> stack;
  if (tree) stack.push_back(tree);
  while (!stack.empty()) {
    const Tree* t = stack.back();
    stack.pop_back();
    if (t->is_leaf()) {
      f(*t);
      continue;
    }
    stack.push_back(t->right.get());
    stack.push_back(t->left.get());
  }
}

}  // namespace

std::vector<std::string> Database::tops() const {
  std::unordered_set<std::string_view> referenced;
  for (const auto& [name, comb] : combinations)
    for_each_leaf(comb.tree.get(), [&](const Tree& leaf) { referenced.insert(leaf.name); });
  std::vector<std::string> out;
  for (const auto& [name, solid] : solids)
    if (!referenced.count(name)) out.push_back(name);
  for (const auto& [name, comb] : combinations)
    if (!referenced.count(name)) out.push_back(name);
  std::sort(out.begin(), out.end());
  return out;
}

std::optional<std::array<unsigned char, 3>> Database::colour_of(const Combination& region) const {
  if (region.rgb) return region.rgb;
  // The table is keyed by region_id, which only regions carry. Later entries win where
  // ranges overlap, as BRL-CAD's table does (a new entry replaces what it overlaps).
  if (!region.region) return std::nullopt;
  for (auto it = colour_table.rbegin(); it != colour_table.rend(); ++it)
    if (it->low <= region.region_id && region.region_id <= it->high) return it->rgb;
  return std::nullopt;
}

namespace detail {

void fail(const std::string& path, int line, const std::string& what) {
  throw InputError(path, "line " + std::to_string(line), what);
}

namespace {
// from_chars takes no leading '+', which C's atof (asc2g) and Tcl accept: strip one.
bool strip_plus(std::string_view& token) {
  if (token.empty() || token.front() != '+') return !token.empty();
  token.remove_prefix(1);
  return !token.empty() && token.front() != '+' && token.front() != '-';
}
}  // namespace

std::optional<double> to_double(std::string_view token) {
  if (!strip_plus(token)) return std::nullopt;
  double v = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (end != token.data() + token.size()) return std::nullopt;
  if (ec == std::errc::result_out_of_range) {
    // from_chars leaves no value for 1e999 or 1e-999. Read through long double (range
    // 1e+-4932, and locale-independent unlike strtod): an overflow becomes +-inf (then
    // refused as not finite), an underflow 0 or a denormal, as strtod would make it.
    long double wide = 0;
    const auto [wide_end, wide_ec] = std::from_chars(token.data(), token.data() + token.size(), wide);
    if (wide_ec != std::errc() || wide_end != end) return std::numeric_limits<double>::infinity();
    return static_cast<double>(wide);
  }
  if (ec != std::errc()) return std::nullopt;
  return v;
}

std::optional<long long> to_integer(std::string_view token) {
  if (!strip_plus(token)) return std::nullopt;
  long long v = 0;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), v);
  if (ec != std::errc() || end != token.data() + token.size()) return std::nullopt;
  return v;
}

std::string quote(std::string_view token) {
  constexpr std::size_t kShown = 40;  // a hostile token is not echoed whole
  std::string out(1, '\'');
  out.append(token.substr(0, kShown));
  out.append(token.size() > kShown ? "...'" : "'");
  return out;
}

double number(ParseState& st, int line, std::string_view token, std::string_view what) {
  const std::optional<double> v = to_double(token);
  if (!v) fail(st.path, line, std::string(what) + ": " + quote(token) + " is not a number");
  if (!std::isfinite(*v)) fail(st.path, line, std::string(what) + ": " + quote(token) + " is not a finite number");
  return *v;
}

int integer(ParseState& st, int line, std::string_view token, std::string_view what, long long lo, long long hi) {
  const std::optional<long long> v = to_integer(token);
  if (!v) fail(st.path, line, std::string(what) + ": " + quote(token) + " is not an integer");
  if (*v < lo || *v > hi)
    fail(st.path, line,
         std::string(what) + ": " + std::to_string(*v) + " is outside [" + std::to_string(lo) + ", " +
             std::to_string(hi) + "]");
  return static_cast<int>(*v);
}

Eigen::Matrix4d placement_matrix(ParseState& st, int line, const double (&values)[16]) {
  Eigen::Matrix4d m;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) m(r, c) = values[4 * r + c];
  // Element 15 is a homogeneous (inverse) scale: BRL-CAD writes a uniform scale s as
  // 1/s there. Dividing it out leaves a matrix that maps points directly.
  const double w = m(3, 3);
  if (w == 0.0 || !std::isfinite(w))
    fail(st.path, line, "placement matrix has 0 in element 15 (its homogeneous scale)");
  if (w != 1.0) m /= w;
  if (!m.allFinite()) fail(st.path, line, "placement matrix is not finite once its homogeneous scale is divided out");
  return m;
}

void normalise_plane(ParseState& st, int line, Eigen::Vector3d& n, double& d, std::string_view what) {
  const double len = n.stableNorm();  // no overflow for components near 1e308
  if (!(len > 0.0) || !std::isfinite(len)) fail(st.path, line, std::string(what) + ": the plane's normal is zero");
  n /= len;
  d /= len;
}

std::unique_ptr<Tree> new_tree_node(ParseState& st, int line) {
  if (++st.tree_nodes > kMaxTreeNodes)
    fail(st.path, line,
         "the file's trees hold more than " + std::to_string(kMaxTreeNodes) + " nodes (members and operations)");
  return std::make_unique<Tree>();
}

namespace {
// Every number of the shape is finite. The values read are, but what is derived from
// them (v4's absolute ARB vertices, a torus radius) can overflow.
bool is_finite(const Shape& shape) {
  struct Visitor {
    bool operator()(const Arb8& a) const {
      return std::all_of(a.vertices.begin(), a.vertices.end(), [](const Eigen::Vector3d& v) { return v.allFinite(); });
    }
    bool operator()(const Tgc& t) const {
      return t.v.allFinite() && t.h.allFinite() && t.a.allFinite() && t.b.allFinite() && t.c.allFinite() &&
             t.d.allFinite();
    }
    bool operator()(const Ell& e) const {
      return e.v.allFinite() && e.a.allFinite() && e.b.allFinite() && e.c.allFinite();
    }
    bool operator()(const Tor& t) const {
      return t.v.allFinite() && t.h.allFinite() && std::isfinite(t.r_a) && std::isfinite(t.r_h);
    }
    bool operator()(const Pipe& p) const {
      return std::all_of(p.points.begin(), p.points.end(), [](const PipePoint& q) {
        return q.position.allFinite() && std::isfinite(q.outer_diameter) && std::isfinite(q.inner_diameter) &&
               std::isfinite(q.bend_radius);
      });
    }
    bool operator()(const Arbn& a) const {
      return std::all_of(a.planes.begin(), a.planes.end(), [](const Eigen::Vector4d& p) { return p.allFinite(); });
    }
    bool operator()(const HalfSpace& h) const { return h.normal.allFinite() && std::isfinite(h.distance); }
  };
  return std::visit(Visitor{}, shape);
}
}  // namespace

void add_solid(ParseState& st, Solid solid) {
  if (st.db.solids.count(solid.name) || st.db.combinations.count(solid.name))
    fail(st.path, solid.line, "the name " + quote(solid.name) + " is defined twice");
  if (!is_finite(solid.shape))
    fail(st.path, solid.line, "solid " + quote(solid.name) + " has values too large to be finite once converted");
  std::string name = solid.name;
  st.db.solids.emplace(std::move(name), std::move(solid));
}

void add_combination(ParseState& st, Combination comb) {
  if (st.db.solids.count(comb.name) || st.db.combinations.count(comb.name))
    fail(st.path, comb.line, "the name " + quote(comb.name) + " is defined twice");
  std::string name = comb.name;
  st.db.combinations.emplace(std::move(name), std::move(comb));
}

namespace {

// Every member names an object of the file, and no combination contains itself. The
// graph is walked depth first with an explicit stack (a hostile file may nest
// combinations a million deep).
void check_references(ParseState& st) {
  const Database& db = st.db;
  std::unordered_map<std::string_view, int> index;
  std::vector<const std::string*> names;
  for (const auto& [name, comb] : db.combinations) {
    index.emplace(name, static_cast<int>(names.size()));
    names.push_back(&name);
  }
  struct Edge {
    int to;
    int line;
  };
  std::vector<std::vector<Edge>> edges(names.size());
  std::vector<const Tree*> stack;
  for (const auto& [name, comb] : db.combinations) {
    const auto lines = st.member_lines.find(name);
    std::size_t leaf = 0;
    // Leaves left to right, which is the order of v4's member records.
    if (comb.tree) stack.push_back(comb.tree.get());
    while (!stack.empty()) {
      const Tree* t = stack.back();
      stack.pop_back();
      if (!t->is_leaf()) {
        stack.push_back(t->right.get());
        stack.push_back(t->left.get());
        continue;
      }
      const int line = lines != st.member_lines.end() && leaf < lines->second.size() ? lines->second[leaf] : comb.line;
      ++leaf;
      if (const auto it = index.find(t->name); it != index.end()) {
        edges[index.at(name)].push_back({it->second, line});
      } else if (!db.solids.count(t->name)) {
        fail(st.path, line, quote(name) + " refers to " + quote(t->name) + ", which is not defined");
      }
    }
  }

  enum : unsigned char { unvisited, on_path, done };
  std::vector<unsigned char> state(names.size(), unvisited);
  struct Frame {
    int node;
    std::size_t next_edge;
  };
  std::vector<Frame> path;
  for (int start = 0; start < static_cast<int>(names.size()); ++start) {
    if (state[start] != unvisited) continue;
    state[start] = on_path;
    path.push_back({start, 0});
    while (!path.empty()) {
      const Frame f = path.back();
      if (f.next_edge == edges[f.node].size()) {
        state[f.node] = done;
        path.pop_back();
        continue;
      }
      ++path.back().next_edge;
      const Edge e = edges[f.node][f.next_edge];
      if (state[e.to] == unvisited) {
        state[e.to] = on_path;
        path.push_back({e.to, 0});
      } else if (state[e.to] == on_path) {
        // The cycle is the path from e.to's frame to here; named in full when short.
        std::size_t first = path.size();
        while (path[first - 1].node != e.to) --first;
        --first;
        std::string cycle;
        const std::size_t length = path.size() - first;
        constexpr std::size_t kShown = 8;
        for (std::size_t i = first; i < path.size() && i < first + kShown; ++i)
          cycle += quote(*names[path[i].node]) + " -> ";
        if (length > kShown) cycle += "... (" + std::to_string(length) + " combinations) -> ";
        cycle += quote(*names[e.to]);
        fail(st.path, e.line, "combination " + quote(*names[e.to]) + " contains itself: " + cycle);
      }
    }
  }
}

bool is_v5(std::string_view text) {
  constexpr const char* kSpace = " \t\r\n\v\f";  // Tcl's white space
  std::size_t i = text.find_first_not_of(kSpace);
  if (i == std::string_view::npos) return false;
  if (text[i] == '#') return true;  // a Tcl comment; v4 has no comments
  const std::size_t end = text.find_first_of(" \t\r\n\v\f;{", i);
  const std::string_view word = text.substr(i, end == std::string_view::npos ? std::string_view::npos : end - i);
  for (const char* command : {"title", "units", "put", "attr", "color"})
    if (word == command) return true;
  return false;
}

}  // namespace
}  // namespace detail

Database parse_asc(std::string_view text, const std::string& path) {
  if (text.find_first_not_of(" \t\r\n\v\f") == std::string_view::npos)
    throw InputError(path, "holds no BRL-CAD records (it is blank)");
  detail::ParseState st{path, {}, {}, 0};
  if (detail::is_v5(text)) {
    st.db.format_version = 5;
    detail::parse_v5(text, st);
  } else {
    st.db.format_version = 4;
    detail::parse_v4(text, st);
  }
  detail::check_references(st);
  return std::move(st.db);
}

Database read_asc(const std::string& path) { return parse_asc(read_file(path), path); }

}  // namespace mv::brlcad
