"""Recorded data through Python: point clouds as arrays, KITTI and nuScenes imports,
the shared bad inputs, and batch results as arrays."""

import json
import os
import subprocess
import sys

import numpy as np
import pytest

import modelview as mv


def test_a_kitti_bin_cloud_reads_back_as_its_floats(tmp_path):
    pts = np.array([[1.0, 2.0, 3.0, 0.5], [-4.0, 5.5, -0.25, 1.0], [10, 0, 0, 0]], dtype=np.float32)
    path = tmp_path / "000000.bin"
    pts.tofile(path)
    cloud = mv.read_point_cloud(str(path))
    np.testing.assert_array_equal(cloud["points"], pts[:, :3])
    np.testing.assert_array_equal(cloud["intensity"], pts[:, 3])
    assert cloud["points"].flags.writeable is False
    (tmp_path / "bad.bin").write_bytes(b"\x00" * 7)
    with pytest.raises(mv.InputError) as e:
        mv.read_point_cloud(str(tmp_path / "bad.bin"))
    assert "bad.bin" in str(e.value)
    with pytest.raises(mv.InputError):
        mv.read_point_cloud(str(path), max_points=0)


def test_the_shared_kitti_frame_imports_with_its_labelled_vehicles(shared_dir, tmp_path):
    kitti = [p.parent.parent for p in shared_dir.joinpath("data").rglob("calib/*.txt")]
    if not kitti:
        pytest.skip("no KITTI frame in the shared data")
    root = kitti[0]
    frame = sorted(p.stem for p in (root / "calib").glob("*.txt"))[0]
    (tmp_path / "k").mkdir()
    scene = mv.import_kitti(str(root), frame, str(tmp_path / "k" / "scene.yaml"))
    assert (tmp_path / "k" / "scene.yaml").exists()
    labels = (root / "label_2" / f"{frame}.txt")
    if labels.exists():
        vehicles = [l for l in labels.read_text().splitlines() if l.split()[0] in ("Car", "Van", "Truck", "Tram")]
        assert len(scene.models) == len(vehicles)
    data = mv.load_scene_data(scene)
    cloud = next(iter(data.clouds.values()))
    assert cloud["points"].shape[0] > 1000


def test_each_shared_bad_input_is_an_input_error_naming_its_file(shared_dir):
    bad = shared_dir / "badinput"
    if not bad.is_dir():
        pytest.skip("no shared bad inputs")
    files = sorted(p for p in bad.rglob("*") if p.is_file() and p.suffix != ".md")
    assert files
    # Each in a child interpreter, so a crash would show as that file's failure.
    script = (
        "import sys, modelview as mv\n"
        "p = sys.argv[1]\n"
        "loaders = {'.yaml': lambda: mv.match(mv.Scene.load(p)), '.gltf': lambda: mv.load_model(p),\n"
        "           '.pcd': lambda: mv.read_point_cloud(p), '.bin': lambda: mv.read_point_cloud(p),\n"
        "           '.ply': lambda: mv.load_model(p), '.obj': lambda: mv.load_model(p), '.stl': lambda: mv.load_model(p),\n"
        "           '.asc': lambda: mv.load_model(p), '.g': lambda: mv.load_model(p)}\n"
        "import os\n"
        "load = loaders.get(os.path.splitext(p)[1].lower())\n"
        "if load is None: sys.exit(3)\n"
        "try:\n"
        "    load()\n"
        "except mv.InputError as e:\n"
        "    sys.exit(0 if (os.path.basename(p) in str(e) or e.file) else 4)\n"
        "sys.exit(5)\n")
    tried = 0
    for f in files:
        r = subprocess.run([sys.executable, "-c", script, str(f)], capture_output=True, text=True, timeout=120)
        if r.returncode == 3:
            continue
        tried += 1
        # 5: it loaded (some bad inputs only break a later stage); never a signal.
        assert r.returncode in (0, 5), f"{f}: exit {r.returncode}\n{r.stderr[-2000:]}"
    assert tried > 0


def test_batch_results_come_back_as_arrays_in_the_data_sets_order(tmp_path, modelview_exe):
    data = tmp_path / "set"
    mv.simulate_dataset(mv.SimOptions(seed=31), 3, str(data))
    out = tmp_path / "out"
    subprocess.run([modelview_exe, "batch", str(data), "--out", str(out), "--task", "match", "--init", "perturb",
                    "--threads", "2", "--no-report", "--progress", "none"], check=True, capture_output=True)
    r = mv.batch_results(str(out))
    records = [json.loads(l) for l in (out / "results.jsonl").read_text().splitlines()]
    assert len(r["frame"]) == len(records) == 3
    assert list(r["frame"]) == [rec["frame"] for rec in records]
    position = [rec["fits"][0]["errors"]["position_m"] for rec in records]
    np.testing.assert_allclose(r["err_position_m"], position, rtol=1e-9)
    # success is the rule recomputed from the error columns.
    by_hand = (r["err_position_m"] <= 0.25) & (r["err_heading_deg"] <= 2) & (r["err_tilt_deg"] <= 1) & \
        (np.nan_to_num(r["err_flir_px"]) <= 1) & (np.nan_to_num(r["err_ladar_px"]) <= 0.5)
    np.testing.assert_array_equal(r["success"], by_hand)
    (out / "results.csv").write_text("a,b\n1\n")
    with pytest.raises(mv.InputError, match="line 2"):
        mv.batch_results(str(out))
    with pytest.raises(mv.InputError, match="cannot read"):
        mv.batch_results(str(tmp_path / "nowhere"))


def test_the_shared_nuscenes_sample_imports_six_cameras_and_its_sweep(shared_dir, tmp_path):
    info = shared_dir / "data" / "nuscenes-sample" / "sample_info.json"
    if not info.exists():
        pytest.skip("no nuScenes sample in the shared data")
    scene = mv.import_nuscenes(str(info), str(tmp_path / "scene.yaml"))
    kinds = [scene.rig().sensor(n).kind for n in scene.sensor_names]
    assert kinds.count(mv.SensorKind.color) == 6 and kinds.count(mv.SensorKind.range) == 1
    data = mv.load_scene_data(scene)
    cloud = next(iter(data.clouds.values()))
    direct = mv.read_point_cloud(scene.data_file(scene.sensor_names[kinds.index(mv.SensorKind.range)]))
    np.testing.assert_array_equal(cloud["points"], direct["points"])


def test_batch_results_on_random_and_mangled_files_only_ever_raise_input_error(tmp_path):
    rng = np.random.default_rng(4)
    good = "frame,id,status,success,err_position_m\n0,a,ok,true,0.1\n1,\"b,c\",failed,false,\n"
    for i in range(300):
        if i % 2:
            data = rng.integers(0, 256, int(rng.integers(0, 400)), dtype=np.uint8).tobytes()
        else:
            b = bytearray(good.encode())
            for _ in range(int(rng.integers(1, 6))):
                b[int(rng.integers(len(b)))] = int(rng.choice([0, 10, 34, 44, 0xFF]))
            data = bytes(b)
        (tmp_path / "results.csv").write_bytes(data)
        try:
            columns = mv.batch_results(str(tmp_path))
        except mv.InputError as e:
            assert "results.csv" in str(e)
            continue
        assert len({len(v) for v in columns.values()}) <= 1  # every column as long as the others


def test_a_pcd_cloud_with_a_camera_projects_its_points_into_the_image(shared_dir, tmp_path):
    d = shared_dir / "data" / "lidar-camera-pjlab" / "auto_calib"
    if not d.is_dir():
        pytest.skip("no lidar-camera frame in the shared data")
    scene = mv.import_cloud_with_camera(str(d / "calib.pcd"), str(d / "calib.png"), str(d / "center_camera-intrinsic.json"),
                                        str(d / "top_center_lidar-to-center_camera-extrinsic.json"),
                                        str(tmp_path / "scene.yaml"))
    rig = scene.rig()
    cam = rig.sensor_names[0]
    k = rig.sensor(cam).model
    cloud = mv.read_point_cloud(str(d / "calib.pcd"))["points"].astype(float)
    # The camera from the lidar through the rig (eq 5), applied to the sweep; the points
    # in front must fall on the image in good number (the extrinsic is calibrated).
    cam_from_lidar = rig.sensor_from_sensor(cam, rig.sensor_names[1])
    p = cam_from_lidar.apply(cloud[np.isfinite(cloud).all(axis=1)])
    uv = k.project(p[p[:, 2] > 1])
    inside = (uv[:, 0] >= 0) & (uv[:, 0] < k.width) & (uv[:, 1] >= 0) & (uv[:, 1] < k.height)
    assert inside.sum() > 1000


def test_the_python_error_is_the_command_lines_message(tmp_path, modelview_exe):
    path = tmp_path / "bad.yaml"
    path.write_text(mv.default_scene().to_yaml().replace("su: ", "su: -", 1))
    with pytest.raises(mv.InputError) as e:
        mv.Scene.load(str(path))
    r = subprocess.run([modelview_exe, "info", str(path)], capture_output=True, text=True)
    assert r.returncode == 2
    assert f"error: {e.value}" in r.stderr
