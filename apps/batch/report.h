// apps/batch/report.h
// RESULTS/report.html: one self-contained page (every plot and thumbnail a PNG inlined
// as a data: URI) about a batch's results (batch/results.h) and times (timings.jsonl):
//   match:     success by range band, model and time of day (the coregistration
//              success rule, or the lidar fit's 0.3 m / 5 deg); error CDFs per
//              parameter; confidence calibration (success by verdict, and how often the
//              heading error lies within 1, 2, 3 sigma against a Gaussian's 68/95/99.7%);
//   recognize: detection and top-1 by range band, model and time of day; the confusion
//              matrix; false alarms per frame; "no match" on frames without a vehicle;
//   both:      the time histogram, failed frames with their errors, and thumbnails of the
//              worst frames' overlays (rendered headless at the result) linked to their
//              scenes.
// Range bands and times come from each frame's truth.json (simulated frames); frames
// without one are "unknown".
#pragma once

#include <string>
#include <vector>

#include "apps/batch/dataset.h"
#include "apps/batch/frame_task.h"

namespace mv::batch {

struct ReportOptions {
  int worst = 6;           // worst frames shown as thumbnails
  bool thumbnails = true;  // render them (needs EGL; skipped with a note when there is none)
};

// Writes the report from out_dir/results.jsonl and timings.jsonl; returns its path.
std::string write_report(const std::vector<DatasetFrame>& frames, const std::string& out_dir, const BatchOptions& options,
                         const ReportOptions& report = {});

// RFC 4648 base64 (for the data: URIs).
std::string base64(const std::vector<unsigned char>& bytes);

}  // namespace mv::batch
