modelview_scene: 1
rig: {platform_from_world: {translation: [0, 0, [1]]}}
sensors: []
