// sensor/rig.h
// The rig: the network of coupled transforms between the model (world) frame W,
// a platform frame P and each sensor's frame (color C, FLIR F, LADAR L, ...),
// paper §5.2, eq 3-7.
//
//   x_in_sensor   = sensor_from_platform * x_in_platform
//   x_in_platform = platform_from_world  * x_in_world
//   sensor_from_world = sensor_from_platform * platform_from_world        (eq 3)
//
// Constrained mode (the paper's, and the default): every sensor_from_platform is a
// pure translation in the common XY image plane (T_{W,A} of eq 4, Tz = 0), so all
// sensors share the rotation R_W and the depth T_z of platform_from_world, and any
// sensor-to-sensor transform is a pure XY translation (eq 5-6).
//   M_{W,A} = T_{W,A} T_W R_W, with T_W = platform_from_world.translation and
//   R_W = platform_from_world.rotation. (The paper's T_W carries depth only; here it
//   may also carry a common XY shift, which is the same family of transforms: the
//   common XY part is simply shared by every sensor rather than split among them.)
// Full mode: sensor_from_platform is any rigid transform (KITTI-like rigs).
//
// Setting any sensor_from_world (set_sensor_from_world) moves the platform so that
// every sensor-to-sensor transform stays as it was: the coupled network of §5.2.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "geometry/pinhole.h"
#include "geometry/sensor_model.h"
#include "geometry/rigid3.h"

namespace mv {

enum class SensorKind { color, thermal, range };
const char* to_string(SensorKind k);
std::optional<SensorKind> sensor_kind_from_string(std::string_view s);

enum class RigMode { constrained, full };
const char* to_string(RigMode m);
std::optional<RigMode> rig_mode_from_string(std::string_view s);

struct RigSensor {
  std::string name;  // unique within the rig: "color", "flir", "ladar"
  SensorKind kind = SensorKind::color;
  // How it images the world (geometry/sensor_model.h): a pinhole, or for a range
  // sensor a spinning lidar or unordered points. sensor_from_platform maps into the
  // model's own frame.
  SensorModel model = Pinhole{};
  Rigid3 sensor_from_platform;

  bool is_pinhole() const { return std::holds_alternative<Pinhole>(model); }
  // The pinhole model, for what works on pinhole images only; throws
  // InputError("<rig>", name, "is a spinning lidar ...") for another model.
  const Pinhole& pinhole() const;
  Pinhole& pinhole() { return const_cast<Pinhole&>(std::as_const(*this).pinhole()); }
};

class Rig {
 public:
  explicit Rig(RigMode mode = RigMode::constrained) : mode_(mode) {}

  RigMode mode() const { return mode_; }
  // Adds a sensor; returns its index. Throws InputError("<rig>", name, ...) for a
  // duplicate name, an invalid model, or (constrained mode) a sensor_from_platform
  // that is not a pure XY translation or a sensor that is not a pinhole (the
  // constrained rig's sensors share one image plane).
  std::size_t add_sensor(RigSensor sensor);
  const std::vector<RigSensor>& sensors() const { return sensors_; }
  const RigSensor& sensor(std::size_t i) const { return sensors_.at(i); }
  std::optional<std::size_t> find(std::string_view name) const;
  // The first sensor of a kind, if any.
  std::optional<std::size_t> find_kind(SensorKind kind) const;

  // The object's pose relative to the platform: R_W and T_W of eq 4.
  const Rigid3& platform_from_world() const { return platform_from_world_; }
  // Throws InputError("<rig>", "platform_from_world", ...) if the transform is not finite.
  void set_platform_from_world(const Rigid3& platform_from_world);

  // M_{W,A} (eq 3-4).
  Rigid3 sensor_from_world(std::size_t i) const;
  // Sets M_{W,A} for sensor i and updates every other sensor_from_world so the
  // sensor-to-sensor transforms are unchanged. In constrained mode the sensor's own
  // XY offset is kept and the platform moves. Throws InputError if the transform is
  // not finite.
  void set_sensor_from_world(std::size_t i, const Rigid3& sensor_from_world);

  // M_{A,B}: b_from_a between two sensors (eq 5-6; a pure XY translation in
  // constrained mode, by xy_offset(b) - xy_offset(a) metres). The paper's eq 6,
  // T_{A,B} = T_{W,A} - T_{W,B}, is sensor_from_sensor(A, B), the map from B's frame
  // into A's.
  Rigid3 sensor_from_sensor(std::size_t b, std::size_t a) const;
  // Replaces one sensor's mounting. Constrained mode: must be a pure XY translation
  // (rotation within 1e-9 rad of identity, |z| <= 1e-9 m; it is stored snapped to an
  // exact XY translation so eq 5-6 hold exactly). Throws InputError as add_sensor.
  void set_sensor_from_platform(std::size_t i, const Rigid3& sensor_from_platform);
  // Constrained-mode convenience: the XY offset T_{A,x}, T_{A,y} (metres), i.e. the
  // x and y of sensor_from_platform.translation (in full mode too; there setting it
  // leaves the mounting's rotation and z alone). The sensor sits at -xy in the platform.
  Eigen::Vector2d xy_offset(std::size_t i) const;
  void set_xy_offset(std::size_t i, const Eigen::Vector2d& xy);
  // Replace one sensor's intrinsics (calibration refinement, §5.3). Validated.
  void set_intrinsics(std::size_t i, const Pinhole& k);
  // Replace one sensor's model (a full rig's sensors may be of any model). Validated.
  void set_model(std::size_t i, const SensorModel& model);

 private:
  void check_mounting(const RigSensor& s) const;

  RigMode mode_;
  std::vector<RigSensor> sensors_;
  Rigid3 platform_from_world_;
};

// The model's pose for a level sensor platform viewing it from `range_m` metres
// straight ahead (the model origin on the platform's optical axis at depth range_m):
// model +x (nose) points to the sensor's +X (right) at heading 0, model +y (up) to
// sensor -Y, so model +z (the vehicle's right side) faces the sensor. `heading`
// turns the model about its own +y (radians, see rotation_from_heading_pitch_roll;
// heading pi/2 points the nose away from the sensor, along +Z), and pitch/roll follow
// it. `depression` (radians, >= 0 looks down) tilts the platform down by that angle
// about its +X, so the platform sits range_m sin(depression) above the model origin
// and the object stays at the optical centre, (0, 0, range_m) in the platform frame.
// Throws InputError("<standoff>", ...) unless range_m is finite and positive and the
// angles are finite.
Rigid3 standoff_platform_from_world(double range_m, double heading, double depression = 0,
                                    double pitch = 0, double roll = 0);

// The Fort Carson rig (paper §3.2, §5.1, Table 1), constrained mode, sensors in this
// order: "color" (color), "flir" (thermal), "ladar" (range) with the fort_carson
// presets. The platform frame is the color camera's frame. The sensors sat as close
// together as practical and level (§5.1); the paper gives no measured offsets, so
// these are chosen: the FLIR 0.25 m right of the color camera, the LADAR 0.20 m left
// of and 0.15 m above it. As sensor_from_platform translations (= minus the sensor's
// position in the platform frame; +X right, +Y down): color (0, 0), flir (-0.25, 0),
// ladar (0.20, 0.15). platform_from_world starts at identity.
Rig fort_carson_rig();

}  // namespace mv
