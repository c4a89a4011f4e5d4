#include "sensor/rig.h"

#include <cmath>

#include "geometry/error.h"
#include "geometry/fort_carson.h"

namespace mv {
namespace {

constexpr const char* kRigFile = "<rig>";
// Mountings read from files or composed in floating point are only nearly pure
// translations; anything closer than this is treated as exact.
constexpr double kPureTranslationTol = 1e-9;

double angle_from_identity(const Eigen::Quaterniond& q) {
  return rotation_angle_between(q, Eigen::Quaterniond::Identity());
}

Rigid3 snapped_to_xy_translation(const Rigid3& t) {
  return Rigid3::from_translation({t.translation.x(), t.translation.y(), 0.0});
}

}  // namespace

const char* to_string(SensorKind k) {
  switch (k) {
    case SensorKind::color: return "color";
    case SensorKind::thermal: return "thermal";
    case SensorKind::range: return "range";
  }
  return "unknown";
}

std::optional<SensorKind> sensor_kind_from_string(std::string_view s) {
  if (s == "color") return SensorKind::color;
  if (s == "thermal") return SensorKind::thermal;
  if (s == "range") return SensorKind::range;
  return std::nullopt;
}

const char* to_string(RigMode m) {
  switch (m) {
    case RigMode::constrained: return "constrained";
    case RigMode::full: return "full";
  }
  return "unknown";
}

std::optional<RigMode> rig_mode_from_string(std::string_view s) {
  if (s == "constrained") return RigMode::constrained;
  if (s == "full") return RigMode::full;
  return std::nullopt;
}

namespace {
// The scene file's key for a model (docs/scene-format.md), for messages.
const char* scene_key_of(const SensorModel& m) {
  return std::holds_alternative<Pinhole>(m) ? ".intrinsics" : std::holds_alternative<SpinningLidar>(m) ? ".lidar" : ".points";
}
}  // namespace

void Rig::check_mounting(const RigSensor& s) const {
  const std::string key = s.name + ".sensor_from_platform";
  if (!s.sensor_from_platform.is_finite()) throw InputError(kRigFile, key, "transform is not finite");
  if (mode_ != RigMode::constrained) return;
  if (!s.is_pinhole())
    throw InputError(kRigFile, s.name, std::string("constrained rig: a ") + model_name(s.model) +
                                           " does not share the cameras' image plane; use a full rig (rig.mode: full)");
  if (angle_from_identity(s.sensor_from_platform.rotation) > kPureTranslationTol)
    throw InputError(kRigFile, key, "constrained rig: mounting must not rotate the sensor (paper eq 4: common rotation)");
  if (std::abs(s.sensor_from_platform.translation.z()) > kPureTranslationTol)
    throw InputError(kRigFile, key, "constrained rig: mounting must not translate in Z (paper eq 4: common depth)");
}

std::size_t Rig::add_sensor(RigSensor sensor) {
  if (sensor.name.empty()) throw InputError(kRigFile, "name", "sensor name is empty");
  if (find(sensor.name)) throw InputError(kRigFile, sensor.name, "duplicate sensor name");
  validate(sensor.model, kRigFile, sensor.name + scene_key_of(sensor.model));
  check_mounting(sensor);
  if (mode_ == RigMode::constrained) sensor.sensor_from_platform = snapped_to_xy_translation(sensor.sensor_from_platform);
  sensors_.push_back(std::move(sensor));
  return sensors_.size() - 1;
}

std::optional<std::size_t> Rig::find(std::string_view name) const {
  for (std::size_t i = 0; i < sensors_.size(); ++i)
    if (sensors_[i].name == name) return i;
  return std::nullopt;
}

std::optional<std::size_t> Rig::find_kind(SensorKind kind) const {
  for (std::size_t i = 0; i < sensors_.size(); ++i)
    if (sensors_[i].kind == kind) return i;
  return std::nullopt;
}

void Rig::set_platform_from_world(const Rigid3& platform_from_world) {
  if (!platform_from_world.is_finite()) throw InputError(kRigFile, "platform_from_world", "transform is not finite");
  platform_from_world_ = platform_from_world;
}

Rigid3 Rig::sensor_from_world(std::size_t i) const {
  return sensors_.at(i).sensor_from_platform * platform_from_world_;
}

void Rig::set_sensor_from_world(std::size_t i, const Rigid3& sensor_from_world) {
  const RigSensor& s = sensors_.at(i);
  if (!sensor_from_world.is_finite())
    throw InputError(kRigFile, s.name + ".sensor_from_world", "transform is not finite");
  // Moving the platform rather than the mounting is what keeps every
  // sensor-to-sensor transform (and so every other sensor's offset) as it was.
  platform_from_world_ = s.sensor_from_platform.inverse() * sensor_from_world;
}

Rigid3 Rig::sensor_from_sensor(std::size_t b, std::size_t a) const {
  return sensors_.at(b).sensor_from_platform * sensors_.at(a).sensor_from_platform.inverse();
}

void Rig::set_sensor_from_platform(std::size_t i, const Rigid3& sensor_from_platform) {
  RigSensor candidate = sensors_.at(i);
  candidate.sensor_from_platform = sensor_from_platform;
  check_mounting(candidate);
  sensors_[i].sensor_from_platform =
      mode_ == RigMode::constrained ? snapped_to_xy_translation(sensor_from_platform) : sensor_from_platform;
}

Eigen::Vector2d Rig::xy_offset(std::size_t i) const {
  return sensors_.at(i).sensor_from_platform.translation.head<2>();
}

void Rig::set_xy_offset(std::size_t i, const Eigen::Vector2d& xy) {
  RigSensor& s = sensors_.at(i);
  if (!xy.allFinite()) throw InputError(kRigFile, s.name + ".xy_offset", "offset is not finite");
  s.sensor_from_platform.translation.head<2>() = xy;
}

void Rig::set_intrinsics(std::size_t i, const Pinhole& k) { set_model(i, k); }

void Rig::set_model(std::size_t i, const SensorModel& model) {
  RigSensor candidate = sensors_.at(i);
  candidate.model = model;
  validate(model, kRigFile, candidate.name + scene_key_of(model));
  check_mounting(candidate);
  sensors_.at(i).model = model;
}

const Pinhole& RigSensor::pinhole() const {
  if (const Pinhole* k = std::get_if<Pinhole>(&model)) return *k;
  throw InputError(kRigFile, name,
                   std::string("is a ") + model_name(model) + ", and this works on pinhole sensors only (docs/recordings.md)");
}

Rigid3 standoff_platform_from_world(double range_m, double heading, double depression, double pitch, double roll) {
  if (!std::isfinite(range_m) || range_m <= 0)
    throw InputError("<standoff>", "range_m", "range must be finite and positive, got " + std::to_string(range_m));
  if (!std::isfinite(heading) || !std::isfinite(depression) || !std::isfinite(pitch) || !std::isfinite(roll))
    throw InputError("<standoff>", "angles", "heading, depression, pitch and roll must be finite");
  // Model axes (x nose, y up, z right) to level-sensor axes (X right, Y down, Z forward).
  Eigen::Matrix3d level_from_model;
  level_from_model << 1, 0, 0,
                      0, -1, 0,
                      0, 0, -1;
  // Tilting the optical axis down by d is, seen from the sensor, the world turning
  // up by d about +X: world up (0,-1,0) becomes (0,-cos d,-sin d).
  const Eigen::Quaterniond tilt(Eigen::AngleAxisd(depression, Eigen::Vector3d::UnitX()));
  const Eigen::Quaterniond r =
      tilt * Eigen::Quaterniond(level_from_model) * rotation_from_heading_pitch_roll(heading, pitch, roll);
  return {r, Eigen::Vector3d(0, 0, range_m)};
}

Rig fort_carson_rig() {
  Rig rig(RigMode::constrained);
  rig.add_sensor({"color", SensorKind::color, fort_carson::color(), Rigid3::identity()});
  rig.add_sensor({"flir", SensorKind::thermal, fort_carson::flir(), Rigid3::from_translation({-0.25, 0.0, 0.0})});
  rig.add_sensor({"ladar", SensorKind::range, fort_carson::ladar(), Rigid3::from_translation({0.20, 0.15, 0.0})});
  return rig;
}

}  // namespace mv
