"""The Python module's overhead against the same C++ calls, in the same run (docs/python.md).

For each vehicle (built-ins and the shared meshes, held-out seeds, varied headings and
ranges) a simulated frame is saved; bench_python_baseline times the C++ calls on it, and
this script the same calls through `modelview`: predict_edges at the frame's pose and
behind the camera (the call's own cost), one match-error evaluation, and whole matches
from perturbed starts. Rounds alternate C++ and Python; each figure is the best round's
median.

    PYTHONPATH=build/python /usr/bin/python3 bench/bench_python.py build/bench/bench_python_baseline [rounds]
"""
import json
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

import modelview as mv

N_PREDICT, N_EVALUATE, MATCHES, REPEATS = 2000, 300, 3, 5
SHARED = pathlib.Path(__file__).resolve().parents[2] / "shared" / "data" / "chrono-vehicle-meshes"


def vehicles():
    out = [("apc", mv.SimVehicle(builtin="apc")), ("tank", mv.SimVehicle(builtin="tank"))]
    for name, mesh in (("sedan", "sedan/sedan_chassis_vis.obj"), ("hmmwv", "hmmwv/hmmwv_chassis_simple.obj"),
                       ("M113", "M113/meshes/Chassis.obj")):
        if (SHARED / mesh).exists():
            out.append((name, mv.SimVehicle(model_path=str(SHARED / mesh), up="+z", forward="+x")))
    return out


def median_per_call(n, call):
    per_call = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        for i in range(n):
            call(i)
        per_call.append((time.perf_counter() - t0) / n)
    return float(np.median(per_call))


def python_side(scene_path):
    scene = mv.Scene.load(scene_path)
    data = mv.load_scene_data(scene)
    rig = scene.rig()
    k, s_from_w = rig.sensor("color").model, rig.sensor_from_world("color")
    w_from_m = scene.models[0].world_from_model
    behind = s_from_w.inverse() * mv.Rigid3(None, [0, 0, -1000])
    predictor = mv.Predictor(data.models[0])
    r = {"predict_s": median_per_call(N_PREDICT, lambda i: predictor.predict_edges(k, s_from_w, w_from_m)),
         "predict_empty_s": median_per_call(N_PREDICT * 10, lambda i: predictor.predict_edges(k, s_from_w, behind))}
    f = mv.MatchErrorFunction(scene, data)
    params = [np.array([0.001 * (i % 7)] + [0.0] * 11) for i in range(7)]
    r["evaluate_s"] = median_per_call(N_EVALUATE, lambda i: f(params[i % 7]))
    r["match_s"] = []
    for seed in range(1, MATCHES + 1):
        t0 = time.perf_counter()
        mv.match(scene, {"init": "perturb", "seed": seed}, data=data)
        r["match_s"].append(time.perf_counter() - t0)
    return r


def main():
    baseline = sys.argv[1]
    rounds = int(sys.argv[2]) if len(sys.argv) > 2 else 2
    rng = np.random.default_rng(90210)  # held out: no test or tuning used it
    print("| vehicle | predict C++ (result reused / fresh) / Python (us) | overhead on fresh (us) "
          "| empty call C++ / Python (us) | overhead (us) | evaluation C++ / Python (us) | ratio "
          "| match C++ / Python (s, sum of 3) | ratio |")
    print("|---|---|---|---|---|---|---|---|---|")
    with tempfile.TemporaryDirectory() as tmp:
        for name, vehicle in vehicles():
            o = mv.SimOptions(seed=int(rng.integers(1 << 30)), range_m=float(rng.uniform(70, 150)),
                              heading_rad=float(rng.uniform(0, 2 * np.pi)), time_hours=float(rng.uniform(7, 17)))
            o.vehicles = [vehicle]
            frame_dir = pathlib.Path(tmp) / name
            mv.simulate(o).write(str(frame_dir))
            scene_path = str(frame_dir / "scene.yaml")
            cpp, py = [], []
            for _ in range(rounds):
                out = subprocess.run([baseline, scene_path, str(N_PREDICT), str(N_EVALUATE), str(MATCHES), str(REPEATS)],
                                     check=True, capture_output=True, text=True).stdout
                cpp.append(json.loads(out))
                py.append(python_side(scene_path))
            best = lambda runs, key: min(r[key] if key != "match_s" else sum(r[key]) for r in runs)  # noqa: E731
            c = {k: best(cpp, k) for k in ("predict_s", "predict_fresh_s", "predict_empty_s", "evaluate_s", "match_s")}
            p = {k: best(py, k) for k in ("predict_s", "predict_empty_s", "evaluate_s", "match_s")}
            us = 1e6
            print(f"| {name} ({cpp[0]['edges']} runs, {o.range_m:.0f} m) "
                  f"| {c['predict_s'] * us:.1f} / {c['predict_fresh_s'] * us:.1f} / {p['predict_s'] * us:.1f} "
                  f"| {(p['predict_s'] - c['predict_fresh_s']) * us:+.2f} "
                  f"| {c['predict_empty_s'] * us:.2f} / {p['predict_empty_s'] * us:.2f} "
                  f"| {(p['predict_empty_s'] - c['predict_empty_s']) * us:+.2f} "
                  f"| {c['evaluate_s'] * us:.0f} / {p['evaluate_s'] * us:.0f} | {p['evaluate_s'] / c['evaluate_s']:.3f} "
                  f"| {c['match_s']:.2f} / {p['match_s']:.2f} | {p['match_s'] / c['match_s']:.3f} |", flush=True)


if __name__ == "__main__":
    main()
