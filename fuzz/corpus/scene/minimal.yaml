modelview_scene: 1
rig: {platform_from_world: {translation: [0, 0, 20]}}
sensors: [{name: c, kind: color, intrinsics: {su: 100, sv: 100, tu: 31.5, tv: 23.5, width: 64, height: 48}}]
