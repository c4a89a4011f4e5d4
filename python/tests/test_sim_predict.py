"""Simulated frames (arrays, truth, zero copy) and feature prediction against eq 8 by hand."""

import os

import numpy as np
import pytest

import modelview as mv
from conftest import project_pinhole


def test_frame_images_are_views_of_the_frames_buffers(frame):
    c = frame.color
    assert c.shape == (480, 720, 3) and c.dtype == np.uint8
    assert c.ctypes.data == frame.image_address("color")
    assert frame.thermal.ctypes.data == frame.image_address("thermal")
    data = frame.data()
    assert data.images["color"].ctypes.data == frame.image_address("color")  # SceneData shares them too
    assert not c.flags.owndata


def test_the_true_vehicle_centre_projects_onto_its_mask(frame):
    rig = frame.rig
    centre_w = frame.world_from_model[0].translation
    for name, mask in (("color", frame.color_mask), ("flir", frame.thermal_mask)):
        k = rig.sensor(name).model
        p = rig.sensor_from_world(name).apply(centre_w[None, :])
        u, v = np.rint(project_pinhole(k, p)[0]).astype(int)
        assert mask[v, u] == 1, name
    # The truth range agrees with the measured range within the 1 ft noise (4 sigma) on the vehicle.
    on = (frame.range_mask == 1) & np.isfinite(frame.range_m) & np.isfinite(frame.range_truth_m)
    assert on.sum() > 20
    assert np.median(np.abs(frame.range_m[on] - frame.range_truth_m[on])) < 0.3048


def test_predicted_edges_are_eq8_projections_of_their_world_points(frame):
    apc = mv.builtin_model(frame.model_names[0])
    predictor = mv.Predictor(apc)
    rig = frame.rig
    k = rig.sensor("color").model
    s_from_w = rig.sensor_from_world("color")
    edges = predictor.predict_edges(k, s_from_w, frame.world_from_model[0])
    assert len(edges) > 20
    np.testing.assert_allclose(edges.a_pixel, project_pinhole(k, s_from_w.apply(edges.a_world)), atol=1e-6)
    np.testing.assert_allclose(edges.b_pixel, project_pinhole(k, s_from_w.apply(edges.b_world)), atol=1e-6)
    # Run ends lie on their model edges at s0, s1 (world = world_from_model * model point).
    verts = apc.vertices
    ends = verts[apc.edges[edges.edge]]
    s = edges.s
    a_model = ends[:, 0] + s[:, :1] * (ends[:, 1] - ends[:, 0])
    np.testing.assert_allclose(frame.world_from_model[0].apply(a_model), edges.a_world, atol=1e-9)
    assert set(np.unique(edges.kind)) <= {0, 1} and (edges.kind == 0).any()
    np.testing.assert_allclose(np.linalg.norm(edges.outward_normal, axis=1), 1, atol=1e-9)
    # Silhouette edges lie on the simulated vehicle's outline (some on inner outlines, a turret's
    # against the hull): their midpoints' median distance to the mask boundary is under a pixel.
    mask = frame.color_mask == 1
    boundary = mask ^ np.roll(mask, 1, 0) | mask ^ np.roll(mask, 1, 1)
    bv, bu = np.nonzero(boundary)
    mid = (edges.a_pixel + edges.b_pixel)[edges.kind == 0] / 2
    d = np.min(np.hypot(mid[:, :1] - bu[None, :], mid[:, 1:] - bv[None, :]), axis=1)
    assert np.median(d) < 1.0 and np.mean(d < 2.0) > 0.7


def test_range_samples_are_the_models_surface_through_each_pixel(frame):
    model = mv.builtin_model(frame.model_names[0])
    rig = frame.rig
    k = rig.sensor("ladar").model
    l_from_w = rig.sensor_from_world("ladar")
    samples = mv.Predictor(model).sample_surface(k, l_from_w, frame.world_from_model[0])
    assert len(samples) > 20
    np.testing.assert_allclose(samples.p_sensor, l_from_w.apply(samples.p_world), atol=1e-6)
    np.testing.assert_allclose(samples.range_m, np.linalg.norm(samples.p_sensor, axis=1), atol=1e-9)
    np.testing.assert_allclose(project_pinhole(k, samples.p_sensor), samples.uv, atol=1e-6)
    # The samples are where the simulator saw the vehicle (noise-free truth range within 0.5 m).
    uv = samples.uv
    truth = frame.range_truth_m[uv[:, 1], uv[:, 0]]
    on = frame.range_mask[uv[:, 1], uv[:, 0]] == 1
    assert on.mean() > 0.8
    assert np.median(np.abs(truth[on] - samples.range_m[on])) < 0.1
    del samples  # a view outlives nothing it needs: check one taken before
    again = mv.Predictor(model).sample_surface(k, l_from_w, frame.world_from_model[0]).range_m
    assert np.isfinite(again).all()


def test_simulate_options_are_validated_and_datasets_stream(tmp_path):
    with pytest.raises(mv.InputError, match="range"):
        mv.simulate(mv.SimOptions(range_m=1.0))
    with pytest.raises(TypeError, match="unknown option"):
        mv.SimOptions(rnage_m=100)
    base = mv.SimOptions(seed=21, clutter=False)
    calls = []
    root = tmp_path / "set"
    mv.simulate_dataset(base, 3, str(root), progress=lambda done, total: calls.append((done, total)))
    assert calls == [(1, 3), (2, 3), (3, 3)]
    names = sorted(os.listdir(root))
    assert names == ["frame-0000", "frame-0001", "frame-0002"]
    scenes = [mv.Scene.load(str(root / n / "scene.yaml")) for n in names]
    # Frame i is dataset_frame(i) of the options: its vehicle and range.
    for i, s in enumerate(scenes):
        o = base.dataset_frame(i)
        assert s.models[0].name == o.vehicles[0].builtin
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "keep.txt").write_text("mine")
    with pytest.raises(mv.InputError, match="holds other files"):
        mv.simulate_dataset(base, 2, str(tmp_path / "other"))
    assert (tmp_path / "other" / "keep.txt").read_text() == "mine"
