modelview_scene: 1
rig: {platform_from_world: {translation: [1e308, -1e308, .inf]}}
sensors: [{name: c, kind: color, intrinsics: {su: 1e-320, sv: 1e300, tu: nan, tv: 0, width: 2147483648, height: -1}}]
