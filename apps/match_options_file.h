// apps/match_options_file.h
// The match options file (YAML) and `--set key=value`: the front end's reading of the
// names match/match_options.h defines. A file is a mapping whose keys are those names,
// either dotted (`coarse.blur_px: 2`) or nested (`coarse: {blur_px: 2}`); a complete
// one is what `modelview match --print-options` writes.
#pragma once

#include <string>
#include <vector>

#include "match/match_options.h"

namespace mv::app {

// Applies every key of the file at `path` to `options` (keys it does not name keep
// their values), then validate()s. Throws InputError(path, key, problem (line N)).
void apply_match_options_file(MatchOptions& options, const std::string& path);

// Applies "key=value" assignments in order (`--set`), then validate()s. Throws
// InputError("<command line>", key, ...).
void apply_match_option_assignments(MatchOptions& options, const std::vector<std::string>& assignments);

}  // namespace mv::app
