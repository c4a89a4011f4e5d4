modelview_scene: 1
rig: {platform_from_world: {}}
sensors:
  - {name: c, kind: color, intrinsics: {su: 1, sv: 1, tu: 0, tv: 0, width: 1, height: 1}}
  - {name: c, kind: thermal, intrinsics: {su: 1, sv: 1, tu: 0, tv: 0, width: 1, height: 1}}
