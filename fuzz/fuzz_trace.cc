// fuzz/fuzz_trace.cc: one line of a search trace (match/trace.h trace_step_from_json)
// on arbitrary text; a step it accepts is then applied to the built-in scene
// (scene_at_trace_step), as `modelview render --trace` and the viewer's scrub do.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz/fuzz_support.h"
#include "match/trace.h"
#include "scene/scene.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const mv::Scene scene = mv::default_scene();
  const std::string line(reinterpret_cast<const char*>(data), size);
  try {
    const mv::TraceStep step = mv::trace_step_from_json(line, "fuzz.jsonl", 1);
    const mv::Scene at_step = mv::scene_at_trace_step(scene, step);
    (void)at_step.rig();
    mv_fuzz::accepted("trace step");
  } catch (const mv::InputError& e) {
    mv_fuzz::rejected(e);
  }
  return 0;
}
