"""gmp-fom's and gmp-sim's ParaView series, read back with VTK (the library ParaView is built on).

Each frame must load with vtkXMLPolyDataReader, the collection's times must be those of the CSV's
rows, and the geometry must agree with numbers from outside the writer: the rigid configuration
(positions minus deflections) with closed forms of the kinematics, and the deflections with the
outputs that gmp-fom and the runtime compute on their own paths (the CSV columns).

Run by ctest (paraview_output) with PYTHONPATH=build/python (the module gmp, to read a grid),
GMP_DB_DIR (the builder fixture's databases), GMP_BIN_DIR and GMP_SOURCE_DIR:
    PYTHONPATH=build/python GMP_DB_DIR=build/tests/db GMP_BIN_DIR=build/bin GMP_SOURCE_DIR=. \
        /usr/bin/python3 tests/python/test_paraview.py
"""
import csv
import math
import os
import subprocess
import tempfile
import unittest
import xml.etree.ElementTree as ET

import numpy as np
from vtkmodules.util.numpy_support import vtk_to_numpy
from vtkmodules.vtkIOXML import vtkXMLPolyDataReader

import gmp

DB = os.environ["GMP_DB_DIR"]
BIN = os.environ["GMP_BIN_DIR"]
SRC = os.environ["GMP_SOURCE_DIR"]


def run(program, *args):
    return subprocess.run([os.path.join(BIN, program), *map(str, args)], capture_output=True, text=True)


def read_csv(path):
    with open(path) as f:
        rows = list(csv.reader(f))
    return {name: np.array([float(r[j]) for r in rows[1:]]) for j, name in enumerate(rows[0])}


def run_series(tmp, name, program, source, t_end, frames):
    """Runs gmp-fom (source: an input) or gmp-sim (a database) with --paraview: (CSV, .pvd)."""
    out, pvd = os.path.join(tmp, name + ".csv"), os.path.join(tmp, name + ".pvd")
    r = run(program, source, "-o", out, "--t-end", t_end, "--paraview", pvd, "--frames", frames)
    assert r.returncode == 0, r.stderr
    return out, pvd


def read_series(pvd):
    """The frames of a .pvd as (time, points, deflection, part per cell, lines, vertices)."""
    frames = []
    for ds in ET.parse(pvd).getroot().iter("DataSet"):
        reader = vtkXMLPolyDataReader()
        reader.SetFileName(os.path.join(os.path.dirname(pvd), ds.get("file")))
        reader.Update()
        poly = reader.GetOutput()
        assert reader.GetErrorCode() == 0, ds.get("file")
        assert poly.GetNumberOfPoints() > 0, ds.get("file")
        points = vtk_to_numpy(poly.GetPoints().GetData())
        deflection = vtk_to_numpy(poly.GetPointData().GetArray("deflection"))
        part = vtk_to_numpy(poly.GetCellData().GetArray("part"))
        lines = vtk_to_numpy(poly.GetLines().GetConnectivityArray())
        verts = vtk_to_numpy(poly.GetVerts().GetConnectivityArray())
        frames.append(dict(t=float(ds.get("timestep")), points=points, deflection=deflection, part=part,
                           lines=lines, verts=verts, n_verts=poly.GetNumberOfVerts()))
    return frames


class SpinUp(unittest.TestCase):
    """The beam on the hub (L = 10 m, 8 elements): rigidly at angle theta, deflected by tip_u, tip_w in
    the hub frame (outputs in the rotor frame: the runtime's are exact in theta too, as their rigid
    part is zero and their linearization the same at every angle)."""

    def check(self, csv_path, pvd, grid_h=0.0, samples=4 * 8, L=10.0, every=100):
        """grid_h: the database's grid spacing. The frames' deflection R(theta) Psi(theta) delta
        interpolates the turning modes linearly, so its direction strays from the rotor frame's by up
        to h^2/8 rad between grid points (the runtime's outputs have no such error)."""
        c = read_csv(csv_path)
        frames = read_series(pvd)
        self.assertEqual(len(frames), (len(c["t"]) - 1) // every + 1)
        s = L * np.arange(samples + 1) / samples
        for n, f in enumerate(frames):
            row = n * every
            self.assertEqual(f["t"], c["t"][row])
            th = c["theta"][row]
            beam = f["lines"]
            np.testing.assert_array_equal(beam, np.arange(samples + 1))
            rigid = f["points"][beam] - f["deflection"][beam]
            np.testing.assert_allclose(rigid[:, 0], s * math.cos(th), atol=1e-12 * L)
            np.testing.assert_allclose(rigid[:, 1], s * math.sin(th), atol=1e-12 * L)
            tip = f["deflection"][beam[-1]]
            tip_hub = (math.cos(th) * tip[0] + math.sin(th) * tip[1], -math.sin(th) * tip[0] + math.cos(th) * tip[1])
            tol = 1e-9 * max(1e-6, abs(c["tip_w"]).max()) + grid_h ** 2 / 8 * np.linalg.norm(tip)
            self.assertAlmostEqual(tip_hub[0], c["tip_u"][row], delta=tol)
            self.assertAlmostEqual(tip_hub[1], c["tip_w"][row], delta=tol)
        # The run did turn the beam and deflect it.
        self.assertGreater(c["theta"][-1], 0.01)
        self.assertGreater(abs(frames[-1]["deflection"][:, 1]).max(), 1e-5)

    def test_full_and_reduced(self):
        with tempfile.TemporaryDirectory() as tmp:
            self.check(*run_series(tmp, "fom", "gmp-fom", os.path.join(SRC, "inputs/spin_up.toml"), 2, 20))
            out, pvd = run_series(tmp, "rom", "gmp-sim", os.path.join(DB, "spin_up.h5"), 2, 20)
            theta = gmp.read_database(os.path.join(DB, "spin_up.h5"))["theta"]
            self.check(out, pvd, grid_h=theta[1] - theta[0])


class SliderCrank(unittest.TestCase):
    """Case C: crank tip A at L1 (cos phi1, sin phi1), the rod from A to the block, the block on the x axis."""

    def check(self, csv_path, pvd, tol_outputs):
        """Rigid positions against the closed form; the deflected block and w_mid against the CSV to
        tol_outputs (the runtime's outputs interpolate y0 and Y linearly in theta, the frames use
        the exact rho(theta))."""
        L1, L2 = 0.15, 0.30
        c = read_csv(csv_path)
        frames = read_series(pvd)
        self.assertGreater(len(frames), 5)
        worst = 0.0
        for f in frames:
            row = int(np.argmin(abs(c["t"] - f["t"])))
            self.assertEqual(c["t"][row], f["t"])
            phi = c["phi1"][row]
            rod = f["lines"]
            self.assertEqual(len(rod), 4 * 8 + 1)
            rigid = f["points"] - f["deflection"]
            a = f["points"][rod[0]]
            np.testing.assert_allclose(rigid[rod[0], :2], [L1 * math.cos(phi), L1 * math.sin(phi)], atol=1e-12)
            np.testing.assert_allclose(a[:2], [L1 * math.cos(phi), L1 * math.sin(phi)], atol=1e-12)
            # Vertices in input order: crank centre and its point A, the block, then the joints O, A, B,
            # guide (at their frames b); the block's part is 2 (the third body).
            block = f["verts"][list(f["part"][:f["n_verts"]]).index(2)]
            x_rigid = L1 * math.cos(phi) + math.sqrt(L2 ** 2 - (L1 * math.sin(phi)) ** 2)
            np.testing.assert_allclose(rigid[block, :2], [x_rigid, 0.0], atol=1e-12)
            self.assertAlmostEqual(f["points"][block][1], 0.0, delta=1e-12)
            worst = max(worst, abs(f["points"][block][0] - c["x_B"][row]))
            # The rod's far end is at the block (revolute B).
            np.testing.assert_allclose(f["points"][rod[-1]], f["points"][block], atol=1e-9)
            # Its midpoint's deflection across the chord A -> B is the output w_mid (+ to the left).
            chord = f["points"][rod[-1]][:2] - a[:2]
            left = np.array([-chord[1], chord[0]]) / np.linalg.norm(chord)
            mid = f["points"][rod[len(rod) // 2]][:2]
            worst = max(worst, abs(float(left @ (mid - a[:2])) - c["w_mid"][row]))
        self.assertLess(worst, tol_outputs)
        print(f"{pvd}: outputs of the frames against the CSV to {worst:.2e} m")

    def test_full_and_reduced(self):
        with tempfile.TemporaryDirectory() as tmp:
            self.check(*run_series(tmp, "fom", "gmp-fom", os.path.join(SRC, "inputs/slider_crank.toml"), 0.03, 10), 1e-12)
            out, pvd = run_series(tmp, "rom", "gmp-sim", os.path.join(DB, "crank_np2.h5"), 0.03, 10)
            # The runtime's x_B interpolates the rigid x_B(phi1) by cubic Hermite polynomials with
            # its exact slope: within h^4/384 max|x_B^(4)| of the exact one, while the frames put it
            # at the exact rho(phi1); both interpolate the deflection linearly, Psi delta against
            # Y delta, which differ by up to h^2/8 of the deflection.
            theta = gmp.read_database(os.path.join(DB, "crank_np2.h5"))["theta"]
            h = theta[1] - theta[0]
            e = 1e-2
            phi = np.linspace(0, 2 * math.pi, 20001)
            x = lambda p: 0.15 * np.cos(p) + np.sqrt(0.3 ** 2 - (0.15 * np.sin(p)) ** 2)
            d4 = abs(x(phi - 2 * e) - 4 * x(phi - e) + 6 * x(phi) - 4 * x(phi + e) + x(phi + 2 * e)).max() / e ** 4
            deflection = max(abs(f["deflection"]).max() for f in read_series(pvd))
            self.check(out, pvd, 1.05 * h ** 4 / 384 * d4 + h ** 2 / 8 * deflection)


class Errors(unittest.TestCase):
    def test_a_failed_or_refused_run_writes_nothing(self):
        with tempfile.TemporaryDirectory() as tmp:
            out, pvd = os.path.join(tmp, "rom.csv"), os.path.join(tmp, "rom.pvd")
            # A database built with --no-psi has no deformed shape to draw.
            r = run("gmp-sim", os.path.join(DB, "few_split.h5"), "-o", out, "--paraview", pvd)
            self.assertEqual(r.returncode, 2)
            self.assertIn("rebuild it without --no-psi", r.stderr)
            # Not a .pvd; a folder that does not exist.
            r = run("gmp-fom", os.path.join(SRC, "inputs/spin_up.toml"), "-o", out, "--paraview",
                    os.path.join(tmp, "a.vtp"))
            self.assertEqual(r.returncode, 2)
            self.assertIn(".pvd", r.stderr)
            r = run("gmp-fom", os.path.join(SRC, "inputs/spin_up.toml"), "-o", out, "--paraview",
                    os.path.join(tmp, "no", "a.pvd"))
            self.assertEqual(r.returncode, 2)
            self.assertEqual(os.listdir(tmp), [])


if __name__ == "__main__":
    unittest.main()
