"""Table and plots of the two-link arm, reduced against full.

    python3 jobs/two_link_arm.py OUT_DIR      (jobs/two_link_arm.sh writes the CSVs)
"""
import re
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

out = sys.argv[1]
load = lambda name: np.genfromtxt(f"{out}/{name}.csv", delimiter=",", names=True)
LABELS = {
    "arm": "the input's: 2 eig + 4 inertial, stress and load stiffening, 2nd-order outputs",
    "arm_2d": "the same on the full (theta1, theta2) grid, 32 x 33",
    "arm_e1": "1 eigenmode",
    "arm_e4": "4 eigenmodes",
    "arm_no_inertial": "4 eigenmodes, no inertial static modes",
    "arm_no_load": "no load stiffening (gravity's prestress)",
    "arm_linear_outputs": "outputs linear in delta",
    "arm_no_stress": "outputs linear in delta, no stress stiffening (inertial prestress)",
    "arm_theta2_129": "theta2 on 129 points",
}
COLUMNS = ["tip_dx", "tip_dy", "tip_x", "tip_y", "torque1", "torque2"]
SERVO = {
    "servo": "the input's: 2 eig + 4 inertial, stress (rate part) and load stiffening, 2nd-order outputs",
    "servo_e1": "1 eigenmode",
    "servo_2d": "the same on the full (theta1, theta2) grid, 32 x 33",
    "servo_no_load": "no load stiffening (gravity's prestress)",
    "servo_no_stress": "outputs linear in delta, no stress stiffening (inertial prestress)",
}
SERVO_COLUMNS = ["theta1", "theta2", "tip_dx", "tip_dy", "tip_x", "tip_y"]


def errors(rom, fom, col):
    e = rom[col] - fom[col]
    rms = np.sqrt(np.mean(fom[col] ** 2))
    return np.sqrt(np.mean(e ** 2)) / rms, np.max(np.abs(e)) / rms


def build_seconds(name):
    text = open(f"{out}/{name}.build.log").read()
    m = re.search(r"wall time ([0-9.]+) s", text)
    return float(m.group(1)) if m else float("nan")


lines = []
for fom_name, suffix, title in [("fom", "", "Case P (pi/2 per joint in 1 s)"),
                                ("fom_gentle", "_gentle", "A gentle move (0.2 rad per joint in 2 s)")]:
    fom = load(fom_name)
    lines += [f"### {title}", "", "RMS error / RMS of the full model (max error / RMS in brackets).", "",
              "| mode set | " + " | ".join(COLUMNS) + " | build [s] |", "|---|" + "---|" * (len(COLUMNS) + 1)]
    for name, text in LABELS.items():
        rom = load(name + suffix)
        cells = [f"{100 * r:.2f} % ({100 * m:.1f} %)" for r, m in (errors(rom, fom, c) for c in COLUMNS)]
        lines.append(f"| {text} | " + " | ".join(cells) + f" | {build_seconds(name):.2f} |")
    lines.append("")
for fom_name, suffix, title in [("servo_fom", "", "Case S (the servos track pi/2 per joint in 1 s)"),
                                ("servo_fom_gentle", "_gentle", "Case S, a gentle move (0.2 rad per joint in 2 s)")]:
    fom = load(fom_name)
    lines += [f"### {title}", "", "RMS error / RMS of the full model (max error / RMS in brackets).", "",
              "| mode set | " + " | ".join(SERVO_COLUMNS) + " |", "|---|" + "---|" * len(SERVO_COLUMNS)]
    rows = list(SERVO.items()) + ([("servo_host", "the host's servo through the C API (gmp-host-servo)")]
                                  if not suffix else [])
    for name, text in rows:
        rom = load(name + (suffix if name != "servo_host" else ""))
        cells = [f"{100 * r:.2f} % ({100 * m:.1f} %)" for r, m in (errors(rom, fom, c) for c in SERVO_COLUMNS)]
        lines.append(f"| {text} | " + " | ".join(cells) + " |")
    lines.append("")
open(f"{out}/tables.md", "w").write("\n".join(lines))
print("\n".join(lines))

fom = load("fom")
fig, axes = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
for ax, col in zip(axes, ["tip_dx", "tip_dy"]):
    ax.plot(fom["t"], fom[col], "k", lw=2, label="full (gmp-fom)")
    for name, style in [("arm", "C0--"), ("arm_linear_outputs", "C3--"), ("arm_no_stress", "C1:"), ("arm_no_load", "C2-.")]:
        rom = load(name)
        ax.plot(rom["t"], rom[col], style, label=LABELS[name])
    ax.set_ylabel(col + " [m]")
    ax.grid(alpha=0.3)
axes[0].legend(fontsize=7)
axes[1].set_xlabel("t [s]")
fig.suptitle("two-link arm, case P: the payload's deviation from the rigid arm")
fig.tight_layout()
fig.savefig(f"{out}/two_link_arm.png", dpi=110)

fom = load("servo_fom")
fig, axes = plt.subplots(3, 1, figsize=(9, 8), sharex=True)
for ax, cols in zip(axes, [["theta1", "theta2"], ["tip_dx"], ["tip_dy"]]):
    for col in cols:
        ax.plot(fom["t"], fom[col], "k", lw=2, label=f"{col}, full (gmp-fom)")
        for name, style in [("servo", "C0--"), ("servo_host", "C3:")]:
            rom = load(name)
            ax.plot(rom["t"], rom[col], style, label=f"{col}, " + (SERVO.get(name) or "the host's servo (C API)"))
    ax.set_ylabel(" ".join(cols) + (" [rad]" if cols[0].startswith("theta") else " [m]"))
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
axes[2].set_xlabel("t [s]")
fig.suptitle("two-link arm, case S: PD servos on free joints, reduced against full")
fig.tight_layout()
fig.savefig(f"{out}/two_link_arm_servo.png", dpi=110)
print(f"wrote {out}/tables.md, {out}/two_link_arm.png and {out}/two_link_arm_servo.png")
