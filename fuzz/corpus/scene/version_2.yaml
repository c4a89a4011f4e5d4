modelview_scene: 2
