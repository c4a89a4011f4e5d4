// fuzz/fuzz_batch.cc: the batch's readers (apps/batch) on arbitrary bytes: a journal
// (read_journal, as a rerun reads what a killed run left), a frame's truth.json
// (frame_metadata_from_text) and a data set's list file (list_dataset).
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "apps/batch/dataset.h"
#include "apps/batch/journal.h"
#include "fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    std::istringstream in(text);
    std::size_t records = 0;
    mv::batch::read_journal(
        in, "fuzz.jsonl", [](const nlohmann::json&) {}, [&](const nlohmann::json& r, std::uint64_t) { records += r.contains("id"); });
    mv_fuzz::accepted("journal");
  } catch (const mv::InputError& e) {
    mv_fuzz::rejected(e);
  }
  (void)mv::batch::frame_metadata_from_text(text);  // never throws: metadata is optional
  try {
    (void)mv::batch::list_dataset(mv_fuzz::write_input(data, size, "frames.txt"));
    mv_fuzz::accepted("list");
  } catch (const mv::InputError& e) {
    mv_fuzz::rejected(e);
  }
  return 0;
}
