// apps/batch/results.h
// The batch's result files, written from the journal once the frames are done, in the
// data set's order whatever order the frames finished in:
//   results.jsonl  every frame's record (batch/frame_task.h), one per line
//   results.csv    the same flattened: one row per fit (match) or per true vehicle
//                  (recognize), the columns csv_header names
//   timings.csv    each frame's seconds and MPI rank, from timings.jsonl (not a result:
//                  it differs run to run, so it is kept out of the two above)
// Both are written atomically. The journal is streamed: only each record's offset is
// held, so memory stays flat whatever the data set's size.
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "apps/batch/dataset.h"
#include "apps/batch/frame_task.h"

namespace mv::batch {

struct ResultsSummary {
  std::size_t frames = 0;   // records written
  std::size_t failed = 0;   // of those, failed
  std::size_t missing = 0;  // frames of the data set the journal does not hold (a run cut short)
};

ResultsSummary write_results(const std::vector<DatasetFrame>& frames, const std::string& journal_path, BatchTask task,
                             const std::string& out_dir);

// Calls `visit` with each record of `frames` the journal holds, in the data set's order.
void for_each_result(const std::vector<DatasetFrame>& frames, const std::string& journal_path,
                     const std::function<void(const nlohmann::json&)>& visit);

// Writes out_dir/timings.csv from out_dir/timings.jsonl in the data set's order (called
// by write_results).
void write_timings_csv(const std::vector<DatasetFrame>& frames, const std::string& out_dir);

std::string csv_header(BatchTask task);
// A record's CSV rows (each ending in a newline), fields quoted where they need it.
std::string csv_rows(const nlohmann::json& record, BatchTask task);

}  // namespace mv::batch
