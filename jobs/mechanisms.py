"""Plots and convergence tables of the mechanism cases (jobs/mechanisms.sh writes the CSVs).

    python3 jobs/mechanisms.py OUT_DIR
"""
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

out = sys.argv[1]


def load(name):
    return np.genfromtxt(f"{out}/{name}.csv", delimiter=",", names=True)


def plot(name, columns, title):
    d = load(name)
    fig, axes = plt.subplots(len(columns), 1, figsize=(8, 2.2 * len(columns)), sharex=True)
    for ax, (col, label) in zip(np.atleast_1d(axes), columns):
        ax.plot(d["t"], d[col], lw=0.8)
        ax.set_ylabel(label)
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[-1].set_xlabel("t [s]")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(f"{out}/{name}.png", dpi=120)
    plt.close(fig)


plot("slider_crank", [("w_mid", "w_mid [m]"), ("x_B", "x_B [m]"), ("torque", "torque [N m]")],
     "Slider-crank, case C (crank angle imposed)")
plot("slider_crank_motor", [("phi1_dot", "phi1_dot [rad/s]"), ("w_mid", "w_mid [m]"), ("x_B", "x_B [m]")],
     "Slider-crank, case M (motor)")
plot("spin_up", [("theta", "theta [rad]"), ("tip_w", "tip_w [m]"), ("tip_u", "tip_u [m]")],
     "Spin-up of a flexible arm")
plot("two_link_arm", [("tip_dx", "tip_dx [m]"), ("tip_dy", "tip_dy [m]"), ("torque1", "torque1 [N m]"),
                      ("torque2", "torque2 [N m]")], "Two-link arm, case P (angles imposed)")
plot("two_link_arm_servo", [("theta1", "theta1 [rad]"), ("theta2", "theta2 [rad]"), ("tip_dx", "tip_dx [m]"),
                            ("tip_dy", "tip_dy [m]")], "Two-link arm, case S (PD servos)")


def study(title, runs, reference, columns):
    """Max |difference| to the finest run over the common time grid (every row of the coarse run)."""
    ref = load(reference)
    lines = [f"### {title} (against {reference})", "",
             "| run | " + " | ".join(f"max abs diff {c}" for c in columns) + " | " + " | ".join(f"max abs {c}" for c in columns) + " |",
             "|---" * (1 + 2 * len(columns)) + "|"]
    for r in runs:
        d = load(r)
        t = d["t"]
        diffs = [np.max(np.abs(d[c] - np.interp(t, ref["t"], ref[c]))) for c in columns]
        peaks = [np.max(np.abs(d[c])) for c in columns]
        lines.append(f"| {r} | " + " | ".join(f"{x:.3e}" for x in diffs) + " | " + " | ".join(f"{x:.3e}" for x in peaks) + " |")
    return "\n".join(lines) + "\n"


text = "# Mechanism convergence studies (gmp-fom)\n\n"
text += study("Slider-crank C, mesh (h = 2e-5 s)", ["sc_n4", "sc_n8", "sc_n16"], "sc_n32", ["w_mid", "x_B", "torque"])
text += "\n" + study("Slider-crank C, step (16 elements)", ["sc_n16"], "sc_n16_h2", ["w_mid", "x_B", "torque"])
text += "\n" + study("Slider-crank M, mesh (h = 2e-5 s)", ["scm_n4", "scm_n8", "scm_n16"], "scm_n32",
                     ["w_mid", "x_B", "phi1_dot"])
text += "\n" + study("Slider-crank M, step (16 elements)", ["scm_n16"], "scm_n16_h2", ["w_mid", "x_B", "phi1_dot"])
text += "\n" + study("Spin-up, mesh (h = 1e-3 s)", ["su_n4", "su_n8"], "su_n16", ["tip_w", "tip_u"])
text += "\n" + study("Spin-up, step (8 elements)", ["su_n8"], "su_n8_h2", ["tip_w", "tip_u"])
text += "\n" + study("Two-link arm P, mesh (h = 1e-4 s)", ["arm_n4", "arm_n8"], "arm_n16", ["tip_dx", "tip_dy", "torque1"])
text += "\n" + study("Two-link arm P, step (8 elements)", ["arm_n8"], "arm_n8_h2", ["tip_dx", "tip_dy", "torque1"])
open(f"{out}/convergence.md", "w").write(text)
print(text)
