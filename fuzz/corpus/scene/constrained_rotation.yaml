modelview_scene: 1
rig: {mode: constrained, platform_from_world: {}}
sensors:
  - {name: c, kind: color, intrinsics: {su: 1, sv: 1, tu: 0, tv: 0, width: 1, height: 1},
     sensor_from_platform: {translation: [0, 0, 1], rotation: {heading_pitch_roll_deg: [10, 0, 0]}}}
