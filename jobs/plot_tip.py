#!/usr/bin/env python3
"""Plots tip displacements from t,tip_w CSV files (gmp-fom, gmp-sim) into one PNG.

Usage: python3 jobs/plot_tip.py OUT.png FILE.csv[:label] [FILE.csv[:label] ...]
The first file is drawn solid, the others dashed (the paper's convention: full model solid).
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np


def main(argv):
    if len(argv) < 3:
        sys.exit(__doc__)
    out = argv[1]
    fig, ax = plt.subplots(figsize=(8, 4.5))
    for i, spec in enumerate(argv[2:]):
        path, _, label = spec.partition(":")
        data = np.genfromtxt(path, delimiter=",", names=True)
        ax.plot(data["t"], data["tip_w"] * 1e6, "-" if i == 0 else "--", label=label or path)
    ax.set_xlabel("time [s]")
    ax.set_ylabel("lateral displacement of the tip [µm]")
    ax.set_title("Slider beam: tip displacement w(L, t)")
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(out, dpi=120)
    print(f"plot_tip: wrote {out}")


if __name__ == "__main__":
    main(sys.argv)
