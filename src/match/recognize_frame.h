// match/recognize_frame.h
// Recognition on the paper's rig with every sensor (issue 16, "ranked by match error"):
// the range-only recognition (match/recognize.h) on the LADAR image back-projected to W,
// then each candidate's `coregister` best hypotheses coregistered with colour, FLIR and
// LADAR together (match_frame, match/run_match.h, starting from the hypothesis's pose)
// and ranked again by the match's total error. At 100-200 m the LADAR gives 30-70
// returns with 1 ft of noise, too few to tell a library's vehicles apart by range alone;
// the images' edges can.
#pragma once

#include <string>
#include <vector>

#include "match/recognize.h"
#include "match/run_match.h"

namespace mv {

struct FrameRecognitionOptions {
  RecognizeOptions recognize = paper_rig_recognize_options();
  MatchOptions match;  // init is ignored (each hypothesis is the start)
  int coregister = 3;  // hypotheses per candidate coregistered (those the range verdicts leave)
  // A candidate whose best coregistered total exceeds this is "no match": on simulated
  // paper-rig frames (seed 2, frames 0-11) vehicles ended at 0.22-0.39 with their own
  // model, clutter the range verdicts let through at 0.46-0.54 with the best model.
  double max_total = 0.42;
  void validate() const;  // InputError("<recognize>", ...)
};

struct CoregisteredHypothesis {
  std::size_t model = 0;      // index into the library
  std::string name;
  Rigid3 world_from_model;    // W, at the coregistration's result (the rig's own platform)
  double total = 1;           // the match's total error at its result
  MatchResult result;         // the whole match (errors against the truth when the inputs have it)
};

struct FrameRecognition {
  Recognition range;          // the range-only recognition
  // Per candidate (range.candidates' order), its coregistered hypotheses, best (lowest
  // total) first; empty for a candidate the range verdicts call "no match".
  std::vector<std::vector<CoregisteredHypothesis>> coregistered;
  // Per candidate, its verdict after the coregistration: the range verdict when it was
  // "no match" (or nothing was coregistered), "no match" above max_total, else the best
  // match's own verdict (match/confidence.h).
  std::vector<MatchVerdict> verdicts;
  double seconds_coregister = 0;
};

// The range recognition with each coregistered candidate's ranked list replaced by its
// coregistered hypotheses (error: the match's total; refined) and its verdict by the
// coregistration's, and the frame's verdict from those.
Recognition ranked_by_coregistration(const FrameRecognition& recognition);

// `inputs`: the frame (its rig, colour, FLIR and LADAR data; world_from_model is only the
// frame W's anchor, as for match_frame). Throws InputError for a frame without LADAR
// data or an empty library. `monitor` hears the range stages' events and each
// coregistration as it ends (stage coregistered: its pose in W and total); its cancel
// stops a coregistration within one error evaluation and starts no further one.
FrameRecognition recognize_frame(const MatchInputs& inputs, const std::vector<LibraryModel>& library,
                                 const FrameRecognitionOptions& options = {}, const RecognitionMonitor& monitor = {});

}  // namespace mv
