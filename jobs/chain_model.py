#!/usr/bin/env python3
"""An independent model of the slider-crank's rod (case C of docs/cases.md): a
chain of point masses, for checking gmp-fom and gmp-sim against a computation that shares no code
and no formulation with them.

The rod is cut into N segments. Its mass is lumped at the N + 1 nodes (half a segment's at each
end, the block's m_B added to the last node). Node 0 follows the crank tip A = L1 (cos φ1, sin φ1)
with the case's speed ramp; the last node is guided along the x axis (y = 0). The strain energy is
the discrete elastica: axial springs EA/l on each segment's stretch and bending springs EI/l on the
turning angle at each interior node (none at the pins). Velocity Verlet, explicit, with a step well
inside its stability limit (a third of a segment's axial wave transit time). Converges to the
continuous rod at O(1/N²).

    /usr/bin/python3 jobs/chain_model.py --segments 40 --speed 150 --duration 0.01 -o chain.csv

writes t,phi1,w_mid,x_B every 2e-5 s (w_mid as the case defines it: the rod's material midpoint
from the chord A -> B, + to the left). The number of segments must be even (a node at mid-span).
"""
import argparse
import math
import sys

import numpy as np

# Case C's numbers (docs/cases.md).
L1, L2 = 0.15, 0.30
E, RHO, AREA, INERTIA = 2.0e11, 7870.0, 6.4e-5, 3.41333e-10
M_BLOCK = 0.075552
OUTPUT_STEP = 2e-5


def crank_angle(t, speed, duration):
    """φ1(t) of the case's smooth start: Ω(t) = Ω_s (1 − cos(π t / T_s)) / 2, then Ω_s."""
    if t <= duration:
        return 0.5 * speed * (t - duration / math.pi * math.sin(math.pi * t / duration))
    return 0.5 * speed * duration + speed * (t - duration)


def simulate(segments, speed, duration, t_end):
    """The chain's motion from rest, straight, at φ1 = 0: arrays t, phi1, w_mid, x_B."""
    if segments < 2 or segments % 2:
        raise ValueError(f"segments must be even and >= 2, got {segments}")
    n = segments
    l = L2 / n
    kb, ka, mn = E * INERTIA / l, E * AREA / l, RHO * AREA * l
    mass = np.full(n + 1, mn)
    mass[0] = mass[-1] = 0.5 * mn
    mass[-1] += M_BLOCK
    wave = l / math.sqrt(E / RHO)  # a segment's axial transit time
    sub = math.ceil(OUTPUT_STEP / (wave / 3.0))
    dt = OUTPUT_STEP / sub
    x = np.linspace(L1, L1 + L2, n + 1)
    y = np.zeros(n + 1)
    vx = np.zeros(n + 1)
    vy = np.zeros(n + 1)

    def forces(x, y):
        ex, ey = np.diff(x), np.diff(y)
        r2 = ex * ex + ey * ey
        r = np.sqrt(r2)
        turn = np.diff(np.arctan2(ey, ex))
        turn = (turn + np.pi) % (2 * np.pi) - np.pi
        moment = kb * turn  # at the interior nodes
        dU_dangle = np.zeros(n)  # of each segment's angle
        dU_dangle[1:] += moment
        dU_dangle[:-1] -= moment
        gx = np.zeros(n + 1)
        gy = np.zeros(n + 1)
        cx, cy = -ey / r2 * dU_dangle, ex / r2 * dU_dangle  # angle's gradient w.r.t. the end node
        tension = ka * (r - l)
        cx += ex / r * tension
        cy += ey / r * tension
        gx[1:] += cx
        gy[1:] += cy
        gx[:-1] -= cx
        gy[:-1] -= cy
        return -gx, -gy

    fx, fy = forces(x, y)
    rows = int(round(t_end / OUTPUT_STEP))
    out = np.zeros((rows, 4))
    mid = n // 2
    for row in range(rows):
        for s in range(sub):
            t1 = (row * sub + s + 1) * dt
            vx += 0.5 * dt * fx / mass
            vy += 0.5 * dt * fy / mass
            x += dt * vx
            y += dt * vy
            phi = crank_angle(t1, speed, duration)
            x[0], y[0] = L1 * math.cos(phi), L1 * math.sin(phi)
            y[-1] = 0.0
            fx, fy = forces(x, y)
            vx += 0.5 * dt * fx / mass
            vy += 0.5 * dt * fy / mass
            vy[-1] = 0.0
        cx, cy = x[-1] - x[0], y[-1] - y[0]
        w = (cx * (y[mid] - y[0]) - cy * (x[mid] - x[0])) / math.hypot(cx, cy)
        out[row] = ((row + 1) * OUTPUT_STEP, phi, w, x[-1])
    return out[:, 0], out[:, 1], out[:, 2], out[:, 3]


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--segments", type=int, default=40)
    ap.add_argument("--speed", type=float, default=150.0, help="Ω_s [rad/s]")
    ap.add_argument("--duration", type=float, default=0.05, help="T_s [s]")
    ap.add_argument("--t-end", type=float, default=0.15)
    ap.add_argument("-o", "--output", required=True)
    a = ap.parse_args()
    try:
        cols = simulate(a.segments, a.speed, a.duration, a.t_end)
    except ValueError as e:
        sys.exit(f"chain_model: error: {e}")
    np.savetxt(a.output, np.column_stack(cols), delimiter=",", header="t,phi1,w_mid,x_B", comments="",
               fmt="%.17g")


if __name__ == "__main__":
    main()
