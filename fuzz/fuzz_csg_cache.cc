// fuzz/fuzz_csg_cache.cc: the decoder of on-disk evaluated regions (cad/csg_cache.h) on
// arbitrary bytes under the key "fuzz". It must refuse without throwing or allocating
// past the input, and what it accepts must encode back to the same bytes.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <string>
#include <string_view>

#include "cad/csg_cache.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const auto decoded = mv::brlcad::decode_cached_object(bytes, "fuzz", nullptr);
  if (!decoded) return 0;
  if (mv::brlcad::encode_cached_object("fuzz", decoded->regions, decoded->report) != bytes) std::abort();
  mv_fuzz::accepted("csg_cache");
  return 0;
}
