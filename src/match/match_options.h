// match/match_options.h
// Every tunable of a match by name, for option files and `--set key=value`: one table
// (match_option_fields) gives each field's key, kind, range and meaning, so the YAML
// options file (apps/match_options_file.h), the command line, the benchmark and
// validate() all read the same names. Keys are grouped by the search stage they tune
// (docs/matching.md lists them with their defaults):
//   init, seed, perturbation.*          the start
//   range_stage.*                       the range-only search
//   colour_scan.*                       the colour-only lateral scan
//   coarse.*, restarts.*                the blurred search from several headings
//   fine.*                              the sharp search
//   offset_scan.*                       the FLIR / LADAR offset scans after the search
//   polish.enabled                      the Ceres least-squares polish
//   confidence.*                        the result's verdict (match/confidence.h)
//   error.weights.*, error.range.*, error.optical.*, error.edges.*   the match error
// This header knows no file format: values arrive as text and are parsed strictly.
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "match/run_match.h"

namespace mv {

struct MatchOptionField {
  enum class Kind { boolean, integer, real, unsigned64, choice };
  std::string key;    // "coarse.blur_px"
  Kind kind = Kind::real;
  double min = 0, max = 0;  // integer and real fields: the accepted range, inclusive
  std::string doc;          // one line: what it does, with its unit
  std::function<std::string(const MatchOptions&)> get;             // the value as text
  std::function<void(MatchOptions&, std::string_view)> set;        // parses; throws std::invalid_argument
};

// The table, in documentation order.
const std::vector<MatchOptionField>& match_option_fields();

// Sets one field from text ("0.5", "true", "perturb"). Throws InputError(source, key, ...)
// for an unknown key (naming the nearest known ones) or a value of the wrong kind or out
// of the field's range.
void set_match_option(MatchOptions& options, std::string_view key, std::string_view value, const std::string& source);

// Checks every field against its range and the fields' relations. Throws
// InputError(source, key, "must be within [a, b], got x").
void validate(const MatchOptions& options, const std::string& source = "<match options>");

// Every field as "key: value  # doc [min, max]" lines: a complete options file of `options`.
std::string match_options_text(const MatchOptions& options);

}  // namespace mv
