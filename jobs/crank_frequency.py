#!/usr/bin/env python3
"""The slider-crank rod's bending frequency under rotation: full model, reduced model and an
independent chain of point masses (jobs/chain_model.py), side by side (docs/validation.md, "A free coordinate
(case M)": why case M misses its target).

Case C's crank is started in 0.01 s and, separately, in 0.02 s; after the start both turn at the
same speed, and the difference of their w_mid at the same crank angle (the second run shifted by
half the difference of the starts) is a free vibration of the rod alone: the forced response
cancels. Its mean frequency is counted from its zero crossings after t = 0.03 s. At 10 rad/s it is
the rod's frequency at rest; at 150 rad/s the rotation shifts it.

    bash jobs/crank_frequency.sh      (builds if needed; writes results/crank_frequency.{md,png})
"""
import math
import os
import subprocess
import sys
import tempfile
from concurrent.futures import ProcessPoolExecutor

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import chain_model  # noqa: E402

STARTS = (0.01, 0.02)  # s: the two starts; the second's crank angle lags by (0.02 − 0.01) / 2 × Ω
SPEEDS = (10.0, 150.0)  # rad/s: near rest, and the case's speed
PINNED_PINNED_HZ = math.pi / (2 * chain_model.L2 ** 2) * math.sqrt(
    chain_model.E * chain_model.INERTIA / (chain_model.RHO * chain_model.AREA))


def free_vibration(t_a, w_a, t_b, w_b, shift=0.5 * (STARTS[1] - STARTS[0]), t0=0.03):
    """The free vibration w_a(t) − w_b(t + shift) for t ≥ t0: arrays t, d."""
    keep = (t_a >= t0) & (t_a + shift <= t_b[-1])
    t = t_a[keep]
    return t, w_a[keep] - np.interp(t + shift, t_b, w_b)


def mean_frequency(t, d):
    """Mean frequency [Hz] of an oscillating signal from its first and last zero crossings."""
    s = np.signbit(d)
    i = np.nonzero(s[:-1] != s[1:])[0]
    if len(i) < 3:
        raise ValueError("fewer than three zero crossings")
    tc = t[i] - d[i] * (t[i + 1] - t[i]) / (d[i + 1] - d[i])
    return (len(tc) - 1) / (2.0 * (tc[-1] - tc[0]))


def read_csv(path):
    data = np.genfromtxt(path, delimiter=",", names=True)
    return data["t"], data["w_mid"]


def frequency_of(runs):
    """{speed: Hz} from {(speed, start): (t, w_mid)}."""
    out = {}
    for speed in SPEEDS:
        ta, wa = runs[(speed, STARTS[0])]
        tb, wb = runs[(speed, STARTS[1])]
        out[speed] = mean_frequency(*free_vibration(ta, wa, tb, wb))
    return out


def motion_sets(speed, start):
    return ["--set", f"coordinates.phi1.motion.speed={speed}", "--set", f"coordinates.phi1.motion.duration={start}"]


def run_full(bin_dir, source, workdir, extra=()):
    runs = {}
    for speed in SPEEDS:
        for start in STARTS:
            out = os.path.join(workdir, f"fom_{speed}_{start}.csv")
            subprocess.run([os.path.join(bin_dir, "gmp-fom"), os.path.join(source, "inputs/slider_crank.toml"), "-o", out,
                            *motion_sets(speed, start), *extra], check=True, stdout=subprocess.DEVNULL,
                           stderr=subprocess.DEVNULL)
            runs[(speed, start)] = read_csv(out)
    return runs


def run_reduced(bin_dir, source, workdir, tag, build_sets=()):
    db = os.path.join(workdir, f"{tag}.h5")
    env = dict(os.environ, OMPI_ALLOW_RUN_AS_ROOT="1", OMPI_ALLOW_RUN_AS_ROOT_CONFIRM="1")
    subprocess.run(["mpirun", "-np", "2", os.path.join(bin_dir, "gmp-build"), os.path.join(source, "inputs/slider_crank.toml"),
                    "-o", db, *build_sets], check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=env)
    runs = {}
    for speed in SPEEDS:
        for start in STARTS:
            out = os.path.join(workdir, f"{tag}_{speed}_{start}.csv")
            subprocess.run([os.path.join(bin_dir, "gmp-sim"), db, "-o", out, *motion_sets(speed, start)], check=True,
                           stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            runs[(speed, start)] = read_csv(out)
    return runs


def _chain(args):
    segments, speed, start = args
    t, _, w, _ = chain_model.simulate(segments, speed, start, 0.15)
    return (speed, start), (t, w)


def run_chain(segments, pool):
    jobs = [(segments, speed, start) for speed in SPEEDS for start in STARTS]
    return dict(pool.map(_chain, jobs))


def main():
    source = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    bin_dir = os.environ.get("GMP_BIN_DIR", os.path.join(source, "build/bin"))
    results = os.path.join(source, "results")
    os.makedirs(results, exist_ok=True)
    rows, signals = [], {}
    with tempfile.TemporaryDirectory() as work, ProcessPoolExecutor(2) as pool:
        # 1. The models: (label, runs).
        models = [("full model (gmp-fom, 8 elements)", run_full(bin_dir, source, work))]
        models.append(("reduced: 2 eigenmodes + 2 inertial, stiffening (default)", run_reduced(bin_dir, source, work, "default")))
        models.append(("reduced: 2 eigenmodes, stiffening",
                       run_reduced(bin_dir, source, work, "eig2", ["--set", "reduction.inertial_static_modes=false"])))
        models.append(("reduced: 2 eigenmodes + 2 inertial, stiffening's stress part only",
                       run_reduced(bin_dir, source, work, "stress", ["--set", 'reduction.prestress="stress"'])))
        models.append(("reduced: 2 eigenmodes, no stiffening",
                       run_reduced(bin_dir, source, work, "eig2_plain", ["--set", "reduction.inertial_static_modes=false",
                                                                        "--set", "reduction.stress_stiffening=false"])))
        for n in (20, 40, 80):
            print(f"crank_frequency: the chain of {n} segments (4 runs)", file=sys.stderr, flush=True)
            models.append((f"chain of point masses, {n} segments", run_chain(n, pool)))
        # 2. Their frequencies, and the free vibrations at speed for the plot.
        for label, runs in models:
            f = frequency_of(runs)
            rows.append((label, f[SPEEDS[0]], f[SPEEDS[1]], f[SPEEDS[1]] - f[SPEEDS[0]]))
            ta, wa = runs[(SPEEDS[1], STARTS[0])]
            tb, wb = runs[(SPEEDS[1], STARTS[1])]
            signals[label] = free_vibration(ta, wa, tb, wb)

    # 3. The table and the plot.
    lines = [f"Pinned-pinned closed form without the block: {PINNED_PINNED_HZ:.3f} Hz.", "",
             f"| model | f at {SPEEDS[0]:g} rad/s [Hz] | f at {SPEEDS[1]:g} rad/s [Hz] | shift [Hz] |", "|---|---|---|---|"]
    lines += [f"| {label} | {f0:.3f} | {f1:.3f} | {df:+.3f} |" for label, f0, f1, df in rows]
    text = "\n".join(lines) + "\n"
    print(text)
    with open(os.path.join(results, "crank_frequency.md"), "w") as fh:
        fh.write(text)
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    fig, ax = plt.subplots(figsize=(9, 4))
    for label, style in ((rows[0][0], dict(lw=2.5, alpha=0.5)), (rows[-1][0], dict(lw=0.9, ls="--")),
                         (rows[1][0], dict(lw=0.9))):
        t, d = signals[label]
        ax.plot(t, d * 1e3, label=label, **style)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("free vibration of w_mid [mm]")
    ax.set_xlim(0.115, 0.145)
    ax.set_title(f"Case C at {SPEEDS[1]:g} rad/s: started in {STARTS[0]:g} s minus started in {STARTS[1]:g} s, same crank angle")
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(results, "crank_frequency.png"), dpi=120)


if __name__ == "__main__":
    main()
