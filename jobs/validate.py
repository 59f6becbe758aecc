#!/usr/bin/env python3
"""Compares reduced runs with the full model: plots and a Markdown table (jobs/validate.sh).

Usage: validate.py OUT_DIR SET [SET ...]
Reads OUT_DIR/fom.csv and OUT_DIR/rom_<SET>_<linear|cubic>.csv; writes OUT_DIR/<SET>_tip.png,
OUT_DIR/<SET>_error.png and OUT_DIR/table.md, and prints the table. Errors are relative to the
full model's RMS (RMS error, and its parts below and above 100 Hz, split by FFT after removing the straight line
through the end values) and maximum.
"""
import sys

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt
import numpy as np

SPLIT_HZ = 100.0


def load(path):
    d = np.genfromtxt(path, delimiter=",", names=True)
    return d["t"], d["tip_w"]


def low_pass(e, h):
    """Part of e below SPLIT_HZ: the straight line through its end values (counted as low
    frequency) plus the FFT low-pass of the rest, which then is periodic and does not ring."""
    ramp = np.linspace(e[0], e[-1], len(e))
    spec = np.fft.rfft(e - ramp)
    freq = np.fft.rfftfreq(len(e), h)
    return ramp + np.fft.irfft(np.where(freq < SPLIT_HZ, spec, 0), len(e))


def save_plot(path, t, curves, ylabel, title):
    """One figure against time: curves are (values, line style, colour, width, label)."""
    fig, ax = plt.subplots(figsize=(8, 4))
    for y, style, color, width, label in curves:
        ax.plot(t, y, style, color=color, lw=width, label=label)
    ax.set_xlabel("time [s]")
    ax.set_ylabel(ylabel)
    ax.set_title(title)
    ax.grid(True, alpha=0.3)
    ax.legend()
    fig.tight_layout()
    fig.savefig(path, dpi=110)
    plt.close(fig)


def measures(rom, ref, h):
    e = rom - ref
    low = low_pass(e, h)
    rms_ref = np.sqrt(np.mean(ref**2))
    return {
        "rms": np.sqrt(np.mean(e**2)) / rms_ref,
        "max": np.abs(e).max() / np.abs(ref).max(),
        "low": np.sqrt(np.mean(low**2)) / rms_ref,
        "high": np.sqrt(np.mean((e - low) ** 2)) / rms_ref,
    }, e, low


def main(out, sets):
    t, ref = load(f"{out}/fom.csv")
    h = t[1] - t[0]
    rows = []
    for s in sets:
        curves = {}
        for interp in ("linear", "cubic"):
            tr, rom = load(f"{out}/rom_{s}_{interp}.csv")
            m, e, low = measures(rom, ref, h)
            rows.append((s, interp, m))
            curves[interp] = (rom, e, low)
        rom, e, low = curves["linear"]
        tip_plot = [(ref * 1e6, "-", "k", 1.2, "full model (DAE)"),
                    (rom * 1e6, "--", "tab:red", 1.2, f"GMP reduced ({s}, linear)")]
        save_plot(f"{out}/{s}_tip.png", t, tip_plot, "tip displacement [µm]",
                  f"Slider beam, mode set {s}: lateral displacement of the loaded end")
        error_plot = [(e * 1e9, "-", "tab:blue", 0.8, "error (reduced − full)"),
                      (low * 1e9, "-", "tab:orange", 1.5, f"its part below {SPLIT_HZ:g} Hz")]
        save_plot(f"{out}/{s}_error.png", t, error_plot, "error of the tip displacement [nm]",
                  f"Approximation error, mode set {s} (linear interpolation)")

    lines = [
        f"| mode set | interpolation | RMS error | max error | RMS below {SPLIT_HZ:g} Hz | RMS above {SPLIT_HZ:g} Hz |",
        "|---|---|---|---|---|---|",
    ]
    for s, interp, m in rows:
        lines.append(
            f"| {s} | {interp} | {100 * m['rms']:.3f} % | {100 * m['max']:.3f} % | "
            f"{100 * m['low']:.3f} % | {100 * m['high']:.3f} % |"
        )
    table = "\n".join(lines) + "\n"
    with open(f"{out}/table.md", "w") as f:
        f.write("Errors of the tip displacement relative to the full model's RMS (max: to its maximum).\n\n")
        f.write(table)
    print(table, end="")


if __name__ == "__main__":
    if len(sys.argv) < 3:
        sys.exit(__doc__)
    main(sys.argv[1], sys.argv[2:])
