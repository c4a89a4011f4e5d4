// fuzz/fuzz_script.cc: the viewer's script parser (apps/viewer/script.h) on arbitrary
// text; every argument of an accepted script is then read as a number (number_arg
// refuses words with InputError, as the viewer relies on).
#include <cstddef>
#include <cstdint>
#include <string>

#include "apps/viewer/script.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const std::vector<mv::viewer::ScriptCommand> commands = mv::viewer::parse_script(text, "fuzz");
    mv_fuzz::accepted("script");
    for (const mv::viewer::ScriptCommand& c : commands)
      for (std::size_t i = 0; i <= c.args.size(); ++i) {
        try {
          (void)mv::viewer::number_arg(c, i);
        } catch (const mv::InputError&) {
        }
      }
  } catch (const mv::InputError& e) {
    mv_fuzz::rejected(e);
  }
  return 0;
}
