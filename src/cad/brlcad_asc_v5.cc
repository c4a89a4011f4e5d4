// cad/brlcad_asc_v5.cc: the v5 Tcl format of g2asc (cad/brlcad_db.h), a Tcl script
// of these commands (what asc2g's safe interpreter runs):
//   title {text}                 units mm|cm|in|...   (lengths are mm regardless)
//   put {name} <kind> <key> <value> ...   kinds arb8 (V1..V8), tgc and rec (V H A B C D),
//       ell and sph (V A B C), tor (V H r_a r_h), half (N d), pipe (V0 O0 I0 R0 V1 ...),
//       arbn (N n, P0 {a b c d} ...), comb (region yes|no, tree {...}, and the older
//       id / los / GIFTmater / rgb / shader keys)
//   attr set {name} {key} {value} ...     region attributes; _GLOBAL is the database's own
//   color <low> <high> <r> <g> <b>        the region-id colour table
// Words follow Tcl's rules: {braced} (nesting, no substitution), "quoted", or bare (with
// backslash escapes); commands end at a newline or ';' outside braces; '#' starts a
// comment where a command would start. Trees are nested Tcl lists ({u A B}, {- A B},
// {n A B} or {+ A B} for intersect, {l name} or {l name {16 numbers}}), parsed in one
// pass with an explicit stack so that any nesting depth is refused rather than recursed.
#include <algorithm>
#include <array>
#include <cctype>
#include <deque>
#include <initializer_list>
#include <memory>
#include <optional>
#include <utility>
#include <variant>
#include <vector>

#include "cad/brlcad_asc_internal.h"

namespace mv::brlcad::detail {
namespace {

bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f'; }

// Skips white space between list elements (a backslash-newline counts as white space).
void skip_space(std::string_view t, std::size_t& i) {
  while (i < t.size()) {
    if (is_space(t[i])) ++i;
    else if (t[i] == '\\' && i + 1 < t.size() && t[i + 1] == '\n') i += 2;
    else return;
  }
}

std::string shown(std::string_view s) { return quote(s); }

// Backslash substitution, as Tcl does it for bare and quoted words (the common escapes;
// anything else stands for the character itself).
char unescape(char c) {
  switch (c) {
    case 'n': return '\n';
    case 't': return '\t';
    case 'r': return '\r';
    case 'a': return '\a';
    case 'b': return '\b';
    case 'f': return '\f';
    case 'v': return '\v';
    default: return c;
  }
}

struct Word {
  std::string_view text;
  bool braced = false;
};

// Reads words from text[i...] by Tcl's rules. Decoded words (with escapes) live in
// `arena`, whose strings never move.
class WordReader {
 public:
  WordReader(std::string_view text, ParseState& st, std::deque<std::string>& arena, int& line)
      : t_(text), st_(st), arena_(arena), line_(line) {}

  // A braced word starting at t_[i] == '{'; returns its content, i past the '}'.
  std::string_view braced(std::size_t& i) {
    const int start_line = line_;
    const std::size_t begin = ++i;
    std::size_t depth = 1;
    for (; i < t_.size(); ++i) {
      const char c = t_[i];
      if (c == '\n') ++line_;
      if (c == '\\' && i + 1 < t_.size()) {
        if (t_[++i] == '\n') ++line_;
      } else if (c == '{') {
        ++depth;
      } else if (c == '}' && --depth == 0) {
        return t_.substr(begin, i++ - begin);
      }
    }
    fail(st_.path, start_line, "unbalanced braces: a '{' is never closed");
  }

  // A quoted word starting at t_[i] == '"'.
  std::string_view quoted(std::size_t& i) {
    const int start_line = line_;
    std::string out;
    for (++i; i < t_.size(); ++i) {
      const char c = t_[i];
      if (c == '\n') ++line_;
      if (c == '"') {
        ++i;
        return arena_.emplace_back(std::move(out));
      }
      if (c == '\\' && i + 1 < t_.size()) {
        if (t_[++i] == '\n') ++line_;
        out += unescape(t_[i]);
      } else {
        out += c;
      }
    }
    fail(st_.path, start_line, "unbalanced quotes: a '\"' is never closed");
  }

  // A bare word: up to white space, or any character in `stops`.
  std::string_view bare(std::size_t& i, std::string_view stops) {
    const std::size_t begin = i;
    bool escaped = false;
    while (i < t_.size() && !is_space(t_[i]) && stops.find(t_[i]) == std::string_view::npos) {
      if (t_[i] == '\\' && i + 1 < t_.size()) {
        if (t_[i + 1] == '\n') break;  // backslash-newline separates words
        escaped = true;
        ++i;
      }
      ++i;
    }
    const std::string_view raw = t_.substr(begin, i - begin);
    if (!escaped) return raw;
    std::string out;
    for (std::size_t k = 0; k < raw.size(); ++k)
      out += raw[k] == '\\' && k + 1 < raw.size() ? unescape(raw[++k]) : raw[k];  // a final '\' is itself
    return arena_.emplace_back(std::move(out));
  }

 private:
  std::string_view t_;
  ParseState& st_;
  std::deque<std::string>& arena_;
  int& line_;
};

// The elements of a Tcl list (one level: braced elements come back unparsed), at most
// `max_elements` of them: past that, returns false with max_elements + 1 in `out`
// (so that a value of a million numbers where three are wanted costs no memory).
bool split_list(ParseState& st, int line, std::string_view list, std::deque<std::string>& arena,
                std::vector<std::string_view>& out, std::size_t max_elements) {
  out.clear();
  int ignored_line = line;
  WordReader reader(list, st, arena, ignored_line);
  std::size_t i = 0;
  while (true) {
    skip_space(list, i);
    if (i >= list.size()) return true;
    if (out.size() > max_elements) return false;
    if (list[i] == '{' || list[i] == '"') {
      out.push_back(list[i] == '{' ? reader.braced(i) : reader.quoted(i));
      if (i < list.size() && !is_space(list[i]))
        fail(st.path, line, "list element in braces or quotes is followed by " + shown(list.substr(i, 1)));
    } else {
      out.push_back(reader.bare(i, ""));
    }
  }
}

// Words in one command: a pipe of 500,000 points. More is refused rather than stored
// (a command of a hundred million one-letter words would take gigabytes).
constexpr std::size_t kMaxWords = 4000000;

class V5Parser {
 public:
  V5Parser(std::string_view text, ParseState& st) : t_(text), st_(st), reader_(text, st, arena_, line_) {}

  void run() {
    while (next_command()) {
      const std::string_view cmd = words_[0].text;
      if (cmd == "put") put();
      else if (cmd == "attr") attr();
      else if (cmd == "title") title();
      else if (cmd == "units") units();
      else if (cmd == "color") color();
      else fail(st_.path, cmd_line_, "unknown command " + shown(cmd));
      arena_.clear();
    }
  }

 private:
  // The next command's words into words_ (false at the end of the text).
  bool next_command() {
    words_.clear();
    while (pos_ < t_.size()) {
      const char c = t_[pos_];
      if (c == '\n') ++line_;
      if (c == '\n' || c == ';' || is_space(c)) {
        ++pos_;
      } else if (c == '\\' && pos_ + 1 < t_.size() && t_[pos_ + 1] == '\n') {
        pos_ += 2;
        ++line_;
      } else if (c == '#') {
        skip_comment();
      } else {
        break;
      }
    }
    if (pos_ >= t_.size()) return false;
    cmd_line_ = line_;
    while (pos_ < t_.size()) {
      const char c = t_[pos_];
      if (c == '\n' || c == ';') break;
      if (is_space(c)) {
        ++pos_;
        continue;
      }
      if (c == '\\' && pos_ + 1 < t_.size() && t_[pos_ + 1] == '\n') {
        pos_ += 2;
        ++line_;
        continue;
      }
      if (c == '}') fail(st_.path, line_, "unbalanced braces: a '}' without its '{'");
      if (words_.size() == kMaxWords)
        fail(st_.path, cmd_line_, "command has more than " + std::to_string(kMaxWords) + " words");
      if (c == '{' || c == '"') {
        words_.push_back({c == '{' ? reader_.braced(pos_) : reader_.quoted(pos_), c == '{'});
        if (pos_ < t_.size() && !is_space(t_[pos_]) && t_[pos_] != ';')
          fail(st_.path, line_, std::string("extra characters after close-") + (c == '{' ? "brace" : "quote"));
        continue;
      }
      words_.push_back({reader_.bare(pos_, ";"), false});  // c is none of its stops: >= 1 character
    }
    return true;
  }

  void skip_comment() {
    while (pos_ < t_.size() && t_[pos_] != '\n') {
      if (t_[pos_] == '\\' && pos_ + 1 < t_.size()) {
        if (t_[pos_ + 1] == '\n') ++line_;
        ++pos_;
      }
      ++pos_;
    }
  }

  void expect_words(std::size_t lo, std::size_t hi, const char* usage) {
    if (words_.size() >= lo && words_.size() <= hi) return;
    fail(st_.path, cmd_line_,
         std::string("expected '") + usage + "', found " + std::to_string(words_.size()) + " words");
  }

  void title() {
    std::string title;
    for (std::size_t i = 1; i < words_.size(); ++i) {
      if (i > 1) title += ' ';
      title.append(words_[i].text);
    }
    st_.db.title = std::move(title);
  }
  void units() { expect_words(2, 2, "units <unit>"); }
  void color() {
    expect_words(6, 6, "color <low> <high> <r> <g> <b>");
    add_colour(words_[1].text, words_[2].text, words_[3].text, words_[4].text, words_[5].text);
  }
  void add_colour(std::string_view low, std::string_view high, std::string_view r, std::string_view g,
                  std::string_view b) {
    constexpr long long kIntMax = 2147483647;
    ColourRange c;
    c.low = integer(st_, cmd_line_, low, "colour table low region id", -kIntMax, kIntMax);
    c.high = integer(st_, cmd_line_, high, "colour table high region id", -kIntMax, kIntMax);
    const std::string_view rgb[3] = {r, g, b};
    for (int i = 0; i < 3; ++i)
      c.rgb[i] = static_cast<unsigned char>(integer(st_, cmd_line_, rgb[i], "colour table rgb", 0, 255));
    st_.db.colour_table.push_back(c);
  }

  void put();
  void attr();
  void global_attr(std::string_view key, std::string_view value);
  void comb_attr(Combination& c, std::string_view key, std::string_view value);
  void put_comb(Solid& s);
  void put_pipe(Solid& s);
  void put_arbn(Solid& s);
  std::unique_ptr<Tree> tree(std::string_view text, const std::string& comb);
  [[noreturn]] void tree_error(const std::string& comb, const std::string& what) {
    fail(st_.path, cmd_line_, "comb " + quote(comb) + ": tree " + what);
  }

  // Values: a list of exactly n numbers, one number, a boolean, a colour.
  void numbers(std::string_view value, std::size_t n, double* out, std::string_view what) {
    const std::size_t counted = std::max<std::size_t>(n, 64);  // exact counts in messages up to here
    if (!split_list(st_, cmd_line_, value, arena_, list_, counted))
      fail(st_.path, cmd_line_,
           std::string(what) + " has more than " + std::to_string(counted) + " values, expected " + std::to_string(n));
    if (list_.size() != n)
      fail(st_.path, cmd_line_,
           std::string(what) + " has " + std::to_string(list_.size()) + " values, expected " + std::to_string(n));
    for (std::size_t i = 0; i < n; ++i) out[i] = number(st_, cmd_line_, list_[i], what);
  }
  Eigen::Vector3d vector3(std::string_view value, std::string_view what) {
    double v[3];
    numbers(value, 3, v, what);
    return {v[0], v[1], v[2]};
  }
  double scalar(std::string_view value, std::string_view what) {
    double v = 0;
    numbers(value, 1, &v, what);
    return v;
  }
  int int_value(std::string_view value, std::string_view what) {
    split_list(st_, cmd_line_, value, arena_, list_, 1);
    if (list_.empty()) return 0;  // BRL-CAD reads an empty value as 0
    if (list_.size() != 1) fail(st_.path, cmd_line_, std::string(what) + " " + shown(value) + " is not one integer");
    return integer(st_, cmd_line_, list_[0], what, -2147483647, 2147483647);
  }
  bool bool_value(std::string_view value, std::string_view what);
  std::optional<std::array<unsigned char, 3>> colour_value(std::string_view value);
  std::string first_word(std::string_view value) {
    split_list(st_, cmd_line_, value, arena_, list_, 1);
    return list_.empty() ? std::string() : std::string(list_[0]);
  }

  std::string_view t_;
  ParseState& st_;
  std::deque<std::string> arena_;
  int line_ = 1, cmd_line_ = 1;
  std::size_t pos_ = 0;
  WordReader reader_;
  std::vector<Word> words_;
  std::vector<std::string_view> list_;
};

bool V5Parser::bool_value(std::string_view value, std::string_view what) {
  // As BRL-CAD's bu_str_true: "R" (a region attribute), yes, true, on, a non-zero
  // number; no, false, off, 0 and the empty string are false.
  std::string v;
  for (char c : value)
    if (!is_space(c)) v += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (v.empty() || v == "0" || v == "n" || v == "no" || v == "false" || v == "f" || v == "off") return false;
  if (v == "1" || v == "r" || v == "y" || v == "yes" || v == "true" || v == "t" || v == "on") return true;
  if (const std::optional<double> d = to_double(v)) return *d != 0.0;
  fail(st_.path, cmd_line_, std::string(what) + " " + shown(value) + " is neither yes nor no");
}

std::optional<std::array<unsigned char, 3>> V5Parser::colour_value(std::string_view value) {
  // "r/g/b" (attributes) or "r g b" (put's rgb key): three integers, one separator
  // between them, as BRL-CAD's sscanf("%i%*c%i%*c%i"); a negative one means "no colour"
  // and values above 255 are clamped, as BRL-CAD does.
  std::string v;
  for (char c : value)
    if (c != '{' && c != '}') v += c;
  const std::size_t b = v.find_first_not_of(" \t\r\n"), e = v.find_last_not_of(" \t\r\n");
  const std::string_view s = b == std::string::npos ? std::string_view() : std::string_view(v).substr(b, e - b + 1);
  if (s.empty() || s == "invalid" || s == "(null)" || s == "del") return std::nullopt;
  long long rgb[3];
  std::size_t i = 0;
  for (int k = 0; k < 3; ++k) {
    if (k > 0 && i++ >= s.size()) fail(st_.path, cmd_line_, "colour " + shown(value) + " is not r/g/b");
    std::size_t end = i;
    if (end < s.size() && (s[end] == '-' || s[end] == '+')) ++end;
    while (end < s.size() && std::isdigit(static_cast<unsigned char>(s[end]))) ++end;
    const std::optional<long long> n = to_integer(s.substr(i, end - i));
    if (!n || end - i > 6) fail(st_.path, cmd_line_, "colour " + shown(value) + " is not r/g/b");
    rgb[k] = *n;
    i = end;
  }
  if (i != s.size()) fail(st_.path, cmd_line_, "colour " + shown(value) + " is not r/g/b");
  if (rgb[0] < 0 || rgb[1] < 0 || rgb[2] < 0) return std::nullopt;
  std::array<unsigned char, 3> out{};
  for (int k = 0; k < 3; ++k) out[k] = static_cast<unsigned char>(std::min<long long>(rgb[k], 255));
  return out;
}

// ------------------------------------------------------------------ put

void V5Parser::put() {
  if (words_.size() < 3) expect_words(3, 3, "put <name> <kind> <key> <value> ...");
  if ((words_.size() - 3) % 2 != 0) fail(st_.path, cmd_line_, "put: a key without its value (odd number of words)");
  Solid s;
  s.name = std::string(words_[1].text);
  s.line = cmd_line_;
  if (s.name.empty()) fail(st_.path, cmd_line_, "put: empty object name");
  std::string kind;
  for (char c : words_[2].text) kind += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (kind == "comb") return put_comb(s);
  if (kind == "pipe") return put_pipe(s);
  if (kind == "arbn") return put_arbn(s);

  // The kinds with a fixed set of keys, each given once.
  static constexpr const char* kArb8[] = {"V1", "V2", "V3", "V4", "V5", "V6", "V7", "V8"};
  static constexpr const char* kTgc[] = {"V", "H", "A", "B", "C", "D"};
  static constexpr const char* kEll[] = {"V", "A", "B", "C"};
  static constexpr const char* kTor[] = {"V", "H", "r_a", "r_h"};
  static constexpr const char* kHalf[] = {"N", "d"};
  std::vector<std::string_view> keys;
  if (kind == "arb8") keys.assign(std::begin(kArb8), std::end(kArb8));
  else if (kind == "tgc" || kind == "rec") keys.assign(std::begin(kTgc), std::end(kTgc));
  else if (kind == "ell" || kind == "sph") keys.assign(std::begin(kEll), std::end(kEll));
  else if (kind == "tor") keys.assign(std::begin(kTor), std::end(kTor));
  else if (kind == "half") keys.assign(std::begin(kHalf), std::end(kHalf));
  else fail(st_.path, cmd_line_, "unsupported primitive kind " + shown(kind) + " (" + quote(s.name) + ")");

  std::vector<std::string_view> values(keys.size());
  std::vector<bool> given(keys.size(), false);
  for (std::size_t w = 3; w < words_.size(); w += 2) {
    std::size_t k = 0;
    while (k < keys.size() && keys[k] != words_[w].text) ++k;
    if (k == keys.size()) fail(st_.path, cmd_line_, kind + " has no key " + shown(words_[w].text));
    if (given[k]) fail(st_.path, cmd_line_, kind + ": key " + shown(keys[k]) + " given twice");
    given[k] = true;
    values[k] = words_[w + 1].text;
  }
  for (std::size_t k = 0; k < keys.size(); ++k)
    if (!given[k]) fail(st_.path, cmd_line_, kind + " " + quote(s.name) + " lacks its key " + shown(keys[k]));

  const std::string what = kind + " " + quote(s.name);
  if (kind == "arb8") {
    Arb8 a;
    for (int i = 0; i < 8; ++i) a.vertices[i] = vector3(values[i], what);
    s.shape = a;
  } else if (kind == "tgc" || kind == "rec") {
    s.shape = Tgc{vector3(values[0], what), vector3(values[1], what), vector3(values[2], what),
                  vector3(values[3], what), vector3(values[4], what), vector3(values[5], what)};
  } else if (kind == "ell" || kind == "sph") {
    s.shape =
        Ell{vector3(values[0], what), vector3(values[1], what), vector3(values[2], what), vector3(values[3], what)};
  } else if (kind == "tor") {
    Tor t;
    t.v = vector3(values[0], what);
    t.h = vector3(values[1], what);
    t.r_a = scalar(values[2], what);
    t.r_h = scalar(values[3], what);
    const double len = t.h.stableNorm();
    if (!(len > 0.0)) fail(st_.path, cmd_line_, what + " has a zero normal H");
    t.h /= len;  // g2asc writes it unit already; a hand-written file may not
    s.shape = t;
  } else {
    HalfSpace h{vector3(values[0], what), scalar(values[1], what)};
    normalise_plane(st_, cmd_line_, h.normal, h.distance, what);
    s.shape = h;
  }
  add_solid(st_, std::move(s));
}

void V5Parser::put_pipe(Solid& s) {
  // Keys V<i> (point), O<i> (outer diameter), I<i> (inner diameter), R<i> (bend
  // radius) for points 0..n-1, every one of the four for every point.
  const std::size_t pairs = (words_.size() - 3) / 2;
  std::vector<PipePoint> points;
  std::vector<unsigned char> seen;
  const std::string what = "pipe " + quote(s.name);
  for (std::size_t w = 3; w < words_.size(); w += 2) {
    const std::string_view key = words_[w].text;
    const std::size_t field = key.empty() ? std::string_view::npos : std::string_view("VOIR").find(key[0]);
    const std::optional<long long> index =
        key.size() > 1 && std::isdigit(static_cast<unsigned char>(key[1])) ? to_integer(key.substr(1)) : std::nullopt;
    if (field == std::string_view::npos || !index)
      fail(st_.path, cmd_line_, what + ": key " + shown(key) + " is not V<n>, O<n>, I<n> or R<n>");
    if (*index >= static_cast<long long>(pairs))
      fail(st_.path, cmd_line_, what + ": point index in " + shown(key) + " is out of range");
    const std::size_t i = static_cast<std::size_t>(*index);
    if (i >= points.size()) {
      points.resize(i + 1);
      seen.resize(i + 1, 0);
    }
    if (seen[i] & (1u << field)) fail(st_.path, cmd_line_, what + ": key " + shown(key) + " given twice");
    seen[i] |= static_cast<unsigned char>(1u << field);
    const std::string_view value = words_[w + 1].text;
    switch (field) {
      case 0: points[i].position = vector3(value, what); break;
      case 1: points[i].outer_diameter = scalar(value, what); break;
      case 2: points[i].inner_diameter = scalar(value, what); break;
      default: points[i].bend_radius = scalar(value, what); break;
    }
  }
  for (std::size_t i = 0; i < points.size(); ++i)
    if (seen[i] != 0xF) fail(st_.path, cmd_line_, what + ": point " + std::to_string(i) + " lacks one of V, O, I, R");
  s.shape = Pipe{std::move(points)};
  add_solid(st_, std::move(s));
}

void V5Parser::put_arbn(Solid& s) {
  // As BRL-CAD's arbn adjust: N <count> sizes the list, P {all planes} replaces it,
  // P<i> {a b c d} sets one, P+ {a b c d} appends one.
  constexpr std::size_t kMaxPlanes = 1000000;  // 32 MB of planes; no convex solid needs more
  std::vector<Eigen::Vector4d> planes;
  const std::string what = "arbn " + quote(s.name);
  for (std::size_t w = 3; w < words_.size(); w += 2) {
    const std::string_view key = words_[w].text, value = words_[w + 1].text;
    if (key == "N") {
      const int n = int_value(value, "arbn N");
      if (n < 0 || static_cast<std::size_t>(n) > kMaxPlanes)
        fail(st_.path, cmd_line_,
             what + ": N " + std::to_string(n) + " is outside [0, " + std::to_string(kMaxPlanes) + "]");
      planes.resize(static_cast<std::size_t>(n), Eigen::Vector4d::Zero());
    } else if (key == "P") {
      // All the planes' numbers, braces ignored (BRL-CAD blanks them out).
      std::string flat(value);
      for (char& c : flat)
        if (c == '{' || c == '}') c = ' ';
      if (!split_list(st_, cmd_line_, flat, arena_, list_, 4 * kMaxPlanes))
        fail(st_.path, cmd_line_, what + ": P holds more than " + std::to_string(kMaxPlanes) + " planes");
      if (list_.size() % 4 != 0) fail(st_.path, cmd_line_, what + ": P holds a number of values not a multiple of 4");
      planes.assign(list_.size() / 4, Eigen::Vector4d::Zero());
      for (std::size_t i = 0; i < list_.size(); ++i) planes[i / 4][i % 4] = number(st_, cmd_line_, list_[i], what);
    } else if (key.size() > 1 && key[0] == 'P') {
      std::size_t i = planes.size();
      if (key != "P+") {
        const std::optional<long long> index = to_integer(key.substr(1));
        if (!index || key[1] == '+' || key[1] == '-')
          fail(st_.path, cmd_line_, what + ": key " + shown(key) + " is not N, P, P<n> or P+");
        if (*index < 0 || *index >= static_cast<long long>(planes.size()))
          fail(st_.path, cmd_line_, what + ": plane " + shown(key) + " is beyond N");
        i = static_cast<std::size_t>(*index);
      } else {
        if (planes.size() == kMaxPlanes)
          fail(st_.path, cmd_line_, what + ": more than " + std::to_string(kMaxPlanes) + " planes");
        planes.emplace_back(Eigen::Vector4d::Zero());
      }
      double v[4];
      numbers(value, 4, v, what);
      planes[i] = Eigen::Vector4d(v[0], v[1], v[2], v[3]);
    } else {
      fail(st_.path, cmd_line_, what + ": key " + shown(key) + " is not N, P, P<n> or P+");
    }
  }
  Arbn a;
  for (const Eigen::Vector4d& p : planes) {
    Eigen::Vector3d n = p.head<3>();
    double d = p[3];
    normalise_plane(st_, cmd_line_, n, d, what);
    a.planes.emplace_back(n.x(), n.y(), n.z(), d);
  }
  s.shape = std::move(a);
  add_solid(st_, std::move(s));
}

void V5Parser::put_comb(Solid& s) {
  Combination c;
  c.name = s.name;
  c.line = cmd_line_;
  bool tree_given = false;
  for (std::size_t w = 3; w < words_.size(); w += 2) {
    const std::string_view key = words_[w].text, value = words_[w + 1].text;
    if (key == "region") c.region = bool_value(value, "comb region");
    else if (key == "tree") {
      if (tree_given) fail(st_.path, cmd_line_, "comb " + quote(c.name) + ": key 'tree' given twice");
      tree_given = true;
      c.tree = tree(value, c.name);
    } else if (key == "id") c.region_id = int_value(value, "comb id");
    else if (key == "los") c.los = int_value(value, "comb los");
    else if (key == "GIFTmater") c.material_id = int_value(value, "comb GIFTmater");
    else if (key == "air") c.aircode = int_value(value, "comb air");
    else if (key == "rgb") c.rgb = colour_value(value);
    else if (key == "shader") c.shader = first_word(value);
    else if (key == "material" || key == "inherit") continue;  // no geometry, no colour
    else fail(st_.path, cmd_line_, "comb has no key " + shown(key));
  }
  add_combination(st_, std::move(c));
}

// ------------------------------------------------------------------ trees

// A node being read: its list elements so far, words or finished subtrees.
struct TreeFrame {
  std::vector<std::variant<std::string_view, std::unique_ptr<Tree>>> elements;
  bool is_leaf() const {
    return !elements.empty() && std::holds_alternative<std::string_view>(elements[0]) &&
           std::get<std::string_view>(elements[0]) == "l";
  }
};

std::unique_ptr<Tree> V5Parser::tree(std::string_view text, const std::string& comb) {
  const auto bad = [&](const std::string& what) { tree_error(comb, what); };
  // Turns a node's elements into its Tree.
  const auto finish = [&](TreeFrame& f) -> std::unique_ptr<Tree> {
    if (f.elements.empty()) bad("has an empty node {}");
    if (!std::holds_alternative<std::string_view>(f.elements[0])) bad("node starts with a list, not an operator");
    const std::string_view op = std::get<std::string_view>(f.elements[0]);
    std::unique_ptr<Tree> node = new_tree_node(st_, cmd_line_);
    if (op == "l") {
      if (f.elements.size() < 2 || f.elements.size() > 3) bad("leaf is not {l name} or {l name {matrix}}");
      for (std::size_t i = 1; i < f.elements.size(); ++i)
        if (!std::holds_alternative<std::string_view>(f.elements[i])) bad("leaf holds a subtree");
      node->name = std::string(std::get<std::string_view>(f.elements[1]));
      if (f.elements.size() == 3) {
        double m[16];
        numbers(std::get<std::string_view>(f.elements[2]), 16, m, "tree leaf matrix");
        node->matrix = placement_matrix(st_, cmd_line_, m);
      }
      return node;
    }
    if (op == "u") node->op = BoolOp::union_op;
    else if (op == "-") node->op = BoolOp::subtract;
    else if (op == "n" || op == "+") node->op = BoolOp::intersect;
    else if (op == "^" || op == "!") bad("operator " + shown(op) + " (xor, not) is not supported");
    else bad("operator " + shown(op) + " is not u, -, n, + or l");
    if (f.elements.size() != 3) bad("operation " + shown(op) + " does not have two operands");
    for (int i = 1; i <= 2; ++i) {
      auto* sub = std::get_if<std::unique_ptr<Tree>>(&f.elements[i]);
      if (!sub) bad("operand of " + shown(op) + " is a word, not a {subtree}");
      (i == 1 ? node->left : node->right) = std::move(*sub);
    }
    return node;
  };

  int line = cmd_line_;
  WordReader reader(text, st_, arena_, line);
  std::vector<TreeFrame> stack(1);  // stack[0]: the value itself, the root's elements
  std::size_t i = 0;
  while (true) {
    skip_space(text, i);
    if (i >= text.size()) break;
    // No node has more than three elements ({op A B}, {l name matrix}): refused at the
    // fourth, so that a node of a million words costs no memory.
    if (text[i] != '}' && stack.back().elements.size() == 3) bad("node has more than three elements");
    const char c = text[i];
    if (c == '{' && stack.back().is_leaf()) {
      stack.back().elements.emplace_back(reader.braced(i));  // a braced name or matrix
    } else if (c == '{') {
      if (stack.size() >= kMaxTreeDepth) bad("is nested more than " + std::to_string(kMaxTreeDepth) + " levels deep");
      stack.emplace_back();
      ++i;
      continue;  // no separator needed after an opening brace
    } else if (c == '}') {
      if (stack.size() == 1) bad("has unbalanced braces: a '}' without its '{'");
      std::unique_ptr<Tree> node = finish(stack.back());
      stack.pop_back();
      stack.back().elements.emplace_back(std::move(node));
      ++i;
    } else if (c == '"') {
      stack.back().elements.emplace_back(reader.quoted(i));
    } else {
      stack.back().elements.emplace_back(reader.bare(i, "{}"));
      continue;  // a bare word may end at a brace
    }
    if (i < text.size() && !is_space(text[i]) && text[i] != '}')
      bad("has a list element followed by " + shown(text.substr(i, 1)));
  }
  if (stack.size() != 1) bad("has unbalanced braces: a '{' is never closed");
  if (stack[0].elements.empty()) return nullptr;  // an empty combination
  return finish(stack[0]);
}

// ------------------------------------------------------------------ attr

void V5Parser::attr() {
  if (words_.size() < 3 || words_[1].text != "set")
    fail(st_.path, cmd_line_, "attr: only 'attr set <name> <key> <value> ...' is supported");
  if ((words_.size() - 3) % 2 != 0)
    fail(st_.path, cmd_line_, "attr set: a key without its value (odd number of words)");
  const std::string name(words_[2].text);
  Combination* comb = nullptr;
  if (name != "_GLOBAL") {
    if (const auto it = st_.db.combinations.find(name); it != st_.db.combinations.end()) comb = &it->second;
    else if (!st_.db.solids.count(name))
      fail(st_.path, cmd_line_, "attr set on " + shown(name) + ", which is not defined before it");
  }
  for (std::size_t w = 3; w < words_.size(); w += 2) {
    if (name == "_GLOBAL") global_attr(words_[w].text, words_[w + 1].text);
    else if (comb) comb_attr(*comb, words_[w].text, words_[w + 1].text);
    // A solid's attributes carry nothing this reader keeps.
  }
}

void V5Parser::global_attr(std::string_view key, std::string_view value) {
  if (key == "title") st_.db.title = std::string(value);
  if (key != "regionid_colortable") return;
  // Older g2asc wrote the colour table here ("{low high r g b} ..."), newer as `color`.
  std::vector<std::string_view> entries;
  // Region ids are 16-bit in BRL-CAD: a table of more entries than that is not one.
  constexpr std::size_t kMaxEntries = 65536;
  if (!split_list(st_, cmd_line_, value, arena_, entries, kMaxEntries))
    fail(st_.path, cmd_line_, "regionid_colortable has more than " + std::to_string(kMaxEntries) + " entries");
  for (std::string_view e : entries) {
    split_list(st_, cmd_line_, e, arena_, list_, 5);
    if (list_.size() != 5)
      fail(st_.path, cmd_line_, "regionid_colortable entry " + shown(e) + " is not {low high r g b}");
    const std::vector<std::string_view> v = list_;
    add_colour(v[0], v[1], v[2], v[3], v[4]);
  }
}

void V5Parser::comb_attr(Combination& c, std::string_view key, std::string_view value) {
  // BRL-CAD's standard attribute names and their synonyms (db5_standardize_attribute).
  const auto is = [&](std::initializer_list<std::string_view> names) {
    for (std::string_view n : names)
      if (key == n) return true;
    return false;
  };
  if (is({"region", "REGION"})) c.region = bool_value(value, "region attribute");
  else if (is({"region_id", "REGION_ID", "id", "ID"})) c.region_id = int_value(value, "region_id");
  else if (is({"material_id", "MATERIAL_ID", "GIFTmater", "GIFT_MATERIAL", "mat"}))
    c.material_id = int_value(value, "material_id");
  else if (is({"los", "LOS"})) c.los = int_value(value, "los");
  else if (is({"aircode", "AIRCODE", "air"})) c.aircode = int_value(value, "aircode");
  else if (is({"color", "COLOR", "rgb", "RGB"})) c.rgb = colour_value(value);
  else if (is({"shader", "oshader", "SHADER"})) c.shader = first_word(value);
  // Other attributes (inherit, user data) carry no geometry and no colour.
}

}  // namespace

void parse_v5(std::string_view text, ParseState& st) { V5Parser(text, st).run(); }

}  // namespace mv::brlcad::detail
