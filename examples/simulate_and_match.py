"""Simulate a frame, start a match from a perturbed pose, and print how far it ends from the truth.

    PYTHONPATH=build/python /usr/bin/python3 examples/simulate_and_match.py
"""
import numpy as np

import modelview as mv

options = mv.SimOptions(seed=7, range_m=110.0, heading_rad=np.radians(35.0), time_hours=15.5)
frame = mv.simulate(options)                       # colour, FLIR and LADAR images with the truth
print("simulated", frame.model_names[0], "at", options.range_m, "m:", frame.color.shape, frame.range_m.shape)

scene, data = frame.scene("frame/scene.yaml"), frame.data()
result = mv.match(scene, {"init": "perturb", "seed": 3}, data=data,
                  progress=lambda step: print(f"  step {step['step']:3d}  error {step['total']:.4f}", end="\r"))
print()
for when, errors in (("start", result.start_errors), ("result", result.errors)):
    print(f"{when:>6}: position {errors['position_m']:.3f} m, heading {errors['heading_deg']:.2f} deg, "
          f"tilt {errors['tilt_deg']:.2f} deg, FLIR {errors['flir_px']:.2f} px, LADAR {errors['ladar_px']:.2f} px")
print("verdict:", result.verdict, "| success rule:", result.success, f"| {result.seconds:.2f} s")
