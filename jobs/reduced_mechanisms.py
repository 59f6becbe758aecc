"""Tables and plots of GMP against the full model on the mechanism cases.

    python3 jobs/reduced_mechanisms.py OUT_DIR      (jobs/reduced_mechanisms.sh writes the CSVs)
"""
import os
import re
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

out = sys.argv[1]


def load(name):
    path = f"{out}/{name}.csv"
    return np.genfromtxt(path, delimiter=",", names=True) if os.path.exists(path) else None


def errors(rom, fom, col):
    """RMS and max error relative to the full model's RMS of the output."""
    e = rom[col] - fom[col]
    rms = np.sqrt(np.mean(fom[col] ** 2))
    return np.sqrt(np.mean(e ** 2)) / rms, np.max(np.abs(e)) / rms


def label(name):
    parts = name.split("_")
    k, i, s = parts[1][1:], parts[2][1:] == "true", parts[3][1:] == "true"
    extra = {"fixed": ", fixed basis", "frozen": ", frozen basis", "o2": ", second-order outputs",
             "o1": ", outputs linear in delta", "ps": ", stress part only",
             "modal": ", the modal prestress", "tangent": ", the tangent prestress"}
    # Case M's input has the modal prestress; the job sets the tangent one where the inertial modes
    # or the stiffening are off (reduced_mechanisms.sh, set_of).
    modal = parts[0] == "motor" and i and s and not set(parts[4:]) & {"ps", "tangent"}
    return (f"{k} eig" + (" + 2 inertial" if i else "") + (", stiffening" if s else ", no stiffening") +
            (", the modal prestress (the input's)" if modal else "") +
            "".join(extra.get(p, "") for p in parts[4:]))


def table(title, fom_name, names, columns):
    fom = load(fom_name)
    lines = [f"### {title}", "", "RMS error / RMS of the full model (max error / RMS in brackets).", "",
             "| mode set | " + " | ".join(columns) + " |", "|---" * (1 + len(columns)) + "|"]
    for n in names:
        rom = load(n)
        if rom is None:
            lines.append(f"| {label(n)} | " + " | ".join("diverges" for _ in columns) + " |")
            continue
        cells = []
        for c in columns:
            r, m = errors(rom, fom, c)
            cells.append(f"{r:.2e} ({m:.2e})")
        lines.append(f"| {label(n)} | " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def compare_plot(fom_name, runs, columns, title, file):
    fom = load(fom_name)
    fig, axes = plt.subplots(len(columns), 1, figsize=(8, 2.4 * len(columns)), sharex=True)
    for ax, c in zip(np.atleast_1d(axes), columns):
        ax.plot(fom["t"], fom[c], "k", lw=1.2, label="full (gmp-fom)")
        for n in runs:
            rom = load(n)
            if rom is not None:
                ax.plot(rom["t"], rom[c], lw=0.8, ls="--", label=f"GMP, {label(n)}")
            else:  # gmp-sim failed (and wrote nothing): say so in the legend
                ax.plot([], [], " ", label=f"GMP, {label(n)}: diverges (gmp-sim stops)")
        ax.set_ylabel(c)
        ax.grid(alpha=0.3)
    np.atleast_1d(axes)[0].legend(fontsize=7)
    np.atleast_1d(axes)[-1].set_xlabel("t [s]")
    fig.suptitle(title)
    fig.tight_layout()
    fig.savefig(f"{out}/{file}", dpi=120)
    plt.close(fig)


crank = [f"crank_e{k}_i{i}_s{s}" for k in (1, 2, 4) for i in ("true", "false") for s in ("true", "false")]
crank += ["crank_e2_itrue_strue_o2", "crank_e2_ifalse_strue_o2", "crank_e4_itrue_strue_o2"]
crank += ["crank_e2_itrue_strue_ps", "crank_e4_itrue_strue_ps", "crank_e4_ifalse_strue_ps"]
crank += [f"crank_e{k}_itrue_strue_modal" for k in (1, 2, 4)]
spin = [f"spin_e{k}_ifalse_s{s}" for k in (1, 2, 4) for s in ("true", "false")]
spin += ["spin_e2_itrue_strue", "spin_e4_itrue_strue", "spin_e2_ifalse_strue_o1"]
spin += ["spin_e2_ifalse_strue_ps", "spin_e2_itrue_strue_ps", "spin_e2_itrue_strue_modal"]
text = "# GMP against the full model on the mechanism cases\n\n"
text += table("Slider-crank C (64 points of a turn)", "crank_fom", crank, ["w_mid", "x_B", "torque"])
motor = [f"motor_e{k}_i{i}_strue" for k in (1, 2, 4) for i in ("true", "false")] + ["motor_e2_itrue_sfalse"]
motor += ["motor_e2_itrue_strue_ps", "motor_e4_itrue_strue_ps", "motor_e4_ifalse_strue_ps", "motor_e2_itrue_strue_tangent"]
text += "\n" + table("Slider-crank M, the crank free under its motor (64 points of a turn)", "motor_fom", motor,
                     ["phi1", "phi1_dot", "w_mid", "x_B"])
text += "\n" + table("Slider-crank C started in 0.01 s (its free vibration)", "fast_fom", ["fast_e2_itrue_strue", "fast_e2_itrue_strue_ps"],
                     ["w_mid", "x_B", "torque"])
text += "\n" + table("Spin-up (16 points of a turn)", "spin_fom", spin, ["tip_w", "tip_u"])

# The crank's grid refinement (2 eigenmodes + 2 inertial + stiffening), linear and cubic.
fom = load("crank_fom")
points = [16, 32, 64, 128, 256, 512]
columns = ("w_mid", "x_B", "torque")
lines = ["### Slider-crank C, grid refinement (2 eig + 2 inertial, stiffening)", "",
         "RMS error / RMS of the full model, linear | cubic interpolation.", "",
         "| grid points | " + " | ".join(columns) + " |", "|---" * (1 + len(columns)) + "|"]
curves = {(c, k): [] for c in columns for k in ("linear", "cubic")}
for n in points:
    cells = []
    for c in columns:
        for k in ("linear", "cubic"):
            rom = load(("crank_e2_itrue_strue" if n == 64 else f"crank_grid{n}") if k == "linear"
                       else f"crank_grid{n}_cubic")
            curves[(c, k)].append(errors(rom, fom, c)[0])
        cells.append(f"{curves[(c, 'linear')][-1]:.2e} \\| {curves[(c, 'cubic')][-1]:.2e}")
    lines.append(f"| {n} | " + " | ".join(cells) + " |")
text += "\n" + "\n".join(lines) + "\n"
# Adaptive refinement from 16 points (linear interpolation): the points it chose, and the errors.
adaptive = []  # (tolerance, points, {column: error})
for tol in ("3e-2", "1e-2", "3e-3", "1e-3"):
    rom = load(f"crank_adapt{tol}")
    log = open(f"{out}/crank_adapt{tol}.build.log").read()
    found = re.search(r"wrote \S+ \((\d+) points", log)
    if rom is None or not found:
        continue
    adaptive.append((tol, int(found.group(1)), {c: errors(rom, fom, c)[0] for c in columns}))
lines = ["### Slider-crank C, adaptive refinement from 16 points (linear interpolation)", "",
         "`gmp-build --refine-tol TOL`: RMS error / RMS of the full model.", "",
         "| tolerance | grid points | " + " | ".join(columns) + " |", "|---" * (2 + len(columns)) + "|"]
for tol, n, e in adaptive:
    lines.append(f"| {tol} | {n} | " + " | ".join(f"{e[c]:.2e}" for c in columns) + " |")
text += "\n" + "\n".join(lines) + "\n"
fig, ax = plt.subplots(figsize=(6.5, 4.5))
for (c, k), v in curves.items():
    ax.loglog(points, v, "o-" if k == "linear" else "s--", label=f"{c}, {k}")
for c in columns:
    if adaptive:
        ax.loglog([n for _, n, _ in adaptive], [e[c] for _, _, e in adaptive], "^:", label=f"{c}, adaptive")
ax.loglog(points, [curves[("x_B", "linear")][0] * (points[0] / n) ** 2 for n in points], "k:", lw=0.8, label="slope -2")
ax.set_xlabel("grid points per turn")
ax.set_ylabel("RMS error / RMS of the full model")
ax.grid(alpha=0.3, which="both")
ax.legend(fontsize=7)
ax.set_title("Slider-crank C: GMP's error against the grid")
fig.tight_layout()
fig.savefig(f"{out}/crank_refinement.png", dpi=120)
plt.close(fig)

# GMP against a fixed basis: errors, build time and cost per step side by side.
def seconds(log, pattern):
    path = f"{out}/{log}"
    found = re.search(pattern, open(path).read()) if os.path.exists(path) else None
    return float(found.group(1)) if found else float("nan")


lines = ["### GMP against a fixed basis", "",
         "The modes of the initial configuration kept for the whole motion: carried by the bodies' rotations and "
         "made admissible at each point (fixed, a body-level reduction), or frozen in the world frame (frozen). "
         "RMS error / RMS of the full model; the build's wall time on 2 ranks; gmp-sim's cost per step.", "",
         "| case | basis | errors | build [s] | step [µs] |", "|---|---|---|---|---|"]
for case, fom_name, base, cols in [("slider-crank C", "crank_fom", "crank_e2_itrue_strue", ["w_mid", "x_B", "torque"]),
                                   ("slider-crank M", "motor_fom", "motor_e2_itrue_strue", ["phi1", "w_mid", "x_B"]),
                                   ("spin-up", "spin_fom", "spin_e2_ifalse_strue", ["tip_w", "tip_u"])]:
    fom = load(fom_name)
    for basis, name in [("GMP", base), ("fixed", base + "_fixed"), ("frozen", base + "_frozen")]:
        rom = load(name)
        cells = ", ".join(f"{c} {errors(rom, fom, c)[0]:.2e}" for c in cols) if rom is not None else "diverges"
        build = seconds(f"{name}.build.log", r"wall time ([0-9.]+) s")
        step = seconds(f"{name}.sim.log", r"([0-9.]+) us per step")
        lines.append(f"| {case} | {basis} | {cells} | {build:.3f} | {step:.3f} |")
text += "\n" + "\n".join(lines) + "\n"

compare_plot("crank_fom", ["crank_e2_itrue_strue", "crank_e2_itrue_strue_fixed", "crank_e2_itrue_strue_frozen"],
             ["w_mid", "torque"], "Slider-crank C: GMP against a fixed basis", "crank_fixed_basis.png")
compare_plot("crank_fom", ["crank_e2_itrue_strue", "crank_e2_itrue_sfalse"], ["w_mid", "x_B", "torque"],
             "Slider-crank C: GMP against the full model", "crank_rom_vs_fom.png")
compare_plot("motor_fom", ["motor_e2_itrue_strue"], ["phi1_dot", "w_mid", "x_B"],
             "Slider-crank M: GMP against the full model", "motor_rom_vs_fom.png")
compare_plot("spin_fom", ["spin_e2_ifalse_strue", "spin_e2_ifalse_sfalse"], ["tip_w", "tip_u"],
             "Spin-up: GMP with and without stress stiffening", "spin_rom_vs_fom.png")
open(f"{out}/reduced_mechanisms.md", "w").write(text)
print(text)
