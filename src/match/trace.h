// match/trace.h
// The search trace: one JSON object per line per accepted step (match/search.h
// TraceStep), so a display can replay the search and draw step K with the model and
// data features that were matched (paper §8; §6.2's matched pairs).
//
// A line (keys always present unless noted; units in the key names or as below):
//   {"step": 3, "phase": "search", "evaluations": 121,
//    "params": {"dx": m, "dy": m, "dz": m, "dheading": rad, "dpitch": rad, "droll": rad,
//               "flir_dx": m, "flir_dy": m, "ladar_dx": m, "ladar_dy": m,
//               "color_su_scale": 1, "color_sv_scale": 1},       (relative to the start)
//    "steps": {same keys},
//    "platform_from_world": {"q_wxyz": [w,x,y,z], "t_m": [x,y,z]},  (absolute rig)
//    "flir_offset_m": [x,y], "ladar_offset_m": [x,y],
//    "offsets_px": {"flir": [du,dv], "ladar": [du,dv]},             (null when absent)
//    "color_su": px, "color_sv": px,
//    "terms": {"range": e|null, "color": e|null, "flir": e|null, "total": e,
//              "range_pixels": n, "range_unexplained": n, "color_samples": n, "flir_samples": n},
//    "matched": {"color": [{"edge": i, "kind": "silhouette"|"internal",
//                           "model": [ua,va,ub,vb], "data": [ua,va,ub,vb], "score": s}, ...],
//                "flir": [...],
//                "range": [{"u": u, "v": v, "model_m": m|null, "data_m": d|null,
//                           "kind": "fit"|"omission"|"occluded"|"unexplained", "cost": c}, ...]}}
#pragma once

#include <fstream>
#include <string>
#include <vector>

#include "match/search.h"
#include "scene/scene.h"

namespace mv {

// One line of JSON (no newline).
std::string trace_step_to_json(const TraceStep& step);
// Parses one line. Throws InputError(file, "line N", ...) for bad JSON or missing keys.
TraceStep trace_step_from_json(const std::string& line, const std::string& file = "<trace>", int line_number = 0);

// Writes trace lines to `path` through a temporary file beside it, renamed over `path`
// by close() (so a reader never sees half a trace; destroying without close() removes
// the temporary). Throws InputError(path, ...) when the file cannot be written.
class TraceWriter {
 public:
  explicit TraceWriter(std::string path);
  ~TraceWriter();
  TraceWriter(const TraceWriter&) = delete;
  TraceWriter& operator=(const TraceWriter&) = delete;

  void write(const TraceStep& step);
  // A TraceSink that writes to this writer (which must outlive it).
  TraceSink sink();
  void close();
  int lines() const { return lines_; }

 private:
  std::string path_, tmp_;
  std::ofstream out_;
  int lines_ = 0;
  bool closed_ = false;
};

// Reads a whole trace. Throws InputError(path, "line N", ...).
std::vector<TraceStep> load_trace(const std::string& path);

// The scene as it stood at a trace step: the step's platform_from_world, FLIR/LADAR
// XY offsets and colour scale factors written into `scene`'s rig (the sensors found by
// kind, as the search does). Throws InputError(scene.path, ...) if the scene has no
// such sensors' mounting to change in constrained mode.
Scene scene_at_trace_step(const Scene& scene, const TraceStep& step);

}  // namespace mv
