#include "match/match_options.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <stdexcept>

#include "geometry/error.h"

namespace mv {
namespace {

using Kind = MatchOptionField::Kind;
template <class T>
using Ref = T& (*)(MatchOptions&);

std::string number_text(double v) {
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : std::to_string(v);
}

double parse_real(std::string_view s) {
  double v = 0;
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v, std::chars_format::general);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size() || !std::isfinite(v))
    throw std::invalid_argument("expected a finite number, got '" + std::string(s) + "'");
  return v;
}

template <class T>
T parse_whole(std::string_view s) {
  T v = 0;
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (s.empty() || ec != std::errc() || end != s.data() + s.size())
    throw std::invalid_argument("expected a whole number, got '" + std::string(s) + "'");
  return v;
}

bool parse_bool(std::string_view s) {
  for (const char* t : {"true", "yes", "on", "1"})
    if (s == t) return true;
  for (const char* f : {"false", "no", "off", "0"})
    if (s == f) return false;
  throw std::invalid_argument("expected true or false, got '" + std::string(s) + "'");
}

void check_range(double v, double min, double max) {
  if (!(v >= min && v <= max))
    throw std::invalid_argument("must be within [" + number_text(min) + ", " + number_text(max) + "], got " + number_text(v));
}

MatchOptionField real(std::string key, Ref<double> ref, double min, double max, std::string doc) {
  return {std::move(key), Kind::real, min, max, std::move(doc),
          [ref](const MatchOptions& o) { return number_text(ref(const_cast<MatchOptions&>(o))); },
          [ref, min, max](MatchOptions& o, std::string_view s) {
            const double v = parse_real(s);
            check_range(v, min, max);
            ref(o) = v;
          }};
}

template <class T>
MatchOptionField integer(std::string key, Ref<T> ref, double min, double max, std::string doc) {
  return {std::move(key), Kind::integer, min, max, std::move(doc),
          [ref](const MatchOptions& o) { return std::to_string(ref(const_cast<MatchOptions&>(o))); },
          [ref, min, max](MatchOptions& o, std::string_view s) {
            const long long v = parse_whole<long long>(s);
            check_range(static_cast<double>(v), min, max);
            ref(o) = static_cast<T>(v);
          }};
}

MatchOptionField boolean(std::string key, Ref<bool> ref, std::string doc) {
  return {std::move(key), Kind::boolean, 0, 1, std::move(doc),
          [ref](const MatchOptions& o) { return std::string(ref(const_cast<MatchOptions&>(o)) ? "true" : "false"); },
          [ref](MatchOptions& o, std::string_view s) { ref(o) = parse_bool(s); }};
}

std::vector<MatchOptionField> make_fields() {
  std::vector<MatchOptionField> f;
  f.push_back({"init", Kind::choice, 0, 0, "start: pose (the scene's), truth, perturb (truth moved at random), headings or detect (found in the range data)",
               [](const MatchOptions& o) { return std::string(to_string(o.init)); },
               [](MatchOptions& o, std::string_view s) {
                 const auto i = match_init_from_string(std::string(s));
                 if (!i) throw std::invalid_argument("expected pose, truth, perturb, headings or detect, got '" + std::string(s) + "'");
                 o.init = *i;
               }});
  f.push_back({"seed", Kind::unsigned64, 0, 0, "seed of the perturbed start",
               [](const MatchOptions& o) { return std::to_string(o.seed); },
               [](MatchOptions& o, std::string_view s) { o.seed = parse_whole<std::uint64_t>(s); }});
  f.push_back(integer<std::size_t>("model", [](MatchOptions& o) -> std::size_t& { return o.model; }, 0, 1e6,
                                   "which scene model to match (index into models)"));
  f.push_back(integer<int>("headings", [](MatchOptions& o) -> int& { return o.headings; }, 1, 360,
                           "init headings: starts every 360/headings degrees"));
  f.push_back(integer<int>("max_evaluations", [](MatchOptions& o) -> int& { return o.max_evaluations; }, 1, 1e7,
                           "match-error evaluations allowed per local search"));
  f.push_back(boolean("parallel", [](MatchOptions& o) -> bool& { return o.parallel; }, "evaluate candidate steps on every core"));
  // The perturbed start (init perturb): uniform in [-x, x].
  f.push_back(real("perturbation.across_m", [](MatchOptions& o) -> double& { return o.perturbation.across_m; }, 0, 100,
                   "object X and Y in the platform frame, metres"));
  f.push_back(real("perturbation.depth_m", [](MatchOptions& o) -> double& { return o.perturbation.depth_m; }, 0, 100,
                   "object Z (depth), metres"));
  f.push_back(real("perturbation.heading_deg", [](MatchOptions& o) -> double& { return o.perturbation.heading_deg; }, 0, 180,
                   "heading, degrees"));
  f.push_back(real("perturbation.pitch_roll_deg", [](MatchOptions& o) -> double& { return o.perturbation.pitch_roll_deg; }, 0, 90,
                   "pitch and roll, degrees"));
  f.push_back(real("perturbation.flir_px", [](MatchOptions& o) -> double& { return o.perturbation.flir_px; }, 0, 100,
                   "FLIR offset, each axis, FLIR pixels at the object's depth"));
  f.push_back(real("perturbation.ladar_px", [](MatchOptions& o) -> double& { return o.perturbation.ladar_px; }, 0, 100,
                   "LADAR offset, each axis, LADAR pixels at the object's depth"));
  // Range stage.
  f.push_back(boolean("range_stage.enabled", [](MatchOptions& o) -> bool& { return o.range_stage; },
                      "first a search on the range term alone (position, depth, heading)"));
  f.push_back(integer<int>("range_stage.restarts", [](MatchOptions& o) -> int& { return o.range_stage_restarts; }, 0, 10,
                           "the range stage also runs from the start turned by +-k restart_deg, k = 1..restarts"));
  f.push_back(real("range_stage.restart_deg", [](MatchOptions& o) -> double& { return o.range_stage_restart_deg; }, 0, 180,
                   "heading step of the range stage's restarts, degrees"));
  // Colour scan.
  f.push_back(real("colour_scan.px", [](MatchOptions& o) -> double& { return o.colour_scan_px; }, 0, 50,
                   "colour-only lateral scan over +-px colour pixels after the range stage (0: off)"));
  f.push_back(real("colour_scan.step_px", [](MatchOptions& o) -> double& { return o.colour_scan_step_px; }, 0.01, 10,
                   "the colour scan's step, colour pixels"));
  f.push_back(real("colour_scan.blur_px", [](MatchOptions& o) -> double& { return o.colour_scan_blur_px; }, 0, 20,
                   "Gaussian sigma of the colour scan's gradients, pixels"));
  // Coarse passes and restarts.
  f.push_back(real("coarse.blur_px", [](MatchOptions& o) -> double& { return o.coarse_blur_px; }, 0, 20,
                   "Gaussian sigma of the coarse pass's gradients, pixels (0: no coarse pass)"));
  f.push_back(real("coarse.flir_blur_px", [](MatchOptions& o) -> double& { return o.coarse_flir_blur_px; }, -1, 20,
                   "the coarse pass's FLIR sigma, pixels (< 0: coarse.blur_px)"));
  f.push_back(real("coarse.flir_polarity", [](MatchOptions& o) -> double& { return o.coarse_flir_polarity; }, -1, 1,
                   "FLIR polarity of the coarse pass: +1 object hotter, 0 unsigned"));
  f.push_back(real("coarse.floor_factor", [](MatchOptions& o) -> double& { return o.coarse_floor_factor; }, 1, 1000,
                   "the coarse pass stops at this multiple of the floor steps"));
  f.push_back(boolean("coarse.holds_ladar_offset", [](MatchOptions& o) -> bool& { return o.coarse_holds_ladar_offset; },
                      "the coarse passes hold the LADAR offset the range stage and colour scan placed"));
  f.push_back(integer<int>("restarts.count", [](MatchOptions& o) -> int& { return o.restarts; }, 0, 10,
                           "the coarse pass also runs from the start turned by +-k heading_deg, k = 1..count"));
  f.push_back(real("restarts.heading_deg", [](MatchOptions& o) -> double& { return o.restart_heading_deg; }, 0, 180,
                   "heading step of the restarts, degrees"));
  f.push_back(real("restarts.floor_factor", [](MatchOptions& o) -> double& { return o.restart_floor_factor; }, 1, 1000,
                   "restarts other than the winner stop at this multiple of the coarse floors"));
  // Fine pass.
  f.push_back(real("fine.start_factor", [](MatchOptions& o) -> double& { return o.fine_start_factor; }, 0.001, 10,
                   "the fine pass starts with the initial steps times this"));
  f.push_back(boolean("fine.from_range_stage", [](MatchOptions& o) -> bool& { return o.fine_from_range_stage; },
                      "also run the fine pass from the range stage's result and keep the better"));
  // Offset scans.
  f.push_back(boolean("offset_scan.enabled", [](MatchOptions& o) -> bool& { return o.offset_scan; },
                      "after the search, scan the FLIR offset over its box and the LADAR offset over +-1 px"));
  f.push_back(boolean("offset_scan.flir_region", [](MatchOptions& o) -> bool& { return o.flir_region_scan; },
                      "the FLIR offset scans also score the silhouette's region contrast"));
  f.push_back(real("offset_scan.flir_region_band_px", [](MatchOptions& o) -> double& { return o.flir_region_band_px; }, 0.5, 50,
                   "width of the band around the silhouette the region contrast compares with, FLIR pixels"));
  f.push_back(real("offset_scan.flir_region_scale", [](MatchOptions& o) -> double& { return o.flir_region_scale; }, 0.001, 1e6,
                   "grey levels of region contrast worth one unit of FLIR term"));
  f.push_back(boolean("calibration_return.enabled", [](MatchOptions& o) -> bool& { return o.calibration_return; },
                      "after the offset scan, slide the object so the LADAR offset returns to the rig's calibration, and search again from there"));
  f.push_back(real("heading_return.deg", [](MatchOptions& o) -> double& { return o.heading_return_deg; }, 0, 45,
                   "after the calibration return, search again from the result turned by this much either way, degrees (0 = off)"));
  // The result's confidence and verdict (match/confidence.h).
  f.push_back(real("confidence.noise_total", [](MatchOptions& o) -> double& { return o.confidence.noise_total; }, 1e-6, 1,
                   "the match error's noise level: a sigma is the move that raises the error by this"));
  f.push_back(real("confidence.probe_floors", [](MatchOptions& o) -> double& { return o.confidence.probe_floors; }, 0.01, 1000,
                   "the curvature probes' step, in the search's floor steps"));
  f.push_back(real("confidence.max_total", [](MatchOptions& o) -> double& { return o.confidence.max_total; }, 1e-6, 1,
                   "a total error above this: no match"));
  f.push_back(real("confidence.max_range_term", [](MatchOptions& o) -> double& { return o.confidence.max_range_term; }, 1e-6, 1,
                   "a range term above this (range used): no match"));
  f.push_back(real("confidence.rival_margin", [](MatchOptions& o) -> double& { return o.confidence.rival_margin; }, 1e-6, 1,
                   "another basin within this of the best total is a rival"));
  f.push_back(integer<int>("confidence.min_range_pixels", [](MatchOptions& o) -> int& { return o.confidence.min_range_pixels; }, 0, 1e6,
                           "fewer LADAR pixels on the model than this (range used): ambiguous in position and heading"));
  f.push_back(real("confidence.doubt_range_term", [](MatchOptions& o) -> double& { return o.confidence.doubt_range_term; }, 1e-6, 1,
                   "a range term above this (range used, but not above max_range_term): ambiguous in position"));
  f.push_back(real("confidence.ladar_calibration_px", [](MatchOptions& o) -> double& { return o.confidence.ladar_calibration_px; }, 1e-6, 1000,
                   "the LADAR offset moved farther than this from the rig's (the start's), LADAR pixels: ambiguous"));
  f.push_back(real("confidence.flir_calibration_px", [](MatchOptions& o) -> double& { return o.confidence.flir_calibration_px; }, 1e-6, 1000,
                   "the FLIR offset moved farther than this from the rig's (the start's), FLIR pixels: ambiguous"));
  f.push_back(real("confidence.local_ground_m", [](MatchOptions& o) -> double& { return o.confidence.local_ground_m; }, 1e-6, 1000,
                   "a tilt component the ground fit measured only farther than this beyond the model's footprint is doubted, metres"));
  f.push_back(real("confidence.position_m", [](MatchOptions& o) -> double& { return o.confidence.position_m; }, 1e-6, 100,
                   "tolerance of a sigma or a rival's distance in position, metres"));
  f.push_back(real("confidence.heading_deg", [](MatchOptions& o) -> double& { return o.confidence.heading_deg; }, 1e-6, 180,
                   "the same in heading, degrees"));
  f.push_back(real("confidence.tilt_deg", [](MatchOptions& o) -> double& { return o.confidence.tilt_deg; }, 1e-6, 90,
                   "the same in tilt (pitch and roll), degrees"));
  f.push_back(real("confidence.flir_px", [](MatchOptions& o) -> double& { return o.confidence.flir_px; }, 1e-6, 1000,
                   "the same in the FLIR offset, FLIR pixels"));
  f.push_back(real("confidence.ladar_px", [](MatchOptions& o) -> double& { return o.confidence.ladar_px; }, 1e-6, 1000,
                   "the same in the LADAR offset, LADAR pixels"));
  // Ground contact (match/ground_contact.h), after the range stage.
  f.push_back(boolean("ground.enabled", [](MatchOptions& o) -> bool& { return o.ground.enabled; },
                      "after the range stage, rest the model on the ground fitted to the range returns around it"));
  f.push_back(boolean("ground.hold_tilt", [](MatchOptions& o) -> bool& { return o.ground.hold_tilt; },
                      "once rested on the ground, the later stages hold pitch and roll"));
  f.push_back(real("ground.annulus_step_m", [](MatchOptions& o) -> double& { return o.ground.annulus_step_m; }, 0.1, 100,
                   "the ground is fitted out to this far beyond the model's footprint, then farther by this step, metres"));
  f.push_back(real("ground.annulus_m", [](MatchOptions& o) -> double& { return o.ground.annulus_m; }, 0.1, 100,
                   "the farthest beyond the model's footprint the ground fit reaches, metres"));
  f.push_back(real("ground.clearance_m", [](MatchOptions& o) -> double& { return o.ground.clearance_m; }, 0, 100,
                   "ground returns at least this far outside the model's footprint, metres"));
  f.push_back(real("ground.clearance_px", [](MatchOptions& o) -> double& { return o.ground.clearance_px; }, 0, 100,
                   "ground returns at least this many range-pixel widths (at their range) outside the model's footprint"));
  f.push_back(real("ground.height_window_m", [](MatchOptions& o) -> double& { return o.ground.height_window_m; }, 0.01, 100,
                   "ground returns within this height of the model's lowest point, metres"));
  f.push_back(real("ground.robust_cutoff_sigmas", [](MatchOptions& o) -> double& { return o.ground.robust_cutoff_sigmas; }, 0.5, 100,
                   "Tukey cut-off of the ground fit's height residuals, in each return's height uncertainties"));
  f.push_back(integer<int>("ground.min_points", [](MatchOptions& o) -> int& { return o.ground.min_points; }, 3, 1e6,
                           "fewer ground inliers than this: the model is not rested on the ground"));
  f.push_back(real("ground.max_sigma_deg", [](MatchOptions& o) -> double& { return o.ground.max_sigma_deg; }, 0.001, 90,
                   "a tilt component (along or across the line of sight) is taken from the fit only where its 1-sigma is below this, degrees"));
  // Model reduction (model/reduce.h), lengths in footprints: the colour pixel at the start's depth.
  f.push_back(boolean("reduction.enabled", [](MatchOptions& o) -> bool& { return o.reduce_model; },
                      "match a model reduced to the colour camera's footprint at the start's depth"));
  f.push_back(real("reduction.tolerance_footprints", [](MatchOptions& o) -> double& { return o.reduction.tolerance_footprints; },
                   0, 100, "surface deviation the simplification may add, footprints"));
  f.push_back(real("reduction.min_part_footprints", [](MatchOptions& o) -> double& { return o.reduction.min_part_footprints; },
                   0, 1000, "parts whose bounding-box diagonal is below this are dropped, footprints"));
  f.push_back(real("reduction.coplanar_footprints", [](MatchOptions& o) -> double& { return o.reduction.coplanar_footprints; },
                   0, 100, "face merge: the largest distance from the face's plane, footprints"));
  f.push_back(real("reduction.merge_angle_deg", [](MatchOptions& o) -> double& { return o.reduction.merge_angle_deg; }, 0, 89.9,
                   "face merge: the largest angle between neighbouring normals, degrees"));
  f.push_back(boolean("reduction.lock_borders", [](MatchOptions& o) -> bool& { return o.reduction.lock_borders; },
                      "the simplification keeps each surface's open borders and seams in place"));
  f.push_back(real("reduction.coarse_median_edge_footprints",
                   [](MatchOptions& o) -> double& { return o.reduction.coarse_median_edge_footprints; }, 0, 1000,
                   "a model whose median edge is at least this many footprints long is matched as it is"));
  f.push_back(boolean("reduction.range_from_full_model", [](MatchOptions& o) -> bool& { return o.range_from_full_model; },
                      "range samples are cast against the model as given, edges predicted from the reduced one"));
  f.push_back(boolean("polish.enabled", [](MatchOptions& o) -> bool& { return o.polish; },
                      "finish with a Ceres least-squares polish"));
  // The match error.
  f.push_back(real("error.weights.range", [](MatchOptions& o) -> double& { return o.error.weights.range; }, 0, 100,
                   "weight of the range term (0: range data not used)"));
  f.push_back(real("error.weights.color", [](MatchOptions& o) -> double& { return o.error.weights.color; }, 0, 100,
                   "weight of the colour term (0: colour not used)"));
  f.push_back(real("error.weights.flir", [](MatchOptions& o) -> double& { return o.error.weights.flir; }, 0, 100,
                   "weight of the FLIR term (0: FLIR not used)"));
  f.push_back(real("error.range.tau_m", [](MatchOptions& o) -> double& { return o.error.range.tau_m; }, 0.001, 100,
                   "scale of the robust range residual, metres"));
  f.push_back(real("error.range.occluded_cost", [](MatchOptions& o) -> double& { return o.error.range.occluded_cost; }, 0, 10,
                   "cost cap where the data is in front of the model"));
  f.push_back(real("error.range.occluded_slope", [](MatchOptions& o) -> double& { return o.error.range.occluded_slope; }, 0, 10,
                   "beyond the cap, rise per tau the model lies behind the data"));
  f.push_back(real("error.range.occluded_max", [](MatchOptions& o) -> double& { return o.error.range.occluded_max; }, 0, 10,
                   "the most a pixel with the data in front costs"));
  f.push_back(real("error.range.unexplained_cost", [](MatchOptions& o) -> double& { return o.error.range.unexplained_cost; }, 0, 10,
                   "cost of a return at model range that no model sample explains"));
  f.push_back(integer<int>("error.range.window_px", [](MatchOptions& o) -> int& { return o.error.range.window_px; }, 0, 50,
                           "how far around the model's pixels unexplained returns count, LADAR pixels"));
  f.push_back(integer<int>("error.range.footprint_samples", [](MatchOptions& o) -> int& { return o.error.range.footprint_samples; },
                           1, 16, "n x n rays per LADAR pixel"));
  // The FLIR term's scene part (match/flir_from_scene.h).
  f.push_back(real("error.flir_scene.share", [](MatchOptions& o) -> double& { return o.error.flir_scene.share; }, 0, 1,
                   "share of the FLIR term given to the scene's edges around the object (depths from the range data); 0: the object's edges only"));
  f.push_back(real("error.flir_scene.window_boxes", [](MatchOptions& o) -> double& { return o.error.flir_scene.window_boxes; }, 0, 100,
                   "the scene window reaches this many object boxes beyond the object's colour box on each side"));
  f.push_back(real("error.flir_scene.feature_quantile", [](MatchOptions& o) -> double& { return o.error.flir_scene.feature_quantile; },
                   0, 0.999, "scene points: colour gradient magnitude at or above this quantile over the window"));
  f.push_back(integer<int>("error.flir_scene.max_features", [](MatchOptions& o) -> int& { return o.error.flir_scene.max_features; }, 1,
                           1e6, "at most this many scene points (evenly thinned)"));
  f.push_back(real("error.flir_scene.max_depth_spread", [](MatchOptions& o) -> double& { return o.error.flir_scene.max_depth_spread; },
                   0, 10, "a scene point's range depths may differ by at most this fraction over its LADAR footprint"));
  f.push_back(real("error.flir_scene.blur_px", [](MatchOptions& o) -> double& { return o.error.flir_scene.blur_px; }, 0.3, 50,
                   "blur of the colour gradient the scene points are found on, pixels"));
  f.push_back(integer<int>("error.flir_scene.min_features", [](MatchOptions& o) -> int& { return o.error.flir_scene.min_features; }, 1,
                           1e6, "fewer scene points with a depth than this: the FLIR term is the object's alone"));
  // The range term's scene part (match/ladar_from_scene.h).
  f.push_back(real("error.ladar_scene.share", [](MatchOptions& o) -> double& { return o.error.ladar_scene.share; }, 0, 1,
                   "share of the range term given to the LADAR's depth edges around the object scored in the colour image; 0: the object's fit only"));
  f.push_back(real("error.ladar_scene.window_boxes", [](MatchOptions& o) -> double& { return o.error.ladar_scene.window_boxes; }, 0, 100,
                   "the scene window reaches this many object boxes beyond the object's LADAR box on each side"));
  f.push_back(real("error.ladar_scene.min_jump_m", [](MatchOptions& o) -> double& { return o.error.ladar_scene.min_jump_m; }, 0, 1000,
                   "a depth edge: neighbouring LADAR ranges differ by at least this, metres"));
  f.push_back(real("error.ladar_scene.min_jump_fraction", [](MatchOptions& o) -> double& { return o.error.ladar_scene.min_jump_fraction; },
                   0, 10, "and by at least this fraction of the nearer range"));
  f.push_back(real("error.ladar_scene.jump_ratio", [](MatchOptions& o) -> double& { return o.error.ladar_scene.jump_ratio; }, 0, 1000,
                   "and by at least this many times the nearer pixel's step from its other neighbour"));
  f.push_back(integer<int>("error.ladar_scene.max_features", [](MatchOptions& o) -> int& { return o.error.ladar_scene.max_features; }, 1,
                           1e6, "at most this many depth-edge points (evenly thinned)"));
  f.push_back(real("error.ladar_scene.blur_px", [](MatchOptions& o) -> double& { return o.error.ladar_scene.blur_px; }, 0.3, 50,
                   "blur of the colour gradient the depth-edge points are scored on, pixels"));
  f.push_back(integer<int>("error.ladar_scene.min_features", [](MatchOptions& o) -> int& { return o.error.ladar_scene.min_features; }, 1,
                           1e6, "fewer depth-edge points than this: the range term is the object's fit alone"));
  f.push_back(boolean("error.range.ground_plane", [](MatchOptions& o) -> bool& { return o.error.range.ground_plane; },
                      "footprint rays also hit the ground plane the object rests on"));
  f.push_back(real("error.range.ground_band_m", [](MatchOptions& o) -> double& { return o.error.range.ground_band_m; }, 0, 10,
                   "a return in front of the model within this height of its ground plane is that ground, metres (0 = off)"));
  f.push_back(real("error.range.ground_band_object_m", [](MatchOptions& o) -> double& { return o.error.range.ground_band_object_m; }, 0,
                   100, "only where the model's hit is within this height of its lowest point, metres"));
  f.push_back(real("error.range.ground_band_cost", [](MatchOptions& o) -> double& { return o.error.range.ground_band_cost; }, 0, 10,
                   "cost of a return in front of the model that is its ground"));
  f.push_back(real("error.optical.blur_px", [](MatchOptions& o) -> double& { return o.error.optical.blur_px; }, 0, 20,
                   "Gaussian sigma before the gradient, pixels"));
  f.push_back(integer<int>("error.optical.gradient_upsample", [](MatchOptions& o) -> int& { return o.error.optical.gradient_upsample; },
                           1, 8, "near the object the gradient is computed on the image upsampled by this factor"));
  f.push_back(real("error.optical.fine_window_margin_m", [](MatchOptions& o) -> double& { return o.error.optical.fine_window_margin_m; },
                   0, 100, "the upsampled window covers the model's motion across, metres"));
  f.push_back(real("error.optical.flir_blur_px", [](MatchOptions& o) -> double& { return o.error.optical.flir_blur_px; }, -1, 20,
                   "the FLIR image's sigma, pixels (< 0: blur_px)"));
  f.push_back(real("error.optical.sample_spacing_px", [](MatchOptions& o) -> double& { return o.error.optical.sample_spacing_px; },
                   0.1, 100, "edge sample spacing along each edge, pixels"));
  f.push_back(real("error.optical.saturation_quantile", [](MatchOptions& o) -> double& { return o.error.optical.saturation_quantile; },
                   0.5, 1, "quantile of |g| over the image that sets the tanh scale"));
  f.push_back(real("error.optical.match_search_px", [](MatchOptions& o) -> double& { return o.error.optical.match_search_px; }, 0, 100,
                   "(trace only) how far along the normal to look for the matched image edge, pixels"));
  f.push_back(real("error.optical.tangential_weight", [](MatchOptions& o) -> double& { return o.error.optical.tangential_weight; }, 0, 10,
                   "score max(0, |g.n| - k |g.t|): k"));
  f.push_back(boolean("error.optical.color_internal_edges", [](MatchOptions& o) -> bool& { return o.error.optical.color_internal_edges; },
                      "the colour term scores internal edges too"));
  f.push_back(real("error.optical.internal_edge_weight", [](MatchOptions& o) -> double& { return o.error.optical.internal_edge_weight; },
                   0, 10, "weight of an internal edge's sample against a silhouette's in the optical terms' mean"));
  f.push_back(real("error.optical.visibility_cell_px", [](MatchOptions& o) -> double& { return o.error.optical.visibility_cell_px; },
                   0, 10, "edge visibility is decided once per view cell of this many pixels and re-projected at each pose (0: at every pose)"));
  f.push_back(boolean("error.optical.flir_internal_edges", [](MatchOptions& o) -> bool& { return o.error.optical.flir_internal_edges; },
                      "the FLIR term scores internal edges too"));
  f.push_back(real("error.optical.flir_polarity", [](MatchOptions& o) -> double& { return o.error.optical.flir_polarity; }, -1, 1,
                   "FLIR polarity of the fine term: +1 object hotter, 0 unsigned"));
  f.push_back(real("error.optical.flir_reverse_weight", [](MatchOptions& o) -> double& { return o.error.optical.flir_reverse_weight; },
                   0, 1, "with a polarity, the weight of a reversed-polarity gradient"));
  f.push_back(real("error.optical.flir_signed_share", [](MatchOptions& o) -> double& { return o.error.optical.flir_signed_share; }, 0, 1,
                   "with polarity 0, the share of each FLIR sample's score from the hot-object score"));
  f.push_back(real("error.edges.shading_threshold", [](MatchOptions& o) -> double& { return o.error.edges.shading_threshold; }, 0, 2,
                   "an internal crease is kept when the Lambertian shading across it differs by more"));
  f.push_back(real("error.edges.visibility_samples_per_10px",
                   [](MatchOptions& o) -> double& { return o.error.edges.visibility_samples_per_10px; }, 0.1, 100,
                   "visibility samples per 10 image pixels of edge"));
  f.push_back(real("error.edges.visibility_tolerance_m", [](MatchOptions& o) -> double& { return o.error.edges.visibility_tolerance_m; },
                   0, 10, "a sample is hidden when something lies this much closer, metres"));
  f.push_back(real("error.edges.visibility_nudge_m", [](MatchOptions& o) -> double& { return o.error.edges.visibility_nudge_m; }, 0, 1,
                   "visibility samples are moved this far off the edge before the ray is cast, metres"));
  f.push_back(real("error.edges.boundary_precision_px", [](MatchOptions& o) -> double& { return o.error.edges.boundary_precision_px; },
                   0.01, 100, "visibility boundaries are bisected to this precision, pixels"));
  f.push_back(integer<int>("error.edges.max_samples_per_edge", [](MatchOptions& o) -> int& { return o.error.edges.max_samples_per_edge; },
                           2, 1e6, "cap on visibility samples per edge"));
  return f;
}

std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1])});
      diagonal = up;
    }
  }
  return row[b.size()];
}

}  // namespace

const std::vector<MatchOptionField>& match_option_fields() {
  static const std::vector<MatchOptionField> fields = make_fields();
  return fields;
}

void set_match_option(MatchOptions& options, std::string_view key, std::string_view value, const std::string& source) {
  const auto& fields = match_option_fields();
  const auto it = std::find_if(fields.begin(), fields.end(), [&](const MatchOptionField& f) { return f.key == key; });
  if (it == fields.end()) {
    std::vector<std::pair<std::size_t, std::string>> near;
    for (const auto& f : fields) near.emplace_back(edit_distance(key, f.key), f.key);
    std::sort(near.begin(), near.end());
    std::string suggestions;
    for (std::size_t i = 0; i < 3 && i < near.size(); ++i) suggestions += (i ? ", " : "") + near[i].second;
    throw InputError(source, std::string(key), "unknown match option (nearest: " + suggestions + "; all are in docs/matching.md)");
  }
  try {
    it->set(options, value);
  } catch (const std::invalid_argument& e) {
    throw InputError(source, std::string(key), e.what());
  }
}

void validate(const MatchOptions& options, const std::string& source) {
  for (const MatchOptionField& f : match_option_fields()) {
    if (f.kind != Kind::integer && f.kind != Kind::real) continue;
    MatchOptions copy;
    try {
      f.set(copy, f.get(options));  // the same range check the setter makes
    } catch (const std::invalid_argument& e) {
      throw InputError(source, f.key, e.what());
    }
  }
  if (options.error.range.occluded_max < options.error.range.occluded_cost)
    throw InputError(source, "error.range.occluded_max", "must be at least error.range.occluded_cost");
  if (options.error.weights.range + options.error.weights.color + options.error.weights.flir <= 0)
    throw InputError(source, "error.weights", "at least one weight must be positive");
}

std::string match_options_text(const MatchOptions& options) {
  std::string out = "# ModelView match options (docs/matching.md): every key with its value.\n";
  for (const MatchOptionField& f : match_option_fields()) {
    out += f.key + ": " + f.get(options) + "  # " + f.doc;
    if (f.kind == Kind::integer || f.kind == Kind::real) out += " [" + number_text(f.min) + ", " + number_text(f.max) + "]";
    out += "\n";
  }
  return out;
}

}  // namespace mv
