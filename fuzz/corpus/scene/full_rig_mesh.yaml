modelview_scene: 1
rig:
  mode: full
  platform_from_world: {translation: [1, -2, 50], rotation: {heading_pitch_roll_deg: [30, -5, 2]}}
sensors:
  - name: cam
    kind: color
    intrinsics: {su: 700, sv: 700, tu: 319.5, tv: 239.5, width: 640, height: 480,
                 distortion: {k1: -0.1, k2: 0.01, p1: 0.001, p2: -0.001, k3: 0}}
    data: frames/0001.png
  - name: ir
    kind: thermal
    intrinsics: {su: 400, sv: 400, tu: 159.5, tv: 119.5, width: 320, height: 240}
    sensor_from_platform: {translation: [0.1, 0, 0.05], rotation: {heading_pitch_roll_deg: [1, 2, 3]}}
  - name: lidar
    kind: range
    intrinsics: {su: 200, sv: 200, tu: 63.5, tv: 15.5, width: 128, height: 32}
    sensor_from_platform: {rotation: {quaternion_wxyz: [1, 0, 0, 0]}}
    range_units: {encoding: millimetres}
models:
  - name: truck
    source: meshes/truck.obj
    up: "+z"
    forward: "-y"
    metres_per_unit: 0.0254
    merge_angle_deg: 2.5
    coplanar_tolerance_m: 0.002
    weld_tolerance_m: 0
    world_from_model: {translation: [3, 0, 0]}
  - name: tank
    source: builtin:tank
truth:
  platform_from_world: {translation: [1, -2, 51]}
  sensor_from_platform:
    ir: {translation: [0.11, 0, 0.05]}
  world_from_model:
    - {}
    - rotation: {heading_pitch_roll_deg: [90, 0, 0]}
