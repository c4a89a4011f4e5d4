modelview_scene: 1
rig: &r {platform_from_world: &p {translation: [0.1, -0.2, 0]}}
sensors:
  - &s {name: a, kind: color, intrinsics: &i {su: 10, sv: 10, tu: 1, tv: 1, width: 3, height: 3}}
  - {name: b, kind: thermal, intrinsics: *i, sensor_from_platform: *p}
truth: {platform_from_world: *p, sensor_from_platform: {a: *p, b: {}}}
