// fuzz/fuzz_scene.cc: the scene reader (scene/scene.h) on arbitrary YAML text.
// parse_scene validates the text; a scene it accepts must also yield its rig.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz/fuzz_support.h"
#include "scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const mv::Scene scene = mv::parse_scene(text, "fuzz.yaml");
    (void)scene.rig();
    mv_fuzz::accepted("scene");
  } catch (const mv::InputError& e) {
    mv_fuzz::rejected(e);
  }
  return 0;
}
