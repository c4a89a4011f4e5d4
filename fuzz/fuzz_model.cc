// fuzz/fuzz_model.cc: the CAD mesh importer (model/import.h import_model: assimp, then
// the BREP) on an arbitrary file named input<MV_FUZZ_EXT>. fuzz/CMakeLists.txt builds
// it once per extension (fuzz_model_obj, fuzz_model_ply, ...), since assimp chooses
// its importer by the extension first.
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz/fuzz_support.h"
#include "model/import.h"

#ifndef MV_FUZZ_EXT
#error "MV_FUZZ_EXT (the file extension, e.g. \".ply\") must be defined"
#endif

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string path = mv_fuzz::write_input(data, size, std::string("input") + MV_FUZZ_EXT);
  try {
    const mv::Model model = mv::import_model(path);
    mv_fuzz::accepted("model");
  } catch (const mv::InputError& e) {
    mv_fuzz::rejected(e);
  }
  return 0;
}
