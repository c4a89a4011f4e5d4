# A ModelView model library (docs/scene-format.md, "Model libraries"): one model per
# vehicle class, for `modelview import kitti|nuscenes --library data/model-library.yaml`.
# Each labelled box's model is the entry named after its class (else "vehicle"), scaled
# per axis to the box. Sources are relative to this file: Project Chrono's body meshes
# in ../shared/data (BSD-3-Clause; x forward, y left, z up; bodies without wheels).
modelview_models: 1
models:
  - name: car
    source: ../../shared/data/chrono-vehicle-meshes/sedan/sedan_chassis_vis.obj
    up: "+z"
    forward: "+x"
  - name: van
    source: ../../shared/data/chrono-vehicle-meshes/VW_microbus/van_chassis.obj
    up: "+z"
    forward: "+x"
  - name: bus  # a bus is a long van
    source: ../../shared/data/chrono-vehicle-meshes/VW_microbus/van_chassis.obj
    up: "+z"
    forward: "+x"
  - name: vehicle  # trucks, trams, trailers, construction vehicles
    source: ../../shared/data/chrono-vehicle-meshes/MAN_Kat1/meshes/MAN_5t_chassis.obj
    up: "+z"
    forward: "+x"
