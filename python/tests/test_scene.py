"""Scenes and the coupled rig (eq 3-7), models and their views."""

import os

import numpy as np
import pytest

import modelview as mv


def test_setting_one_sensors_pose_keeps_every_sensor_to_sensor_transform():
    scene = mv.default_scene()
    rig = scene.rig()
    assert rig.sensor_names == ["color", "flir", "ladar"]
    before = rig.sensor_from_sensor("flir", "ladar").matrix
    # Eq 3: sensor_from_world = sensor_from_platform * platform_from_world.
    np.testing.assert_allclose(rig.sensor_from_world("flir").matrix,
                               rig.sensor("flir").sensor_from_platform.matrix @ rig.platform_from_world.matrix, atol=1e-12)
    target = mv.Rigid3.from_heading_pitch_roll(0.2, translation=[0.3, -0.1, 80.0])
    rig.set_sensor_from_world("ladar", target)
    np.testing.assert_allclose(rig.sensor_from_world("ladar").matrix, target.matrix, atol=1e-12)
    np.testing.assert_allclose(rig.sensor_from_sensor("flir", "ladar").matrix, before, atol=1e-12)
    # Constrained rig: sensor to sensor is the XY offset difference (eq 5-6).
    d = rig.xy_offset("flir") - rig.xy_offset("ladar")
    np.testing.assert_allclose(rig.sensor_from_sensor("flir", "ladar").translation, [d[0], d[1], 0], atol=1e-12)
    rig.set_xy_offset("flir", [-0.4, 0.05])
    scene.set_rig(rig)
    again = scene.rig()
    np.testing.assert_allclose(again.xy_offset("flir"), [-0.4, 0.05])
    np.testing.assert_allclose(again.sensor_from_world("ladar").matrix, target.matrix, atol=1e-12)
    with pytest.raises(mv.InputError, match="the rig has 0 sensors, the scene 3"):
        scene.set_rig(mv.Rig())
    with pytest.raises(mv.InputError, match="no sensor 'lidar'"):
        rig.sensor_from_world("lidar")
    with pytest.raises(IndexError):
        rig.sensor_from_world(7)


def test_a_scene_built_from_parts_saves_and_loads_back_equal(tmp_path):
    scene = mv.Scene()
    cam = mv.Pinhole(su=700, sv=700, tu=319.5, tv=239.5, width=640, height=480)
    scene.add_sensor(mv.RigSensor("cam", mv.SensorKind.color, cam))
    scene.add_sensor(mv.RigSensor("ir", mv.SensorKind.thermal,
                                  mv.Pinhole(su=300, sv=300, tu=127.5, tv=127.5, width=256, height=256),
                                  mv.Rigid3(None, [-0.2, 0.0, 0.0])))
    scene.add_model("apc", "builtin:apc", mv.Rigid3.from_heading_pitch_roll(0.5))
    scene.platform_from_world = mv.standoff_platform_from_world(60.0, 0.5)
    path = tmp_path / "built.yaml"
    scene.save(str(path))
    back = mv.Scene.load(str(path))
    assert back.sensor_names == ["cam", "ir"]
    assert back.models[0].source == "builtin:apc"
    assert back.platform_from_world.is_approx(scene.platform_from_world, 1e-12)
    assert back.models[0].world_from_model.is_approx(scene.models[0].world_from_model, 1e-12)
    assert back.to_yaml() == mv.Scene.parse(scene.to_yaml(), str(path)).to_yaml()
    with pytest.raises(mv.InputError, match="already"):
        scene.add_model("apc", "builtin:tank")
    with pytest.raises(mv.InputError):  # a constrained rig's mounting must be an XY translation
        scene.add_sensor(mv.RigSensor("tilted", mv.SensorKind.color, cam, mv.Rigid3.from_heading_pitch_roll(0.3)))
    assert scene.sensor_names == ["cam", "ir"]  # the refused sensor was not added


def test_a_bad_scene_file_raises_input_error_naming_the_file_and_key(tmp_path):
    path = tmp_path / "bad.yaml"
    text = mv.default_scene().to_yaml().replace("su: ", "su: -", 1)
    path.write_text(text)
    with pytest.raises(mv.InputError) as e:
        mv.Scene.load(str(path))
    assert isinstance(e.value, ValueError)
    assert e.value.file == str(path) and str(path) in str(e.value)
    assert "su" in e.value.key
    missing = tmp_path / "missing.yaml"
    with pytest.raises(ValueError, match="missing.yaml"):
        mv.Scene.load(str(missing))


def test_builtin_model_arrays_are_views_with_the_bounds_they_imply():
    apc = mv.builtin_model("apc")
    v = apc.vertices
    assert v.shape[1] == 3 and v.dtype == np.float64
    assert not v.flags.owndata and not v.flags.writeable
    np.testing.assert_allclose(v.min(axis=0), apc.bbox_min)
    np.testing.assert_allclose(v.max(axis=0), apc.bbox_max)
    e = apc.edges
    assert e.shape[1] == 2 and e.min() >= 0 and e.max() < len(v)
    faces = apc.edge_faces
    assert faces.max() < apc.face_count and (faces[:, 0] >= 0).all()
    tris = apc.triangles
    assert tris.shape == (apc.triangle_count, 4)
    # Each triangle's normal by the cross product agrees with its face's normal.
    p = v[tris[:, :3]]
    n = np.cross(p[:, 1] - p[:, 0], p[:, 2] - p[:, 0])
    n /= np.linalg.norm(n, axis=1, keepdims=True)
    assert (np.einsum("ij,ij->i", n, apc.face_normals[tris[:, 3]]) > 0.999).mean() > 0.99
    assert {s["name"] for s in apc.surfaces} >= {"hull"}
    del apc
    assert np.isfinite(v).all()  # the view keeps the model alive
    with pytest.raises(mv.InputError, match="apc"):
        mv.builtin_model("no-such-vehicle")


def test_a_reduced_model_has_fewer_faces_and_the_same_extent():
    tank = mv.builtin_model("tank")
    reduced, report = mv.reduce_model(tank, footprint_m=0.3)
    assert report["faces_after"] == reduced.face_count <= report["faces_before"] == tank.face_count
    np.testing.assert_allclose(reduced.size, tank.size, atol=0.3)
    with pytest.raises(mv.InputError):
        mv.reduce_model(tank, footprint_m=-1)


def test_shared_meshes_load_in_metres(shared_dir):
    meshes = sorted(p for p in (shared_dir / "data").rglob("*") if p.suffix.lower() in (".obj", ".stl", ".ply", ".glb"))
    if not meshes:
        pytest.skip("no shared meshes")
    model = mv.load_model(str(meshes[0]), recentre=True)
    assert model.face_count > 0
    assert 0.5 < max(model.size) < 30  # a vehicle, metres
    np.testing.assert_allclose((model.bbox_min + model.bbox_max) / 2, 0, atol=1e-6)


def test_scene_data_views_share_the_loaded_buffers(tmp_path, frame):
    frame.write(str(tmp_path / "f"))
    scene = mv.Scene.load(str(tmp_path / "f" / "scene.yaml"))
    data = mv.load_scene_data(scene)
    img = data.images["color"]
    assert img.shape == (480, 720, 3) and img.ctypes.data == data.image_address("color")
    assert data.images["color"].ctypes.data == img.ctypes.data  # no copy on each access
    np.testing.assert_array_equal(img, frame.color)  # the PNG holds the frame's pixels
    r = data.ranges["ladar"]
    assert r.shape == (24, 120) and r.dtype == np.float32
    ok = np.isfinite(frame.range_m)
    assert np.abs(r[ok] - frame.range_m[ok]).max() < 0.01  # 16-bit raw counts: 8 cm steps at most
    assert len(data.models) == 1 and data.models[0].name
    assert os.path.samefile(scene.data_file("color"), tmp_path / "f" / "color.png")


BRLCAD_DB = """title {two parts}
units mm
put {hull.s} arb8 V1 {0 0 0} V2 {4000 0 0} V3 {4000 2000 0} V4 {0 2000 0} V5 {0 0 1000} V6 {4000 0 1000} V7 {4000 2000 1000} V8 {0 2000 1000}
put {wheel.s} tor V {1000 -100 400} H {0 1 0} r_a 300 r_h 100
put {hull.r} comb region yes tree {l hull.s}
attr set {hull.r} {region} {R} {region_id} {1001} {rgb} {255/0/0}
put {wheel.r} comb region yes tree {l wheel.s}
put {vehicle} comb region no tree {u {l hull.r} {l wheel.r}}
"""


def test_a_brlcad_database_loads_its_regions_as_parts_in_metres(tmp_path):
    path = tmp_path / "two.asc"
    path.write_text(BRLCAD_DB)
    model = mv.load_model(str(path), object="vehicle", cache_dir="")
    names = [s["name"] for s in model.surfaces]
    assert "hull.r" in names and "wheel.r" in names
    hull = model.surfaces[names.index("hull.r")]
    assert hull["albedo"][0] > 0.9 and hull["albedo"][1] < 0.05  # rgb 255/0/0
    # BRL-CAD is +z up, mm: the 4000 x 2000 x 1000 mm box is 4 m long and 1 m high in the model frame (+y up).
    assert model.size[0] == pytest.approx(4.0, abs=1e-6)
    assert model.size[1] == pytest.approx(1.0, abs=1e-6)
    # The torus (axis +y, centre at y = -100 mm, tube radius 100 mm) reaches y = -200 mm: 2.2 m across.
    assert model.size[2] == pytest.approx(2.2, abs=0.01)
    with pytest.raises(mv.InputError, match="nothing"):
        mv.load_model(str(path), object="nothing", cache_dir="")


def test_saving_never_replaces_a_file_the_scene_reads(tmp_path, frame):
    frame.write(str(tmp_path / "f"))
    path = tmp_path / "f" / "scene.yaml"
    scene = mv.Scene.load(str(path))
    png = tmp_path / "f" / "color.png"
    before = png.read_bytes()
    with pytest.raises(mv.InputError, match="color.png"):
        scene.save(str(png))
    assert png.read_bytes() == before
    text = path.read_text()
    with pytest.raises(mv.InputError, match="scene.yaml"):
        scene.save(str(path))
    assert path.read_text() == text
    scene.save(str(path), overwrite_scene_file=True)  # an edit in place, asked for
    assert mv.Scene.load(str(path)).to_yaml() == scene.to_yaml()
    result = mv.match(scene, {"init": "truth"})
    with pytest.raises(mv.InputError, match="scene.yaml"):
        result.save(str(path))
    result.save(str(tmp_path / "result.yaml"))
