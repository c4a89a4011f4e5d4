#include "match/confidence.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "geometry/error.h"

namespace mv {

const char* to_string(MatchVerdict v) {
  switch (v) {
    case MatchVerdict::matched: return "matched";
    case MatchVerdict::ambiguous: return "ambiguous";
    case MatchVerdict::no_match: return "no match";
  }
  return "?";
}

void ConfidenceOptions::validate() const {
  const auto positive = [](const char* key, double v) {
    if (!(v > 0 && std::isfinite(v))) throw InputError("<confidence>", key, "must be a finite value > 0");
  };
  positive("noise_total", noise_total), positive("probe_floors", probe_floors), positive("max_total", max_total);
  positive("max_range_term", max_range_term), positive("rival_margin", rival_margin);
  positive("position_m", position_m), positive("heading_deg", heading_deg), positive("tilt_deg", tilt_deg);
  positive("flir_px", flir_px), positive("ladar_px", ladar_px);
  positive("ladar_calibration_px", ladar_calibration_px), positive("flir_calibration_px", flir_calibration_px);
  positive("doubt_range_term", doubt_range_term), positive("local_ground_m", local_ground_m);
  if (min_range_pixels < 0) throw InputError("<confidence>", "min_range_pixels", "must be >= 0");
}

namespace {

constexpr double kRadToDeg = 180.0 / 3.14159265358979323846;

// The factor from parameter i's own units to the success rule's (see the header).
double display_scale(const Hypothesis& h, int i, double depth) {
  switch (i) {
    case kDheading:
    case kDpitch:
    case kDroll: return kRadToDeg;
    case kFlirDx: return h.thermal ? h.rig.sensor(*h.thermal).pinhole().su / depth : 0;
    case kFlirDy: return h.thermal ? h.rig.sensor(*h.thermal).pinhole().sv / depth : 0;
    case kLadarDx: return h.range ? h.rig.sensor(*h.range).pinhole().su / depth : 0;
    case kLadarDy: return h.range ? h.rig.sensor(*h.range).pinhole().sv / depth : 0;
    default: return 1.0;
  }
}

double hypot3(const MatchParams& s, int a, int b, int c = -1) {
  const auto sq = [&](int i) { return i < 0 || std::isnan(s[i]) ? 0.0 : s[i] * s[i]; };
  return std::sqrt(sq(a) + sq(b) + sq(c));
}

}  // namespace

MatchConfidence assess_match(const MatchError& error, const SearchResult& best, const MatchParamMask& free,
                             const MatchParams& floor_steps, const std::vector<RivalBasin>& rivals,
                             const ConfidenceOptions& o) {
  o.validate();
  MatchConfidence c;
  const Hypothesis& h = error.hypothesis();
  const Hypothesis at_best = h.moved_to(best.params);
  const double depth = at_best.depth_m();
  const double e0 = best.terms.total;
  for (int i = 0; i < kMatchParamCount; ++i) {
    c.sigma[i] = std::numeric_limits<double>::quiet_NaN();
    if (!free[i]) continue;
    const double step = o.probe_floors * floor_steps[i];
    if (!(step > 0)) continue;
    MatchParams plus = best.params, minus = best.params;
    plus[i] += step, minus[i] -= step;
    const double curvature = (error.evaluate(plus).total + error.evaluate(minus).total - 2 * e0) / (step * step);
    c.evaluations += 2;
    const double sigma = curvature > 0 ? std::sqrt(2 * o.noise_total / curvature) : std::numeric_limits<double>::infinity();
    c.sigma[i] = sigma * display_scale(h, i, depth);
  }

  const bool range_used = !std::isnan(best.terms.range);
  if (e0 > o.max_total || (range_used && best.terms.range > o.max_range_term)) {
    c.verdict = MatchVerdict::no_match;
    char b[160];
    std::snprintf(b, sizeof b, "the model explains too little: total %.3f (at most %.3f), range term %.3f (at most %.3f)", e0,
                  o.max_total, range_used ? best.terms.range : 0.0, o.max_range_term);
    c.reason = b;
    return c;
  }
  // Each doubt names its parameters and says why; the reason lists the sources in order.
  std::vector<std::string> flat_names, rival_names, reasons;
  const auto doubt = [&](const char* name, std::vector<std::string>* group) {
    if (group && std::find(group->begin(), group->end(), name) == group->end()) group->push_back(name);
    if (std::find(c.ambiguous_in.begin(), c.ambiguous_in.end(), name) == c.ambiguous_in.end()) c.ambiguous_in.push_back(name);
  };
  // Flat directions: a sigma beyond the success rule's tolerance.
  const auto flat = [&](const char* name, double s, double tol) {
    if (s > tol) doubt(name, &flat_names);
  };
  flat("position", hypot3(c.sigma, kDx, kDy, kDz), o.position_m);
  flat("heading", std::isnan(c.sigma[kDheading]) ? 0 : c.sigma[kDheading], o.heading_deg);
  flat("tilt", hypot3(c.sigma, kDpitch, kDroll), o.tilt_deg);
  flat("flir_offset", hypot3(c.sigma, kFlirDx, kFlirDy), o.flir_px);
  flat("ladar_offset", hypot3(c.sigma, kLadarDx, kLadarDy), o.ladar_px);
  // Rival basins: nearly as good, but elsewhere.
  for (const RivalBasin& r : rivals) {
    if (r.total > e0 + o.rival_margin) continue;
    const PoseErrors d = pose_errors(at_best, h.rig_at(r.params));
    const auto differs = [&](const char* name, double v, double tol) {
      if (v > tol) doubt(name, &rival_names);
    };
    differs("position", d.position_m, o.position_m);
    differs("heading", d.heading_deg, o.heading_deg);
    differs("tilt", d.tilt_deg, o.tilt_deg);
    differs("flir_offset", d.flir_px, o.flir_px);
    differs("ladar_offset", d.ladar_px, o.ladar_px);
  }
  const auto joined = [](const std::vector<std::string>& v) {
    std::string out;
    for (const std::string& n : v) out += (out.empty() ? "" : ", ") + n;
    return out;
  };
  if (!flat_names.empty()) reasons.push_back("the error is flat in: " + joined(flat_names));
  if (!rival_names.empty()) reasons.push_back("another basin nearly as good in: " + joined(rival_names));
  // Thin evidence: too few range pixels to tell a minimum from the objective's bias.
  if (range_used && best.terms.range_pixels < o.min_range_pixels) {
    doubt("position", nullptr), doubt("heading", nullptr);
    reasons.push_back(std::to_string(best.terms.range_pixels) + " LADAR pixels on the model (at least " +
                      std::to_string(o.min_range_pixels) + ")");
  }
  // A poor fit to the range data: on benchmark seeds 1 and 2 no result within the
  // success rule had a range term above 0.28.
  if (range_used && best.terms.range > o.doubt_range_term) {
    doubt("position", nullptr);
    char b[128];
    std::snprintf(b, sizeof b, "the model explains the range data poorly: range term %.3f (at most %.3f)", best.terms.range,
                  o.doubt_range_term);
    reasons.push_back(b);
  }
  // An offset far from the rig's calibration: the minimum traded it for the pose.
  const auto offset_moved = [&](int ix, int iy, double allowed, const char* name) {
    if (!free[ix] && !free[iy]) return;
    const double moved = std::hypot(best.params[ix] * display_scale(h, ix, depth), best.params[iy] * display_scale(h, iy, depth));
    if (!(moved > allowed)) return;
    doubt(name, nullptr);
    char b[160];
    std::snprintf(b, sizeof b, "%s moved %.2f px from the rig's calibration (at most %.2f)", name, moved, allowed);
    reasons.push_back(b);
  };
  offset_moved(kLadarDx, kLadarDy, o.ladar_calibration_px, "ladar_offset");
  offset_moved(kFlirDx, kFlirDy, o.flir_calibration_px, "flir_offset");
  if (c.ambiguous_in.empty()) {
    c.reason = "one basin, curved in every parameter";
    return c;
  }
  c.verdict = MatchVerdict::ambiguous;
  for (const std::string& r : reasons) c.reason += (c.reason.empty() ? "" : "; ") + r;
  return c;
}

void add_ground_tilt(MatchConfidence& c, const GroundPlane& g, std::array<bool, 2> taken, const ConfidenceOptions& o) {
  const double inf = std::numeric_limits<double>::infinity();
  const double sa = taken[0] ? g.sigma_along_deg : inf, sc = taken[1] ? g.sigma_across_deg : inf;
  // Slope covariance in the model's x-z plane: sa^2 t t^T + sc^2 n n^T (t toward the
  // sensor, n across); pitch tilts the up axis along x, roll along z.
  const Eigen::Vector2d& t = g.toward_sensor;
  const auto axis_sigma = [&](int k) {
    const double tk = t(k), nk = k == 0 ? -t(1) : t(0);
    const double a = tk == 0 ? 0.0 : sa * sa * tk * tk, b = nk == 0 ? 0.0 : sc * sc * nk * nk;
    return std::sqrt(a + b);
  };
  c.sigma[kDpitch] = axis_sigma(0);
  c.sigma[kDroll] = axis_sigma(1);
  if (c.verdict == MatchVerdict::no_match) return;
  const bool along_far = taken[0] && g.annulus_along_m > o.local_ground_m;
  const bool across_far = taken[1] && g.annulus_across_m > o.local_ground_m;
  const bool doubted = !taken[0] || !taken[1] || std::max(sa, sc) > o.tilt_deg || along_far || across_far;
  if (!doubted || std::find(c.ambiguous_in.begin(), c.ambiguous_in.end(), "tilt") != c.ambiguous_in.end()) return;
  c.ambiguous_in.push_back("tilt");
  std::string why;
  if (!taken[0] || !taken[1]) {
    why = std::string("the ground fit did not measure the slope ") + (!taken[0] ? "along" : "across") + " the line of sight";
  } else if (std::max(sa, sc) > o.tilt_deg) {
    why = "the ground fit's slope is uncertain";
  } else {
    char buf[160];
    std::snprintf(buf, sizeof buf, "the slope %s the line of sight was measured only on ground out to %.0f m from the object",
                  along_far ? "along" : "across", along_far ? g.annulus_along_m : g.annulus_across_m);
    why = buf;
  }
  if (c.verdict == MatchVerdict::matched) {
    c.verdict = MatchVerdict::ambiguous;
    c.reason = "tilt: " + why;
  } else {
    c.reason += "; tilt: " + why;
  }
}

}  // namespace mv
