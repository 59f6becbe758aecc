#!/usr/bin/env python3
"""Table and plot of the refinement study (jobs/refinement_study.sh).

Usage: refinement_study.py RUNS.csv OUT_DIR
For every run: RMS and max error of the tip displacement against the full model (relative to its
RMS and max), and the RMS difference to the 6401-point reference database with cubic
interpolation (the interpolation error alone, relative to the full model's RMS). Writes
OUT_DIR/table.md and OUT_DIR/error_vs_points.png, and prints the table.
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
    with open(f"{out}/table.md", "w") as f:
        f.write(
            "RMS and max error against the full model (relative to its RMS and max); interpolation error: "
            "RMS difference to the 6401-point database (cubic), relative to the full model's RMS. "
            "Build: wall time of gmp-build on 2 ranks without the mpirun start-up.\n\n"
        )
        f.write(table)
    print(table, end="")

    fig, axes = plt.subplots(1, 2, figsize=(12, 4.5))
    sets = sorted({r["set"] for r in rows})
    colors = dict(zip(sets, ["tab:blue", "tab:red", "tab:green", "tab:purple"]))
    for ax, key, title in (
        (axes[0], "rms", "RMS error against the full model"),
        (axes[1], "interp_err", "interpolation error (against 6401 points)"),
    ):
        for s in sets:
            for interp, style in (("linear", "-o"), ("cubic", "--s")):
                u = sorted((r for r in rows if r["set"] == s and r["interp"] == interp and r["grid"] == "uniform"),
                           key=lambda r: r["points"])
                ax.loglog([r["points"] for r in u], [r[key] for r in u], style, color=colors[s], ms=4,
                          label=f"{s}, {interp}")
                a = sorted((r for r in rows if r["set"] == s and r["interp"] == interp and r["grid"].startswith("adaptive")),
                           key=lambda r: r["points"])
                if a:
                    ax.loglog([r["points"] for r in a], [r[key] for r in a], "*", color=colors[s], ms=10,
                              mfc="none" if interp == "cubic" else colors[s],
                              label=f"{s}, {interp}, adaptive")
        ax.set_xlabel("grid points")
        ax.set_ylabel("relative error")
        ax.set_title(title)
        ax.grid(True, which="both", alpha=0.3)
    axes[1].legend(fontsize=7, ncol=2)
    fig.tight_layout()
    fig.savefig(f"{out}/error_vs_points.png", dpi=110)
    print(f"refinement_study: wrote {out}/table.md and {out}/error_vs_points.png")


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2])
