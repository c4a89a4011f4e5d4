# The Fort Carson rig of the ModelView paper (Stevens, Beveridge, Goss 1997; Table 1,
# §3.2, §5.2) looking at an armoured personnel carrier. The format is described in
# docs/scene-format.md; `modelview info data/scenes/fort-carson.yaml` prints it.
#
# Frames: world = model frame (origin at the model centre, +y up, +x the vehicle's
# nose, metres); sensor frames +Z along the optical axis, +X right, +Y down.
modelview_scene: 1

rig:
  # The paper's constrained rig (eq 4-6): one rotation and one depth for all sensors,
  # a separate XY offset per sensor.
  mode: constrained
  # The APC 100 m straight ahead, turned 30 deg about its up axis, seen from 5 deg
  # above (sensor/rig.h: standoff_platform_from_world(100, 30 deg, 5 deg)). The
  # quaternion includes the turn from model axes (+y up) to sensor axes (+Y down).
  platform_from_world:
    translation: [0, 0, 100]
    rotation: {quaternion_wxyz: [-0.04213309278308512, 0.9650064789340802, -0.011289528185853222, 0.258572706721188]}

sensors:
  - name: color
    kind: color
    # Table 1: fields of view 0.705 x 0.496 rad (40.4 x 28.4 deg).
    intrinsics: {su: 978, sv: 947, tu: 345.0, tv: 227.8, width: 720, height: 480}
    # The platform frame is the color camera's frame, so no sensor_from_platform.
    # A recorded image would be named here, relative to this file's folder:
    # data: images/color.png

  - name: flir
    kind: thermal
    # Table 1: 0.434 x 0.401 rad (24.9 x 23.0 deg).
    intrinsics: {su: 580, sv: 630, tu: 127.5, tv: 127.5, width: 256, height: 256}
    # 0.25 m to the right of the color camera (sensor_from_platform = minus the
    # sensor's position in the platform frame).
    sensor_from_platform: {translation: [-0.25, 0, 0]}

  - name: ladar
    kind: range
    # Table 1: 0.271 x 0.060 rad (15.5 x 3.4 deg).
    intrinsics: {su: 440, sv: 400, tu: 59.5, tv: 11.5, width: 120, height: 24}
    # 0.20 m to the left of and 0.15 m above the color camera.
    sensor_from_platform: {translation: [0.20, 0.15, 0]}
    # §3.2: range_ft = raw * 1074 / 4095.
    range_units: {encoding: raw_counts, max_range_ft: 1074, max_raw: 4095}

models:
  - name: apc
    source: builtin:apc     # procedural M113-like carrier, true size
    world_from_model: {}    # at the world origin

# The poses a simulation of this scene would use, and recognition should recover.
truth:
  platform_from_world:
    translation: [0, 0, 100]
    rotation: {quaternion_wxyz: [-0.04213309278308512, 0.9650064789340802, -0.011289528185853222, 0.258572706721188]}
  sensor_from_platform:
    flir: {translation: [-0.25, 0, 0]}
    ladar: {translation: [0.20, 0.15, 0]}
  world_from_model:
    - rotation: {heading_pitch_roll_deg: [0, 0, 0]}
match:
  model: apc
  verdict: matched
  reason: "one basin, curved in every parameter"
  sigma:
    dheading: 0.3002350943419488
    dx: 0.014491287204051932
    dy: 0.008479933895397038
    dz: 0.027549874680395665
    flir_dx: 0.38744870805999276
    flir_dy: 0.24711344877788258
    ladar_dx: 0.11693068632580263
    ladar_dy: 0.06997489143298789
  terms:
    color: 0.2405513053086905
    flir: 0.4859128969479227
    range: 0.11812509551083608
    total: 0.19982743071665957
  errors:
    flir_px: 0.34494540939405843
    heading_deg: 0.16958994702683894
    ladar_px: 0.1971068152302101
    position_m: 0.053180151820792936
    tilt_deg: 1.7981535313242691
