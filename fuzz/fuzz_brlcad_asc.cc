// fuzz/fuzz_brlcad_asc.cc: the BRL-CAD .asc reader (cad/brlcad_db.h) on arbitrary text,
// in both dump formats (the first word picks v4 lines or the v5 Tcl script). A database
// it accepts must also answer tops() and colour_of(), and be destroyed without trouble
// however deep its trees are.
#include <cstddef>
#include <cstdint>
#include <string_view>

#include "cad/brlcad_db.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const mv::brlcad::Database db = mv::brlcad::parse_asc(text, "fuzz.asc");
    (void)db.tops();
    for (const auto& [name, comb] : db.combinations) (void)db.colour_of(comb);
    for (const auto& [name, solid] : db.solids) (void)mv::brlcad::kind_name(solid.shape);
    mv_fuzz::accepted("brlcad_asc");
  } catch (const mv::InputError& e) {
    mv_fuzz::rejected(e);
  }
  return 0;
}
