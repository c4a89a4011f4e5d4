"""Match accuracy against range: simulated frames at several ranges and headings, each
matched from a perturbed start, plotted with matplotlib (Debian's python3-matplotlib).

    PYTHONPATH=build/python /usr/bin/python3 examples/plot_accuracy.py accuracy.png [frames per range]
"""
import sys

import matplotlib

matplotlib.use("Agg")  # files, no window
import matplotlib.pyplot as plt
import numpy as np

import modelview as mv

out = sys.argv[1] if len(sys.argv) > 1 else "accuracy.png"
per_range = int(sys.argv[2]) if len(sys.argv) > 2 else 6
ranges = [60.0, 90.0, 120.0, 150.0]
rng = np.random.default_rng(2026)
rows = []  # range, position error, heading error, success
for range_m in ranges:
    for i in range(per_range):
        o = mv.SimOptions(seed=int(rng.integers(1 << 30)), range_m=range_m,
                          heading_rad=float(rng.uniform(0, 2 * np.pi)), time_hours=float(rng.uniform(7, 17)))
        o.vehicles = [mv.SimVehicle(builtin=["apc", "tank", "truck"][i % 3])]
        frame = mv.simulate(o)
        r = mv.match(frame.scene("f/scene.yaml"), {"init": "perturb", "seed": i + 1}, data=frame.data())
        rows.append((range_m, r.errors["position_m"], r.errors["heading_deg"], r.success))
        print(f"{range_m:5.0f} m  {o.vehicles[0].builtin:6s} position {rows[-1][1]:.3f} m  heading {rows[-1][2]:.2f} deg")
a = np.array(rows, dtype=float)

fig, (ax1, ax2, ax3) = plt.subplots(1, 3, figsize=(13, 4))
jitter = rng.uniform(-3, 3, len(a))
ax1.scatter(a[:, 0] + jitter, a[:, 1], c=np.where(a[:, 3] > 0, "tab:green", "tab:red"), s=18)
ax1.axhline(0.25, color="grey", ls="--", lw=1)
ax1.set(xlabel="range (m)", ylabel="position error (m)", yscale="log", title="position (rule: 0.25 m)")
ax2.scatter(a[:, 0] + jitter, a[:, 2], c=np.where(a[:, 3] > 0, "tab:green", "tab:red"), s=18)
ax2.axhline(2.0, color="grey", ls="--", lw=1)
ax2.set(xlabel="range (m)", ylabel="heading error (deg)", yscale="log", title="heading (rule: 2 deg)")
rate = [a[a[:, 0] == r, 3].mean() * 100 for r in ranges]
ax3.bar([str(int(r)) for r in ranges], rate, color="tab:blue")
ax3.set(xlabel="range (m)", ylabel="success (%)", ylim=(0, 100), title=f"success rule, {per_range} frames per range")
fig.suptitle("ModelView coregistration from perturbed starts (simulated frames)")
fig.tight_layout()
fig.savefig(out, dpi=110)
print(f"wrote {out}: success {a[:, 3].mean() * 100:.0f}% of {len(a)} frames")
