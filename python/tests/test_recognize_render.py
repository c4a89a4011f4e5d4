"""Recognition, headless rendering of the displays, and fusion on arrays against the renderer."""

import threading

import numpy as np
import pytest

import modelview as mv

LIBRARY = ["builtin:apc", "builtin:tank", "builtin:truck"]


def near_edges(pixels_uv, edges, within_px):
    """The share of pixels within `within_px` of a predicted edge segment."""
    a, b = edges.a_pixel, edges.b_pixel
    ab = b - a
    t = np.einsum("pk,ek->pe", pixels_uv, ab) - np.einsum("ek,ek->e", a, ab)[None, :]
    t = np.clip(t / np.maximum(np.einsum("ek,ek->e", ab, ab), 1e-12)[None, :], 0, 1)
    closest = a[None, :, :] + t[:, :, None] * ab[None, :, :]
    return np.mean(np.min(np.linalg.norm(closest - pixels_uv[:, None, :], axis=2), axis=1) < within_px)


def test_recognition_names_the_simulated_vehicle_and_reports_its_search(frame):
    events = []
    lock = threading.Lock()

    def progress(e):
        with lock:
            events.append(e)

    scene, data = frame.scene("f/scene.yaml"), frame.data()
    r = mv.recognize(scene, LIBRARY, {"coregister": 0}, data=data, progress=progress)
    truth = frame.world_from_model[0].translation
    best = [c for c in r.candidates if c["verdict"] != "no match"]
    assert best, [c["reason"] for c in r.candidates]
    near = min(best, key=lambda c: np.linalg.norm(c["detection"]["centre"][[0, 2]] - truth[[0, 2]]))
    top = near["ranked"][0]
    assert top["model"] == "apc"
    assert np.linalg.norm(top["world_from_model"].translation - truth) < 1.0
    stages = {e["stage"] for e in events}
    assert {"detected", "screened", "refined"} <= stages
    assert sum(e["stage"] != "detected" for e in events) == r.fits
    shown = r.scene()
    assert any(m.name.startswith("apc") for m in shown.models)
    with pytest.raises(mv.InputError, match="no-such"):
        mv.recognize(scene, ["builtin:no-such"], data=data)
    with pytest.raises(mv.InputError, match="top_kk"):
        mv.recognize(scene, LIBRARY, {"top_kk": 2}, data=data)


def test_a_cancelled_recognition_says_so(frame):
    token = mv.CancelToken()
    token.cancel()
    r = mv.recognize(frame.scene("f/scene.yaml"), LIBRARY, {"coregister": 0}, data=frame.data(), cancel=token)
    assert r.cancelled and r.fits == 0


@pytest.fixture(scope="module")
def renderer():
    try:
        return mv.Renderer(samples=1)
    except mv.InputError as e:
        pytest.skip(f"no headless GL here: {e}")


def test_image_displays_show_the_frames_pixels_and_overlays_change_only_edge_pixels(frame, renderer):
    views = mv.Views(frame.scene("f/scene.yaml"), frame.data())
    color = renderer.render(views, "color")
    assert color.shape == (480, 720, 3)
    assert np.abs(color.astype(int) - frame.color).mean() < 1.0
    ladar = renderer.render(views, "range")
    assert ladar.shape == (96, 480, 3)  # the 120 x 24 LADAR upscaled to 480 wide
    overlay = renderer.render(views, "color-overlay")
    changed = np.argwhere(np.abs(overlay.astype(int) - color).sum(axis=2) > 60)
    assert len(changed) > 100
    rig = frame.rig
    edges = mv.Predictor(mv.builtin_model("apc")).predict_edges(rig.sensor("color").model,
                                                               rig.sensor_from_world("color"), frame.world_from_model[0])
    assert near_edges(changed[:, ::-1].astype(float), edges, 3.0) > 0.9  # the overlay draws the predicted edges, nothing else
    model = renderer.render(views, "model", 320, 240, azimuth_deg=30, elevation_deg=20)
    assert model.shape == (240, 320, 3) and model.std() > 5
    assert views.unavailable_reason("lidar-3d")
    with pytest.raises(mv.InputError, match="no-such"):
        renderer.render(views, "no-such")
    with pytest.raises(ValueError, match="width"):
        renderer.render(views, "model", 0, 10)
    with pytest.raises(mv.InputError, match="azimuth"):
        renderer.render(views, "model", 10, 10, azimut_deg=3)
    assert {d["name"] for d in mv.displays()} >= {"color-overlay", "fusion-value", "range-3d"}


def test_fuse_hsv_on_arrays_equals_the_fusion_display(frame, renderer):
    views = mv.Views(frame.scene("f/scene.yaml"), frame.data())
    rig = frame.rig
    depth = 90.0
    shown = renderer.render(views, "fusion-value", constant_depth=True, fusion_depth_m=depth, gamma=0.4)
    fused = mv.fuse_hsv(frame.color, frame.thermal, rig.sensor("color").model, rig.sensor("flir").model,
                        rig.sensor_from_sensor("flir", "color"), depth, "value", 0.4)
    assert fused.shape == shown.shape
    assert np.abs(fused.astype(int) - shown).mean() < 1.0


def test_moving_the_rig_moves_the_overlay_to_the_moved_edges(frame, renderer):
    views = mv.Views(frame.scene("f/scene.yaml"), frame.data())
    color = renderer.render(views, "color").astype(int)
    rig = views.rig
    k = rig.sensor("color").model
    predictor = mv.Predictor(mv.builtin_model("apc"))
    old = predictor.predict_edges(k, rig.sensor_from_world("color"), frame.world_from_model[0])
    # The camera 1 m to the left: the vehicle 11 px to the right (eq 1, su dX / Z), through
    # the coupled network (every other sensor follows).
    rig.set_sensor_from_world("color", mv.Rigid3(None, [1.0, 0.0, 0.0]) * rig.sensor_from_world("color"))
    views.set_rig(rig)
    new = predictor.predict_edges(k, rig.sensor_from_world("color"), frame.world_from_model[0])
    shift = np.median(new.a_pixel[:, 0]) - np.median(old.a_pixel[:, 0])
    assert shift == pytest.approx(k.su * 1.0 / views.model_depth, rel=0.05)
    overlay = renderer.render(views, "color-overlay").astype(int)
    drawn = np.argwhere(np.abs(overlay - color).sum(axis=2) > 60)[:, ::-1].astype(float)
    on_new, on_old = near_edges(drawn, new, 3.0), near_edges(drawn, old, 3.0)
    assert on_new > 0.9
    assert on_old < on_new - 0.2  # the horizontal edges still lie near their old places
