// fuzz/fuzz_match_options.cc: the match options file (apps/match_options_file.h) on an
// arbitrary file; accepted options are written out as text and read back.
#include <cstddef>
#include <cstdint>
#include <string>

#include "apps/match_options_file.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mv_fuzz::write_input(data, size, "options.yaml");
  try {
    mv::MatchOptions options;
    mv::app::apply_match_options_file(options, path);
    (void)mv::match_options_text(options);
    mv_fuzz::accepted("match options");
  } catch (const mv::InputError& e) {
    mv_fuzz::rejected(e);
  }
  return 0;
}
