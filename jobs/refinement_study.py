#!/usr/bin/env python3
"""Table and plot of the refinement study (jobs/refinement_study.sh).

Usage: refinement_study.py RUNS.csv OUT_DIR
For every run: RMS and max error of the tip displacement against the full model (relative to its
RMS and max), and the RMS difference to the 6401-point reference database with cubic
interpolation, split at the element nodes (the interpolation error alone, relative to the full
model's RMS); and per mode set and interpolation the grid points each kind of grid (uniform,
uniform split at the nodes, adaptive) needs for a target error. Writes OUT_DIR/table.md and
OUT_DIR/error_vs_points.png, and prints both tables.
"""
import csv
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def tip(path):
    return np.genfromtxt(path, delimiter=",", names=True)["tip_w"]


def main(runs_csv, out):
    runs = list(csv.DictReader(open(runs_csv)))
    cache = {}

    def get(p):
        if p not in cache:
            cache[p] = tip(p)
        return cache[p]

    rows = []
    for r in runs:
        rom, fom, ref = get(r["rom_csv"]), get(r["fom_csv"]), get(r["ref_csv"])
        rms_f = np.sqrt(np.mean(fom**2))
        rows.append(
            dict(
                r,
                points=int(r["points"]),
                rms=np.sqrt(np.mean((rom - fom) ** 2)) / rms_f,
                max=np.abs(rom - fom).max() / np.abs(fom).max(),
                interp_err=np.sqrt(np.mean((rom - ref) ** 2)) / rms_f,
            )
        )
    lines = [
        "| mode set | grid | points | interpolation | RMS error | max error | interpolation error | database | build | per step |",
        "|---|---|---|---|---|---|---|---|---|---|",
    ]
    for r in rows:
        lines.append(
            f"| {r['set']} | {r['grid']} | {r['points']} | {r['interp']} | {100 * r['rms']:.3f} % | "
            f"{100 * r['max']:.3f} % | {100 * r['interp_err']:.4f} % | {int(r['db_bytes']) / 1024:.0f} KiB | "
            f"{float(r['build_s']):.2f} s | {float(r['us_per_step']):.3f} µs |"
        )
    table = "\n".join(lines) + "\n"

    # Points needed for a given interpolation error, per kind of grid: the series sorted by points,
    # from the coarsest grid after which every finer one stays below the target, interpolated
    # log-log with the grid before it.
    kinds = (("uniform", lambda g: g == "uniform"), ("uniform split", lambda g: g == "uniform split"),
             ("adaptive", lambda g: g.startswith("adaptive")))
    sets = sorted({r["set"] for r in rows})
    targets = (1e-3, 1e-4)

    def needed(series, target):
        series = sorted(series, key=lambda r: r["points"])
        for k, r in enumerate(series):
            if all(x["interp_err"] <= target for x in series[k:]):
                if k == 0:
                    return f"≤ {r['points']}"
                p0, e0, p1, e1 = series[k - 1]["points"], series[k - 1]["interp_err"], r["points"], r["interp_err"]
                if e1 <= 0 or e0 <= e1:
                    return f"{p1}"
                return f"{np.exp(np.log(p0) + (np.log(e0 / target)) / np.log(e0 / e1) * np.log(p1 / p0)):.0f}"
        return f"> {series[-1]['points']}" if series else "-"

    need = ["| mode set | interpolation | target error | " + " | ".join(k for k, _ in kinds) + " |",
            "|---|---|---|" + "---|" * len(kinds)]
    for s in sets:
        for interp in ("linear", "cubic"):
            for target in targets:
                cells = [needed([r for r in rows if r["set"] == s and r["interp"] == interp and f(r["grid"])], target)
                         for _, f in kinds]
                need.append(f"| {s} | {interp} | {100 * target:g} % | " + " | ".join(cells) + " |")
    need_table = "\n".join(need) + "\n"
    with open(f"{out}/table.md", "w") as f:
        f.write(
            "RMS and max error against the full model (relative to its RMS and max); interpolation error: "
            "RMS difference to the 6401-point database split at the nodes (cubic), relative to the full "
            "model's RMS. Build: wall time of gmp-build on 2 ranks without the mpirun start-up. "
            "'uniform split': the uniform grid with each element node replaced by a pair of points "
            "(gmp-build --split-nodes); 'adaptive EPS': gmp-build --refine-tol EPS from 11 points.\n\n"
        )
        f.write(table)
        f.write("\nGrid points needed for an interpolation error at or below the target (log-log "
                "interpolation between the studied grids):\n\n")
        f.write(need_table)
    print(table, end="")
    print()
    print(need_table, end="")

    # One column per mode set: error against the full model (top) and interpolation error (bottom).
    fig, axes = plt.subplots(2, len(sets), figsize=(5 * len(sets), 8.5), squeeze=False)
    styles = {"uniform": ("o", "tab:blue"), "uniform split": ("s", "tab:green"), "adaptive": ("*", "tab:red")}
    for col, s in enumerate(sets):
        for row, key, title in ((0, "rms", "RMS error against the full model"),
                                (1, "interp_err", "interpolation error")):
            ax = axes[row][col]
            for kind, f in kinds:
                marker, color = styles[kind]
                for interp, line in (("linear", "-"), ("cubic", "--")):
                    series = sorted((r for r in rows if r["set"] == s and r["interp"] == interp and f(r["grid"])),
                                    key=lambda r: r["points"])
                    if series:
                        ax.loglog([r["points"] for r in series], [r[key] for r in series], line + marker,
                                  color=color, ms=6 if marker == "*" else 4,
                                  mfc="none" if interp == "cubic" else color, label=f"{kind}, {interp}")
            ax.set_xlabel("grid points")
            ax.set_ylabel("relative error")
            ax.set_title(f"{s}: {title}")
            ax.grid(True, which="both", alpha=0.3)
    axes[1][0].legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(f"{out}/error_vs_points.png", dpi=100)
    print(f"refinement_study: wrote {out}/table.md and {out}/error_vs_points.png")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
