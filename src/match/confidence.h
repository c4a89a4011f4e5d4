// match/confidence.h
// How far a match result can be trusted: per-parameter uncertainty from the match
// error's curvature at the minimum, and a verdict.
//
// Uncertainty. For each free parameter i, the error is probed at p* +- h_i e_i (h_i =
// probe_floors x the search's floor step) and its curvature c_i = (E+ + E- - 2 E0) / h_i^2
// taken; sigma_i = sqrt(2 noise_total / c_i), the move that raises the error by the
// objective's noise level (a flat or falling direction: infinity). Reported in the
// units of the success rule: metres (position), degrees (heading, pitch, roll), pixels
// at the object's depth (FLIR and LADAR offsets, in their own pixels).
//
// Verdict.
//   no match:  the total error exceeds max_total, or the model explains almost nothing
//              in the range data (range term > max_range_term);
//   ambiguous: a rival (another basin the search found: a restart's end, the other
//              fine candidate, the loser of each re-run of stages 5-5c) lies within
//              rival_margin of the best total but differs
//              beyond the tolerances, or a sigma exceeds its tolerance (the error is
//              flat there), or the evidence is too thin to trust a minimum (fewer than
//              min_range_pixels LADAR pixels on the model: "position", "heading"), or
//              the model explains the range data poorly (range term > doubt_range_term:
//              "position"), or a
//              sensor offset moved farther from the rig's calibration than that
//              calibration's stated uncertainty (ladar_calibration_px,
//              flir_calibration_px: the minimum then trades the offset for the pose);
//              `ambiguous_in` names the parameters;
//   matched:   otherwise.
// The thresholds of the last two were chosen on the benchmark (docs/matching.md).
#pragma once

#include <string>
#include <vector>

#include "match/ground_contact.h"
#include "match/match_error.h"
#include "match/search.h"

namespace mv {

enum class MatchVerdict { matched, ambiguous, no_match };
const char* to_string(MatchVerdict v);

struct ConfidenceOptions {
  double noise_total = 0.002;    // the match error's noise level (total units): what a sigma raises it by
  double probe_floors = 5.0;     // probe step, in floor steps of the search (default_search_options)
  double max_total = 0.6;        // above: no match
  double max_range_term = 0.7;   // above (when range is used): no match
  double rival_margin = 0.003;   // a rival this close to the best total is a rival basin
  int min_range_pixels = 60;     // fewer LADAR pixels with a model range (when range is used): ambiguous
  double doubt_range_term = 0.3;  // a range term above this (but not above max_range_term): ambiguous in position
  // How far each sensor offset may lie from the rig's calibration (the start), pixels
  // at the object's depth in that sensor: a move beyond is doubted.
  double ladar_calibration_px = 1.0, flir_calibration_px = 6.0;
  // A tilt component the ground fit measured only farther than this beyond the model's
  // footprint (GroundContactOptions' wider annuli, metres) is doubted: a regional slope,
  // which the patch under the vehicle may not share.
  double local_ground_m = 12.0;
  // Tolerances (the benchmark's success rule).
  double position_m = 0.25, heading_deg = 2.0, tilt_deg = 1.0, flir_px = 1.0, ladar_px = 0.5;
  void validate() const;  // throws InputError("<confidence>", key, ...) for non-positive values
};

// A basin the search also found: its parameters (relative to the start) and total.
struct RivalBasin {
  MatchParams params{};
  double total = 0;
};

struct MatchConfidence {
  MatchVerdict verdict = MatchVerdict::matched;
  // sigma per parameter in the success rule's units (see above); NaN for held ones.
  MatchParams sigma{};
  std::vector<std::string> ambiguous_in;  // parameter names (match_param_name), or "position", "heading", ...
  std::string reason;                     // one line for people
  int evaluations = 0;
};

// `best`: the search's result (relative to error.hypothesis()); `free`, `floor_steps`:
// the search's (SearchOptions). Costs 2 evaluations per free parameter.
MatchConfidence assess_match(const MatchError& error, const SearchResult& best, const MatchParamMask& free,
                             const MatchParams& floor_steps, const std::vector<RivalBasin>& rivals,
                             const ConfidenceOptions& options = {});

// When the search held pitch and roll at the ground's (match/ground_contact.h): the
// pitch and roll sigmas become the ground fit's (its along- and across-the-line-of-
// sight sigmas turned into the model's axes), and "tilt" is doubted when a component
// was not measured (it is the start's) or its sigma exceeds tilt_deg; a "matched"
// verdict then becomes "ambiguous". `taken`: [0] along, [1] across the line of sight.
void add_ground_tilt(MatchConfidence& c, const GroundPlane& ground, std::array<bool, 2> taken,
                     const ConfidenceOptions& options = {});

}  // namespace mv
