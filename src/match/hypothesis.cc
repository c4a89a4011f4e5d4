#include "match/hypothesis.h"

#include <cmath>
#include <numbers>

#include "geometry/error.h"

namespace mv {

namespace {
constexpr const char* kNames[kMatchParamCount] = {"dx",      "dy",      "dz",       "dheading",
                                                  "dpitch",  "droll",   "flir_dx",  "flir_dy",
                                                  "ladar_dx", "ladar_dy", "color_su_scale", "color_sv_scale"};
}  // namespace

const char* match_param_name(int param) {
  if (param < 0 || param >= kMatchParamCount) return "?";
  return kNames[param];
}

std::optional<int> match_param_from_name(const std::string& name) {
  for (int i = 0; i < kMatchParamCount; ++i)
    if (name == kNames[i]) return i;
  return std::nullopt;
}

MatchParamMask default_free_params() {
  MatchParamMask m{};
  for (int i = 0; i <= kLadarDy; ++i) m[i] = true;
  return m;
}

MatchParamMask pose_only_params() {
  MatchParamMask m{};
  for (int i = 0; i <= kDroll; ++i) m[i] = true;
  return m;
}

Hypothesis Hypothesis::from_rig(const Rig& rig, const Rigid3& world_from_model) {
  Hypothesis h{rig, world_from_model, rig.find_kind(SensorKind::color), rig.find_kind(SensorKind::thermal),
               rig.find_kind(SensorKind::range)};
  return h;
}

Rigid3 Hypothesis::platform_from_model(const MatchParams& p) const {
  const Rigid3 p0 = platform_from_model0();
  const Eigen::Quaterniond r = p0.rotation * rotation_from_heading_pitch_roll(p[kDheading], p[kDpitch], p[kDroll]);
  return {r, p0.translation + Eigen::Vector3d(p[kDx], p[kDy], p[kDz])};
}

Rig Hypothesis::rig_at(const MatchParams& p) const {
  Rig out = rig;
  out.set_platform_from_world(platform_from_model(p) * world_from_model.inverse());
  if (thermal) out.set_xy_offset(*thermal, rig.xy_offset(*thermal) + Eigen::Vector2d(p[kFlirDx], p[kFlirDy]));
  if (range) out.set_xy_offset(*range, rig.xy_offset(*range) + Eigen::Vector2d(p[kLadarDx], p[kLadarDy]));
  if (color && (p[kColorSuScale] != 0 || p[kColorSvScale] != 0)) {
    Pinhole k = rig.sensor(*color).pinhole();
    k.su *= 1 + p[kColorSuScale];
    k.sv *= 1 + p[kColorSvScale];
    out.set_intrinsics(*color, k);
  }
  return out;
}

Hypothesis Hypothesis::moved_to(const MatchParams& p) const {
  Hypothesis h = *this;
  h.rig = rig_at(p);
  return h;
}

namespace {
Eigen::Vector2d offset_px(const Rig& rig, std::size_t sensor, std::size_t reference, double depth_m) {
  const Pinhole& k = rig.sensor(sensor).pinhole();
  const Eigen::Vector2d d = rig.xy_offset(sensor) - rig.xy_offset(reference);
  return {k.su * d.x() / depth_m, k.sv * d.y() / depth_m};
}
}  // namespace

OffsetsPx offsets_in_pixels(const Hypothesis& h, const Rig& rig, double depth_m) {
  OffsetsPx o;
  const std::size_t ref = h.color.value_or(0);
  if (h.thermal) o.flir = offset_px(rig, *h.thermal, ref, depth_m);
  if (h.range) o.ladar = offset_px(rig, *h.range, ref, depth_m);
  return o;
}

PoseErrors pose_errors(const Hypothesis& truth, const Rig& estimate) {
  PoseErrors e;
  const Rigid3 t = truth.platform_from_model0();
  const Rigid3 s = estimate.platform_from_world() * truth.world_from_model;
  e.position_m = (s.translation - t.translation).norm();
  const Eigen::Quaterniond rel = t.rotation.conjugate() * s.rotation;
  e.heading_deg = std::abs(heading_pitch_roll_from_rotation(rel).x()) * 180.0 / std::numbers::pi;
  e.rotation_deg = rotation_angle_between(t.rotation, s.rotation) * 180.0 / std::numbers::pi;
  const Eigen::Vector3d up_true = t.rotation * Eigen::Vector3d::UnitY(), up_est = s.rotation * Eigen::Vector3d::UnitY();
  e.tilt_deg = std::atan2(up_true.cross(up_est).norm(), up_true.dot(up_est)) * 180.0 / std::numbers::pi;
  const double depth = t.translation.z();
  auto err_px = [&](std::size_t i) {
    const Pinhole& k = truth.rig.sensor(i).pinhole();
    const Eigen::Vector2d d = estimate.xy_offset(i) - truth.rig.xy_offset(i);
    const Eigen::Vector2d c =
        truth.color ? Eigen::Vector2d(estimate.xy_offset(*truth.color) - truth.rig.xy_offset(*truth.color))
                    : Eigen::Vector2d::Zero();
    return std::hypot(k.su * (d - c).x() / depth, k.sv * (d - c).y() / depth);
  };
  if (truth.thermal) e.flir_px = err_px(*truth.thermal);
  if (truth.range) e.ladar_px = err_px(*truth.range);
  return e;
}

bool within_success_rule(const PoseErrors& e, bool flir, bool ladar, bool judge_tilt) {
  return e.position_m <= 0.25 && e.heading_deg <= 2.0 && (!judge_tilt || e.tilt_deg <= 1.0) && (!flir || e.flir_px <= 1.0) &&
         (!ladar || e.ladar_px <= 0.5);
}

}  // namespace mv
