"""Matching from Python: the same answer as the command line, progress, cancel, the GIL."""

import json
import subprocess
import threading
import time

import numpy as np
import pytest

import modelview as mv

PERTURB = {"init": "perturb", "seed": 5}


@pytest.fixture(scope="module")
def saved(frame, tmp_path_factory):
    d = tmp_path_factory.mktemp("frame")
    frame.write(str(d / "f"))
    return d / "f" / "scene.yaml"


def test_a_perturbed_match_from_python_equals_the_command_lines(saved, modelview_exe, tmp_path):
    scene = mv.Scene.load(str(saved))
    result = mv.match(scene, PERTURB)
    out = tmp_path / "cli.yaml"
    subprocess.run([modelview_exe, "match", str(saved), "--init", "perturb", "--seed", "5", "--out", str(out)],
                   check=True, capture_output=True)
    cli = mv.Scene.load(str(out))
    assert cli.platform_from_world.is_approx(result.scene.platform_from_world, 1e-9)
    assert cli.match_record["errors"] == pytest.approx(result.record["errors"], abs=1e-9)
    # The success rule recomputed from the errors (docs/matching.md).
    e = result.errors
    by_hand = e["position_m"] <= 0.25 and e["heading_deg"] <= 2 and e["tilt_deg"] <= 1 and e["flir_px"] <= 1 \
        and e["ladar_px"] <= 0.5
    assert result.success == by_hand
    assert result.success, e  # a 90 m APC from a perturbed start
    assert result.verdict in ("matched", "ambiguous", "no match")
    assert 0 <= result.terms["total"] < result.start_terms["total"]


def test_a_match_on_data_in_memory_equals_one_on_the_saved_frame(frame, saved):
    scene = mv.Scene.load(str(saved))
    from_disk = mv.match(scene, PERTURB)
    in_memory = mv.match(frame.scene(str(saved)), PERTURB, data=frame.data())
    assert in_memory.scene.platform_from_world.is_approx(from_disk.scene.platform_from_world, 1e-9)


def test_progress_reports_each_step_and_an_exception_there_cancels_the_match(saved):
    scene = mv.Scene.load(str(saved))
    steps = []
    result = mv.match(scene, PERTURB, progress=steps.append)
    assert steps and steps[0]["step"] == 0
    evals = [s["evaluations"] for s in steps]
    assert evals == sorted(evals) and evals[-1] <= result.evaluations

    def fail(step):
        raise KeyError("stop here")

    t0 = time.perf_counter()
    with pytest.raises(KeyError, match="stop here"):
        mv.match(scene, PERTURB, progress=fail)
    assert time.perf_counter() - t0 < 10


def test_the_gil_is_free_while_a_match_runs(saved):
    scene = mv.Scene.load(str(saved))
    worker = threading.Thread(target=lambda: mv.match(scene, PERTURB))
    ticks = 0
    worker.start()
    while worker.is_alive():  # C++ holding the GIL would give this loop no turn until it returned
        ticks += 1
    assert ticks > 1000


def test_a_cancel_from_another_thread_ends_the_match(saved):
    scene = mv.Scene.load(str(saved))
    token = mv.CancelToken()
    started = threading.Event()
    done = {}

    def run():
        done["result"] = mv.match(scene, {"init": "perturb", "seed": 5, "restarts.count": 3}, cancel=token,
                                  progress=lambda step: started.set())

    worker = threading.Thread(target=run)
    worker.start()
    assert started.wait(timeout=60)  # the search's first step: most of it is still to come
    token.cancel()
    worker.join(timeout=60)
    assert not worker.is_alive()
    assert token.cancelled and done["result"].cancelled
    full = mv.match(scene, {"init": "perturb", "seed": 5, "restarts.count": 3})
    assert done["result"].evaluations < full.evaluations


def test_options_come_as_dicts_or_files_and_bad_ones_are_named(tmp_path):
    o = mv.match_options({"coarse": {"blur_px": 2}, "init": "perturb"})
    assert float(o.get("coarse.blur_px")) == 2 and o.get("init") == "perturb"
    path = tmp_path / "opts.yaml"
    path.write_text(o.text)
    assert mv.match_options(str(path)).to_dict() == o.to_dict()
    with pytest.raises(mv.InputError, match="coarse.blur_pz"):
        mv.match_options({"coarse.blur_pz": 1})
    with pytest.raises(mv.InputError, match="coarse.blur_px"):
        mv.match_options({"coarse.blur_px": -5})
    bad = tmp_path / "bad.yaml"
    bad.write_text("coarse: [1, 2\n")
    with pytest.raises(mv.InputError) as e:
        mv.match_options(str(bad))
    assert e.value.file == str(bad)
    with pytest.raises(TypeError):
        mv.match_options({"seed": [1, 2]})
    assert any(f["key"] == "coarse.blur_px" for f in mv.match_option_fields())


def test_the_match_error_is_lowest_near_the_truth(frame, saved):
    truth_scene = frame.scene(str(saved))  # its pose is the truth
    f = mv.MatchErrorFunction(truth_scene, frame.data())
    zero = np.zeros(12)
    e0 = f(zero)
    assert e0 == f.terms(zero)["total"]
    for name, step in (("dx", 0.5), ("dz", 2.0), ("dheading", np.radians(10))):
        p = dict.fromkeys(mv.match_param_names(), 0.0)
        p[name] = step
        assert f(p) > e0, name
    with pytest.raises(ValueError, match="12 numbers"):
        f(np.zeros(3))
    with pytest.raises(ValueError, match="not finite"):
        f(np.full(12, np.nan))
    with pytest.raises(mv.InputError, match="unknown parameter"):
        f({"dq": 1.0})
