// fuzz/fuzz_range_image.cc: the LADAR range image reader (sensor/range_image.h) on an
// arbitrary file, with the Fort Carson units (raw counts, max_raw 4095) and the
// Fort Carson LADAR's 120 x 24 pixels.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz/fuzz_support.h"
#include "sensor/range_image.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mv_fuzz::write_input(data, size, "input.png");
  try {
    const mv::RangeImage range = mv::load_range_image(path, mv::RangeUnits{}, 120, 24);
    mv_fuzz::accepted("range image");
  } catch (const mv::InputError& e) {
    mv_fuzz::rejected(e);
  }
  return 0;
}
