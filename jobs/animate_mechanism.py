#!/usr/bin/env python3
"""Animates a mechanism from two ParaView series (gmp-fom's and gmp-sim's --paraview), full and reduced
side by side, the deflections magnified by a stated factor; writes a GIF (matplotlib, Pillow).

    /usr/bin/python3 jobs/animate_mechanism.py FULL.pvd REDUCED.pvd OUT.gif [--title T]

Each frame draws the beams' centre lines at the rigid configuration plus k times the deflection
(thin grey: the rigid configuration, k = 0), rigid bodies as lines through their points, and the
bodies' points and the joints as dots. k makes the largest
deflection of the full run 8 % of the mechanism's size, rounded to 1, 2 or 5 times a power of ten.
The .vtp frames are read as the XML they are (no VTK needed).
"""
import argparse
import math
import os
import xml.etree.ElementTree as ET

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.animation import FuncAnimation, PillowWriter  # noqa: E402


def array(element):
    return np.array(element.text.split(), dtype=float)


def read_series(pvd):
    """[(t, points (n x 2), deflection (n x 2), lines [index arrays], vertices)] of a .pvd."""
    frames = []
    for ds in ET.parse(pvd).getroot().iter("DataSet"):
        piece = ET.parse(os.path.join(os.path.dirname(pvd), ds.get("file"))).getroot().find("PolyData/Piece")
        points = array(piece.find("Points/DataArray")).reshape(-1, 3)[:, :2]
        deflection = array(piece.find("PointData/DataArray[@Name='deflection']")).reshape(-1, 3)[:, :2]

        def cells(tag):
            conn = array(piece.find(f"{tag}/DataArray[@Name='connectivity']")).astype(int)
            offsets = array(piece.find(f"{tag}/DataArray[@Name='offsets']")).astype(int)
            return np.split(conn, offsets[:-1]) if len(offsets) else []

        verts = np.concatenate(cells("Verts"))
        part = array(piece.find("CellData/DataArray[@Name='part']")).astype(int)[:len(verts)]
        # A rigid body: the part of two or more vertices (its reference point and named points).
        bodies = [verts[part == p] for p in np.unique(part) if np.count_nonzero(part == p) > 1]
        frames.append((float(ds.get("timestep")), points, deflection, cells("Lines") + bodies, verts))
    return frames


def nice(x):
    """1, 2 or 5 times a power of ten, at most x (at least 1)."""
    if x <= 1:
        return 1
    e = 10 ** math.floor(math.log10(x))
    return max(m * e for m in (1, 2, 5) if m * e <= x)


def main():
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("full")
    p.add_argument("reduced")
    p.add_argument("out")
    p.add_argument("--title", default="")
    a = p.parse_args()
    full, reduced = read_series(a.full), read_series(a.reduced)
    n = min(len(full), len(reduced))
    if n == 0:
        raise SystemExit(f"animate_mechanism.py: no frames in {a.full} or {a.reduced}")
    for (tf, *_), (tr, *_) in zip(full, reduced):
        if abs(tf - tr) > 1e-12:
            raise SystemExit(f"animate_mechanism.py: the series' times differ ({tf} and {tr})")
    allpts = np.vstack([f[1] for f in full[:n]])
    size = np.ptp(allpts, axis=0).max()
    dmax = max(np.abs(f[2]).max() for f in full[:n])
    k = nice(0.08 * size / dmax) if dmax > 0 else 1
    lo, hi = allpts.min(axis=0) - 0.15 * size, allpts.max(axis=0) + 0.15 * size

    fig, axes = plt.subplots(1, 2, figsize=(10, 4.2))
    artists = []
    for ax, name in zip(axes, ("full model (gmp-fom)", "reduced model (gmp-sim)")):
        ax.set_title(name)
        ax.set_xlim(lo[0], hi[0])
        ax.set_ylim(lo[1], hi[1])
        ax.set_aspect("equal")
        ax.set_xlabel("x [m]")
        ax.grid(alpha=0.3)
        artists.append(dict(rigid=[], bent=[], dots=ax.plot([], [], "ko", ms=4)[0], ax=ax))
    axes[0].set_ylabel("y [m]")
    title = fig.suptitle("")

    def draw(i):
        out = []
        for art, series in zip(artists, (full, reduced)):
            t, pts, d, lines, verts = series[i]
            rigid = pts - d
            shown = rigid + k * d
            while len(art["rigid"]) < len(lines):
                art["rigid"].append(art["ax"].plot([], [], color="0.75", lw=1)[0])
                art["bent"].append(art["ax"].plot([], [], color="C0", lw=2.5)[0])
            for j, line in enumerate(lines):
                art["rigid"][j].set_data(rigid[line, 0], rigid[line, 1])
                art["bent"][j].set_data(shown[line, 0], shown[line, 1])
            art["dots"].set_data(shown[verts, 0], shown[verts, 1])
            out += art["rigid"] + art["bent"] + [art["dots"]]
        title.set_text(f"{a.title}  t = {full[i][0] * 1e3:.1f} ms, deflections x {k} (grey: undeformed)")
        return out

    anim = FuncAnimation(fig, draw, frames=n, blit=False)
    tmp = a.out + ".tmp.gif"
    anim.save(tmp, writer=PillowWriter(fps=15))
    os.replace(tmp, a.out)
    print(f"animate_mechanism.py: wrote {a.out} ({n} frames, deflections x {k})")


if __name__ == "__main__":
    main()
