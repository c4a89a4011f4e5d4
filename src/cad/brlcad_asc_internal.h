// cad/brlcad_asc_internal.h
// What the two .asc parsers (brlcad_asc_v4.cc, brlcad_asc_v5.cc) share with the
// checks brlcad_asc.cc makes once the whole file is read. Not part of the interface.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <vector>

#include "cad/brlcad_db.h"

namespace mv::brlcad::detail {

struct ParseState {
  const std::string& path;
  Database db;
  // v4 only: the line of each member record of a combination, in member order (which
  // is the order of its tree's leaves), so that a missing member is reported on the
  // line that names it; v5 reports the combination's line.
  std::unordered_map<std::string, std::vector<int>> member_lines;
  std::size_t tree_nodes = 0;  // over the whole file, against kMaxTreeNodes
};

[[noreturn]] void fail(const std::string& path, int line, const std::string& what);
// 'token' for a message, cut to 40 characters (a hostile name is not echoed whole).
std::string quote(std::string_view token);

// A decimal number as BRL-CAD writes it ("4.58e+03", "-0", "+1"); nullopt for anything
// else, including trailing characters. Infinities and NaN parse (from_chars accepts
// them) so that the caller can say "not finite" rather than "not a number".
std::optional<double> to_double(std::string_view token);
std::optional<long long> to_integer(std::string_view token);

// to_double, throwing InputError(path, "line N", "<what>: ...") when the token is not
// a finite number.
double number(ParseState& st, int line, std::string_view token, std::string_view what);
int integer(ParseState& st, int line, std::string_view token, std::string_view what, long long lo, long long hi);

// BRL-CAD's 4x4 (row-major, translation in 3, 7, 11) with its homogeneous scale in
// element 15 divided out; throws for a zero (or non-finite) element 15.
Eigen::Matrix4d placement_matrix(ParseState& st, int line, const double (&values)[16]);

// Unit normal and distance of the plane n . x = d, both scaled by 1/|n| so the
// half-space n . x <= d is unchanged; throws for a zero normal.
void normalise_plane(ParseState& st, int line, Eigen::Vector3d& n, double& d, std::string_view what);

// A new tree node, counted against kMaxTreeNodes (throws past it).
std::unique_ptr<Tree> new_tree_node(ParseState& st, int line);

// Store a solid or combination; throw for a name already used by either.
void add_solid(ParseState& st, Solid solid);
void add_combination(ParseState& st, Combination comb);

void parse_v4(std::string_view text, ParseState& st);
void parse_v5(std::string_view text, ParseState& st);

}  // namespace mv::brlcad::detail
