// fuzz/fuzz_palette.cc: the palette file reader (view/palette.h, docs/palette-format.md)
// on an arbitrary file; an accepted palette is also sampled across its range.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz/fuzz_support.h"
#include "view/palette.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mv_fuzz::write_input(data, size, "input.txt");
  try {
    const mv::Palette palette = mv::load_palette(path);
    for (double t : {-1.0, 0.0, 0.25, 0.5, 0.999, 1.0, 2.0}) (void)palette.at(t);
    mv_fuzz::accepted("palette");
  } catch (const mv::InputError& e) {
    mv_fuzz::rejected(e);
  }
  return 0;
}
