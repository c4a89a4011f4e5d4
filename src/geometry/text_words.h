// geometry/text_words.h
// Small helpers the text readers share (PLY, PCD, KITTI, MS2, BRL-CAD).
#pragma once

#include <string_view>
#include <vector>

namespace mv {

// The words of a line: runs of characters other than space, tab and carriage return.
inline std::vector<std::string_view> words_of(std::string_view line) {
  std::vector<std::string_view> out;
  std::size_t at = 0;
  while (at < line.size()) {
    while (at < line.size() && (line[at] == ' ' || line[at] == '\t' || line[at] == '\r')) ++at;
    const std::size_t start = at;
    while (at < line.size() && line[at] != ' ' && line[at] != '\t' && line[at] != '\r') ++at;
    if (at > start) out.push_back(line.substr(start, at - start));
  }
  return out;
}

// `s` without the leading and trailing characters in `blanks` (by default the C
// locale's white space, as std::isspace).
inline std::string_view trimmed(std::string_view s, std::string_view blanks = " \t\n\v\f\r") {
  const std::size_t b = s.find_first_not_of(blanks);
  if (b == std::string_view::npos) return {};
  return s.substr(b, s.find_last_not_of(blanks) - b + 1);
}

// std::visit over lambdas: std::visit(Overloaded{[](const A&) {...}, [](const B&) {...}}, v).
template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

}  // namespace mv
