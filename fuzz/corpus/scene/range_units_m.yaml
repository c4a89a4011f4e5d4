modelview_scene: 1
rig:
  mode: constrained
  platform_from_world:
    translation: [0, 0, 100]
    rotation: {quaternion_wxyz: [-0.04213309278308512, 0.9650064789340802, -0.011289528185853222, 0.258572706721188]}
sensors:
  - {name: ladar, kind: range, intrinsics: {su: 440, sv: 400, tu: 59.5, tv: 11.5, width: 120, height: 24},
     sensor_from_platform: {translation: [0.2, 0.15, 0]}, range_units: {max_range_m: 300, max_raw: 65535}}
  - {name: flir, kind: thermal, intrinsics: {su: 580, sv: 630, tu: 127.5, tv: 127.5, width: 256, height: 256}}
models:
  - {name: a, source: "builtin:apc"}
  - {name: b, source: "builtin:truck", world_from_model: {translation: [10, 0, 0]}}
