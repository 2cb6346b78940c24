"""Optimal cadence against speed for two hypotheses, beside the WBDS young adults' cadence.

Run it from the repository's root (the Kuo variant reads the committed calibration):

    python python/examples/cadence_vs_speed.py

It prints a pandas DataFrame and, if matplotlib is installed (`pip install matplotlib`, or
`pip install "./python[examples]"`), writes cadence_vs_speed.png.
"""

import gaitopt
import pandas as pd

# The thesis's improved model (anti-gravity on the thigh and shank, hip and knee friction) on a
# WBDS-sized body; two hypotheses about what walking minimises.
run = {
    "body": {"height_m": 1.72, "mass_kg": 70.2},
    "anti_gravity": [0.0, 0.2, 0.7],
    "hip_friction": 0.02,
    "knee_friction": 0.015,
    "timing": {"closure": "fixed-fraction", "swing_fraction": 0.8},
    "speeds_m_s": {"from": 0.8, "to": 1.8, "step": 0.1},
    "variants": [
        {"name": "impacts-and-friction", "cost": ["heel_strike", "knee_lock", "friction"]},
        {
            "name": "plus-kuo-swing-cost",
            "cost": ["heel_strike", "knee_lock", "friction", "kuo_swing"],
            "kuo_calibration": "results/calibration/fixed-fraction/kuo.json",
        },
    ],
}
summary = gaitopt.sweep(run)
predicted = gaitopt.points_frame(summary)
predicted = predicted[predicted["status"] == "optimal"]
print(predicted.pivot(index="speed_m_s", columns="variant", values="cadence_steps_min").round(1))

for v in summary["variants"]:
    error = v["against"]["wbds_young_treadmill"]["cadence_rel_rmse"]
    print(f"{v['name']}: cadence relative RMSE {error:.3f} against the WBDS young adults")

wbds = next(d for d in gaitopt.data_sets() if d["name"] == "wbds_young_treadmill")
observed = pd.DataFrame(wbds["observations"])

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("matplotlib is not installed: `pip install matplotlib` to draw the figure")
else:
    fig, ax = plt.subplots(figsize=(7, 4.5))
    ax.scatter(observed["speed_m_s"], observed["cadence_steps_min"], s=10, c="0.6", label="WBDS young adults")
    for name, group in predicted.groupby("variant"):
        ax.plot(group["speed_m_s"], group["cadence_steps_min"], marker="o", label=name)
    ax.set_xlabel("speed (m/s)")
    ax.set_ylabel("cadence (steps/min)")
    ax.legend()
    fig.tight_layout()
    fig.savefig("cadence_vs_speed.png", dpi=120)
    print("wrote cadence_vs_speed.png")
