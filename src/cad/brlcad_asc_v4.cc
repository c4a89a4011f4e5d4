// cad/brlcad_asc_v4.cc: the v4 line format of g2asc (cad/brlcad_db.h), one record a
// line, told apart by its first character (BRL-CAD's db4.h):
//   I <units code> v4            then the title on the next line, whatever it holds
//   S <type> <name> <cgtype> <24 numbers>   a solid ("GED primitive type" 16/18/19/20/24)
//   C <Y|N|R|P|V> <name> <region id> <aircode> <#members> <comgeom #> <material> <los>
//     <override> <r> <g> <b> [<has shader> <has shader args> [<inherit>]]
//     then the shader line and its argument line when flagged, then the members:
//   M <u|-|+> <name> <16 matrix numbers> [<comgeom #>]
//   m <flags> <low> <high> <r> <g> <b>       the region-id colour table
//   w <name> / <id> <od> <bend> <x> <y> <z> lines / END_PIPE <name>   a pipe
//   n <name> <count> / n <a> <b> <c> <d> lines                        an arbn
// The lengths are millimetres: v4 databases hold mm, the units code is only the
// editing unit.
#include <array>
#include <memory>
#include <utility>
#include <vector>

#include "cad/brlcad_asc_internal.h"
#include "geometry/text_words.h"

namespace mv::brlcad::detail {
namespace {

struct Line {
  std::string_view text;
  int number = 0;
};

// Lines of the text, one at a time, with one line of lookahead (a combination ends at
// the first record that is not one of its members).
class LineReader {
 public:
  explicit LineReader(std::string_view text) : text_(text) {}

  bool peek(Line& out) {
    if (pos_ >= text_.size()) return false;  // also: nothing after the last newline
    std::size_t end = text_.find('\n', pos_);
    if (end == std::string_view::npos) end = text_.size();
    std::string_view line = text_.substr(pos_, end - pos_);
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    out = {line, number_ + 1};
    next_pos_ = end + 1;
    return true;
  }
  void consume() {
    pos_ = next_pos_;
    ++number_;
  }
  bool next(Line& out) {
    if (!peek(out)) return false;
    consume();
    return true;
  }
  int last_number() const { return number_; }

 private:
  std::string_view text_;
  std::size_t pos_ = 0, next_pos_ = 0;
  int number_ = 0;
};

// No record has more fields; a longer line is kept to this many (and counted whole), so
// that a hostile line of a million one-letter fields costs no memory.
constexpr std::size_t kMaxFields = 64;

// The white-space separated fields of `line` (the first kMaxFields of them); returns
// how many there are.
std::size_t split(std::string_view line, std::vector<std::string_view>& tokens) {
  tokens.clear();
  std::size_t i = 0, count = 0;
  while (true) {
    i = line.find_first_not_of(" \t", i);
    if (i == std::string_view::npos) return count;
    std::size_t end = line.find_first_of(" \t", i);
    if (end == std::string_view::npos) end = line.size();
    if (++count <= kMaxFields) tokens.push_back(line.substr(i, end - i));
    i = end;
  }
}

std::string count_text(std::size_t n) { return std::to_string(n); }

Eigen::Vector3d vec(const std::array<double, 24>& v, int i) { return {v[i], v[i + 1], v[i + 2]}; }

class V4Parser {
 public:
  V4Parser(std::string_view text, ParseState& st) : in_(text), st_(st) {}

  void run() {
    Line line;
    while (in_.next(line)) {
      fields_ = split(line.text, tok_);
      if (tok_.empty()) continue;  // blank lines carry nothing
      if (tok_[0].size() != 1) fail(st_.path, line.number, "unknown record " + quote(tok_[0]));
      switch (tok_[0][0]) {
        case 'I': ident(line); break;
        case 'S': solid(line); break;
        case 'C': combination(line); break;
        case 'M': fail(st_.path, line.number, "member record (M) outside a combination");
        case 'm': colour(line); break;
        case 'w': pipe(line); break;
        case 'n': arbn(line); break;
        case 'F': break;  // a free (deleted) record
        default: unsupported(line);
      }
    }
  }

 private:
  void expect_tokens(const Line& line, std::size_t lo, std::size_t hi, const char* what) {
    if (fields_ >= lo && fields_ <= hi) return;
    const std::string wanted = lo == hi ? count_text(lo) : count_text(lo) + " to " + count_text(hi);
    fail(st_.path, line.number,
         std::string(what) + " record has " + count_text(fields_) + " fields, expected " + wanted);
  }

  // Records that hold geometry this reader cannot represent: an error, never a silent
  // loss of part of the model.
  [[noreturn]] void unsupported(const Line& line) {
    static constexpr std::pair<char, const char*> kKnown[] = {{'A', "ARS solid"},
                                                              {'B', "ARS solid data"},
                                                              {'P', "polysolid"},
                                                              {'Q', "polysolid data"},
                                                              {'b', "B-spline solid"},
                                                              {'D', "B-spline surface"},
                                                              {'s', "string solid (dsp, ebm or vol)"},
                                                              {'N', "NMG solid"},
                                                              {'p', "particle"},
                                                              {'c', "FASTGEN cline"},
                                                              {'t', "bag of triangles (bot)"},
                                                              {'e', "extrusion"},
                                                              {'d', "sketch"}};
    for (const auto& [id, what] : kKnown)
      if (tok_[0][0] == id) fail(st_.path, line.number, std::string("unsupported record '") + id + "' (" + what + ")");
    fail(st_.path, line.number, "unknown record " + quote(tok_[0]));
  }

  void ident(const Line& line) {
    expect_tokens(line, 2, 3, "ident (I)");
    integer(st_, line.number, tok_[1], "ident units code", 0, 9);
    Line title;
    if (!in_.next(title)) fail(st_.path, line.number, "ident record (I) without its title line");
    st_.db.title = std::string(trimmed(title.text, " \t"));
  }

  void solid(const Line& line) {
    expect_tokens(line, 28, 28, "solid (S)");
    const int type = integer(st_, line.number, tok_[1], "solid type", -1000000, 1000000);
    std::array<double, 24> v{};
    for (int i = 0; i < 24; ++i) v[i] = number(st_, line.number, tok_[4 + i], "solid value");
    Solid s;
    s.name = std::string(tok_[2]);
    s.line = line.number;
    switch (type) {
      case 16: {  // TOR: V, H = normal * minor radius, A = major radius vector (asc2g)
        Tor t;
        t.v = vec(v, 0);
        Eigen::Vector3d h = vec(v, 3);
        t.r_h = h.stableNorm();
        t.r_a = vec(v, 6).stableNorm();
        if (!(t.r_h > 0.0)) fail(st_.path, line.number, "torus " + quote(s.name) + " has a zero H vector (no normal)");
        t.h = h / t.r_h;
        t.r_h = std::min(t.r_h, t.r_a);  // asc2g's guard against rounding making r_h > r_a
        s.shape = t;
        break;
      }
      case 18:  // GENTGC: V, H, A, B, C, D
        s.shape = Tgc{vec(v, 0), vec(v, 3), vec(v, 6), vec(v, 9), vec(v, 12), vec(v, 15)};
        break;
      case 19:  // GENELL: V, A, B, C
        s.shape = Ell{vec(v, 0), vec(v, 3), vec(v, 6), vec(v, 9)};
        break;
      case 20: {  // GENARB8: vertex 1, then vertices 2-8 relative to it
        Arb8 a;
        a.vertices[0] = vec(v, 0);
        for (int i = 1; i < 8; ++i) a.vertices[i] = a.vertices[0] + vec(v, 3 * i);
        s.shape = a;
        break;
      }
      case 24: {  // HALFSPACE: N, d
        HalfSpace h{vec(v, 0), v[3]};
        normalise_plane(st_, line.number, h.normal, h.distance, "half-space " + quote(s.name));
        s.shape = h;
        break;
      }
      default:
        fail(st_.path, line.number, "unsupported solid type " + std::to_string(type) + " (" + quote(s.name) + ")");
    }
    add_solid(st_, std::move(s));
  }

  void colour(const Line& line) {
    expect_tokens(line, 7, 7, "colour table (m)");
    ColourRange c;
    c.low = integer(st_, line.number, tok_[2], "colour table low region id", -2147483647, 2147483647);
    c.high = integer(st_, line.number, tok_[3], "colour table high region id", -2147483647, 2147483647);
    for (int i = 0; i < 3; ++i)
      c.rgb[i] = static_cast<unsigned char>(integer(st_, line.number, tok_[4 + i], "colour table rgb", 0, 255));
    st_.db.colour_table.push_back(c);
  }

  void combination(const Line& line);
  std::unique_ptr<Tree> member(const Line& line, BoolOp& op);
  void pipe(const Line& line);
  void arbn(const Line& line);

  std::unique_ptr<Tree> make_op(int line, BoolOp op, std::unique_ptr<Tree> l, std::unique_ptr<Tree> r) {
    std::unique_ptr<Tree> t = new_tree_node(st_, line);
    t->op = op;
    t->left = std::move(l);
    t->right = std::move(r);
    return t;
  }

  LineReader in_;
  ParseState& st_;
  std::vector<std::string_view> tok_;
  std::size_t fields_ = 0;  // of the line last split (tok_ holds at most kMaxFields)
};

std::unique_ptr<Tree> V4Parser::member(const Line& line, BoolOp& op) {
  expect_tokens(line, 19, 20, "member (M)");
  if (tok_[1] == "u") op = BoolOp::union_op;
  else if (tok_[1] == "-") op = BoolOp::subtract;
  else if (tok_[1] == "+") op = BoolOp::intersect;
  else fail(st_.path, line.number, "member operator " + quote(tok_[1]) + " is not u, - or +");
  double m[16];
  for (int i = 0; i < 16; ++i) m[i] = number(st_, line.number, tok_[3 + i], "member matrix");
  std::unique_ptr<Tree> leaf = new_tree_node(st_, line.number);
  leaf->name = std::string(tok_[2]);
  leaf->matrix = placement_matrix(st_, line.number, m);
  return leaf;
}

// GIFT precedence, as BRL-CAD reads v4 member lists: each `u` member starts a group
// (and so does the first member, whatever its operator); within a group `-` and `+`
// apply left to right; the groups are unioned. The union is built balanced rather than
// as one long chain: the same set, but a 100,000-member group stays 17 levels deep.
struct GroupedTree {
  std::vector<std::unique_ptr<Tree>> groups;
  std::vector<std::size_t> depths;

  template <class MakeOp>
  std::unique_ptr<Tree> build(MakeOp&& make_op) {
    while (groups.size() > 1) {
      std::vector<std::unique_ptr<Tree>> next;
      std::vector<std::size_t> next_depths;
      for (std::size_t i = 0; i + 1 < groups.size(); i += 2) {
        next.push_back(make_op(std::move(groups[i]), std::move(groups[i + 1])));
        next_depths.push_back(1 + std::max(depths[i], depths[i + 1]));
      }
      if (groups.size() % 2 == 1) {
        next.push_back(std::move(groups.back()));
        next_depths.push_back(depths.back());
      }
      groups = std::move(next);
      depths = std::move(next_depths);
    }
    return groups.empty() ? nullptr : std::move(groups.front());
  }
  std::size_t depth() const { return depths.empty() ? 0 : depths.front(); }
};

void V4Parser::combination(const Line& line) {
  expect_tokens(line, 13, 16, "combination (C)");
  Combination c;
  c.line = line.number;
  c.name = std::string(tok_[2]);
  const std::string_view flag = tok_[1];
  if (flag == "Y" || flag == "R" || flag == "P" || flag == "V") c.region = true;  // P, V: FASTGEN regions
  else if (flag != "N") fail(st_.path, line.number, "combination flag " + quote(flag) + " is not Y or N");
  constexpr long long kIntMax = 2147483647;
  c.region_id = integer(st_, line.number, tok_[3], "region id", -kIntMax, kIntMax);
  c.aircode = integer(st_, line.number, tok_[4], "aircode", -kIntMax, kIntMax);
  c.material_id = integer(st_, line.number, tok_[7], "material id", -kIntMax, kIntMax);
  c.los = integer(st_, line.number, tok_[8], "los", -kIntMax, kIntMax);
  const int override_rgb = integer(st_, line.number, tok_[9], "colour override flag", -kIntMax, kIntMax);
  std::array<unsigned char, 3> rgb{};
  for (int i = 0; i < 3; ++i)
    rgb[i] = static_cast<unsigned char>(integer(st_, line.number, tok_[10 + i], "combination rgb", 0, 255));
  if (override_rgb != 0) c.rgb = rgb;
  // The flags say whether a shader name line and a shader argument line follow (g2asc
  // writes them only then, whatever they hold).
  const bool has_shader = tok_.size() > 13 && integer(st_, line.number, tok_[13], "shader flag", 0, 1) == 1;
  const bool has_args = tok_.size() > 14 && integer(st_, line.number, tok_[14], "shader argument flag", 0, 1) == 1;
  if (tok_.size() > 15) integer(st_, line.number, tok_[15], "inherit flag", 0, 1);
  Line extra;
  if (has_shader) {
    if (!in_.next(extra)) fail(st_.path, line.number, "combination " + quote(c.name) + " lacks its shader line");
    c.shader = std::string(trimmed(extra.text, " \t"));
  }
  if (has_args && !in_.next(extra))
    fail(st_.path, line.number, "combination " + quote(c.name) + " lacks its shader argument line");

  GroupedTree tree;
  std::vector<int> member_lines;
  std::size_t group_depth = 0;
  while (in_.peek(extra)) {
    fields_ = split(extra.text, tok_);
    if (tok_.empty()) {
      in_.consume();
      continue;
    }
    if (tok_[0].size() != 1) {
      // Not a record (records are one letter): a shader line the flags did not announce.
      if (c.shader.empty()) c.shader = std::string(tok_[0]);
      in_.consume();
      continue;
    }
    if (tok_[0] != "M") break;
    in_.consume();
    BoolOp op = BoolOp::union_op;
    std::unique_ptr<Tree> leaf = member(extra, op);
    member_lines.push_back(extra.number);
    if (tree.groups.empty() || op == BoolOp::union_op) {
      tree.groups.push_back(std::move(leaf));
      tree.depths.push_back(1);
      group_depth = 1;
      continue;
    }
    if (++group_depth > kMaxTreeDepth)
      fail(st_.path, extra.number,
           "combination " + quote(c.name) + " has more than " + std::to_string(kMaxTreeDepth) +
               " members joined by - or + in a row (its tree would be deeper than the limit)");
    tree.groups.back() = make_op(extra.number, op, std::move(tree.groups.back()), std::move(leaf));
    tree.depths.back() = group_depth;
  }
  c.tree = tree.build([&](std::unique_ptr<Tree> l, std::unique_ptr<Tree> r) {
    return make_op(line.number, BoolOp::union_op, std::move(l), std::move(r));
  });
  if (tree.depth() > kMaxTreeDepth)
    fail(st_.path, line.number,
         "combination " + quote(c.name) + " has a tree deeper than " + std::to_string(kMaxTreeDepth) + " levels");
  std::string name = c.name;
  add_combination(st_, std::move(c));
  if (!member_lines.empty()) st_.member_lines.emplace(std::move(name), std::move(member_lines));
}

void V4Parser::pipe(const Line& line) {
  expect_tokens(line, 2, 2, "pipe (w)");
  Solid s;
  s.name = std::string(tok_[1]);
  s.line = line.number;
  Pipe p;
  Line point;
  while (true) {
    if (!in_.next(point)) fail(st_.path, line.number, "pipe " + quote(s.name) + " has no END_PIPE line");
    fields_ = split(point.text, tok_);
    if (tok_.empty()) continue;
    if (tok_[0] == "END_PIPE") break;
    if (fields_ != 6)
      fail(st_.path, point.number, "pipe point has " + count_text(fields_) + " values, expected 6 (id od bend x y z)");
    double v[6];
    for (int i = 0; i < 6; ++i) v[i] = number(st_, point.number, tok_[i], "pipe point");
    PipePoint pp;
    pp.inner_diameter = v[0];
    pp.outer_diameter = v[1];
    pp.bend_radius = v[2];
    pp.position = {v[3], v[4], v[5]};
    p.points.push_back(pp);
  }
  s.shape = std::move(p);
  add_solid(st_, std::move(s));
}

void V4Parser::arbn(const Line& line) {
  expect_tokens(line, 3, 3, "arbn (n)");
  Solid s;
  s.name = std::string(tok_[1]);
  s.line = line.number;
  // No reserve: the count is checked against the lines that are actually there.
  const int count = integer(st_, line.number, tok_[2], "arbn plane count", 0, 2147483647);
  Arbn a;
  Line plane;
  for (int i = 0; i < count; ++i) {
    if (!in_.next(plane))
      fail(st_.path, line.number,
           "arbn " + quote(s.name) + " announces " + std::to_string(count) + " planes, the file ends after " +
               std::to_string(i));
    fields_ = split(plane.text, tok_);
    if (fields_ != 5 || tok_[0] != "n") fail(st_.path, plane.number, "arbn plane line is not 'n <a> <b> <c> <d>'");
    Eigen::Vector3d n;
    for (int k = 0; k < 3; ++k) n[k] = number(st_, plane.number, tok_[1 + k], "arbn plane");
    double d = number(st_, plane.number, tok_[4], "arbn plane");
    normalise_plane(st_, plane.number, n, d, "arbn " + quote(s.name));
    a.planes.emplace_back(n.x(), n.y(), n.z(), d);
  }
  s.shape = std::move(a);
  add_solid(st_, std::move(s));
}

}  // namespace

void parse_v4(std::string_view text, ParseState& st) { V4Parser(text, st).run(); }

}  // namespace mv::brlcad::detail
