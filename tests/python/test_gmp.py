"""The Python module gmp against the runtime's other faces and closed forms.

Run by ctest (python_module) with PYTHONPATH=build/python, GMP_DB_DIR (the builder fixture's
databases) and GMP_BIN_DIR (gmp-sim):
    PYTHONPATH=build/python GMP_DB_DIR=build/tests/db GMP_BIN_DIR=build/bin /usr/bin/python3 tests/python/test_gmp.py
"""
import csv
import math
import os
import subprocess
import tempfile
import unittest

import numpy as np

import gmp

DB = os.environ["GMP_DB_DIR"]
BIN = os.environ["GMP_BIN_DIR"]


def db(name):
    return os.path.join(DB, name)


def gmp_sim(database, *args):
    """gmp-sim's CSV of a database as a dict of columns (an independent program on the runtime)."""
    with tempfile.TemporaryDirectory() as tmp:
        out = os.path.join(tmp, "out.csv")
        subprocess.run([os.path.join(BIN, "gmp-sim"), database, "-o", out, *args], check=True,
                       capture_output=True)
        with open(out) as f:
            rows = list(csv.reader(f))
    return {name: np.array([float(r[j]) for r in rows[1:]]) for j, name in enumerate(rows[0])}


class Tables(unittest.TestCase):
    def test_the_crank_database_as_arrays(self):
        d = gmp.read_database(db("crank_np2.h5"))
        self.assertEqual(d["version"], 2)
        self.assertEqual(d["outputs"], ["phi1", "w_mid", "x_B", "torque"])
        # One period of the crank angle in 64 equal steps, without its end.
        np.testing.assert_allclose(d["theta"], 2 * math.pi * np.arange(64) / 64, rtol=0, atol=1e-15)
        self.assertEqual(d["M"].shape, (64, 4, 4))
        self.assertEqual(d["Y"].shape, (64, 4, 4))
        # Mass-normalized eigenmodes, inertial modes M-orthonormalized to them: M = I.
        np.testing.assert_allclose(d["M"], np.broadcast_to(np.eye(4), (64, 4, 4)), atol=1e-10)
        K = d["K"]
        self.assertLess(np.abs(K - np.transpose(K, (0, 2, 1))).max(), 1e-9 * np.abs(K).max())
        # The rod's first bending mode: near the pinned-pinned 203 Hz all round the turn.
        hz = np.sqrt(d["K"][:, 0, 0]) / (2 * math.pi)
        self.assertTrue(np.all(np.abs(hz - 203.2) < 3.0), hz)
        # The rigid part of x_B and its exact slope against the closed form of the kinematics.
        th, L1, L2 = d["theta"], 0.15, 0.30
        root = np.sqrt(L2 ** 2 - (L1 * np.sin(th)) ** 2)
        np.testing.assert_allclose(d["y0"][:, 2], L1 * np.cos(th) + root, atol=1e-12)
        np.testing.assert_allclose(d["dy0"][:, 2], -L1 * np.sin(th) - L1 ** 2 * np.sin(th) * np.cos(th) / root,
                                   atol=1e-9)

    def test_the_arms_database_of_two_coordinates(self):
        # Two coordinates: the points on their axes (theta1 invariant, 3 samples), and each
        # per-coordinate table with its coordinate dimensions after the grid index.
        d = gmp.read_database(db("arm.h5"))
        self.assertEqual(d["n_coordinates"], 2)
        np.testing.assert_allclose(d["axes"]["theta1"], -math.pi / 2 + math.pi / 6 * np.arange(-1, 2), atol=1e-15)
        self.assertEqual(d["theta"].shape, (99, 2))
        self.assertEqual(d["G1"].shape, (99, 2, 6, 6))
        self.assertEqual(d["H"].shape, (99, 2, 2, 6, 6))
        self.assertEqual(d["g2"].shape, (99, 3, 6))
        # H_ij = H_ji transposed, and the rigid inertia m0 symmetric and positive definite.
        np.testing.assert_allclose(d["H"][:, 0, 1], np.transpose(d["H"][:, 1, 0], (0, 2, 1)), atol=1e-12)
        self.assertTrue(np.all(np.linalg.eigvalsh(d["m0"]) > 0))
        with self.assertRaisesRegex(gmp.Error, "gmp_reset_inputs"):
            gmp.Runtime(db("arm.h5")).reset()

    def test_case_s_from_python_as_gmp_sim_runs_it(self):
        # Both joints free, the servos in the step: Python sets each servo's reference and steps
        # (run, the fused call without the GIL); gmp-sim, an independent program on the same
        # runtime, must give the same numbers. m2 has its coordinate dimensions.
        d = gmp.read_database(db("arm_servo.h5"))
        self.assertEqual(d["m2"].shape, (99, 2, 3, 6))
        rt = gmp.Runtime(db("arm_servo.h5"))
        self.assertEqual(rt.n_coordinates, 2)
        self.assertFalse(rt.imposed)
        self.assertEqual(rt.inputs, ["theta1_force", "theta1_ref", "theta1_ref_dot",
                                     "theta2_force", "theta2_ref", "theta2_ref_dot"])
        h, n = rt.step_size, 2000
        t = h * np.arange(0, n + 1)
        tau = np.minimum(t / 1.0, 1.0)
        s = tau ** 3 * (10 - 15 * tau + 6 * tau ** 2)
        ds = 30 * tau ** 2 * (1 - tau) ** 2 / 1.0
        U = np.zeros((n + 1, 6))
        U[:, 1], U[:, 2] = -math.pi / 2 + math.pi / 2 * s, math.pi / 2 * ds
        U[:, 4], U[:, 5] = math.pi / 2 * s, math.pi / 2 * ds
        for k, name in enumerate(rt.inputs):
            rt.set_input(name, U[0, k])
        rt.reset_coordinates(0.0, [-math.pi / 2, 0.0], [0.0, 0.0])
        Y = rt.run(U[1:])
        ref = gmp_sim(db("arm_servo.h5"), "--t-end", str(n * h))
        for j, name in enumerate(rt.outputs):
            np.testing.assert_allclose(Y[:, j], ref[name][1:], rtol=0, atol=1e-12 * (1 + np.abs(ref[name]).max()),
                                       err_msg=name)
        theta, rate = rt.coordinates()
        self.assertAlmostEqual(theta[1], Y[-1, rt.outputs.index("theta2")], places=14)
        with self.assertRaises(KeyError):
            rt.set_force_gradient("theta3", 1.0, 0.0)
        with self.assertRaisesRegex(gmp.Error, "gmp_reset_coordinates"):
            rt.reset_inputs(0.0)

    def test_the_stored_scenario_is_case_s_in_closed_form(self):
        # The servos' references of case S, rest-to-rest over T (s = 10 tau^3 - 15 tau^4 + 6 tau^5),
        # from the database's /scenario; and changed as gmp-sim's --set changes them.
        rt = gmp.Runtime(db("arm_servo.h5"))
        t = np.linspace(0.0, 2.5, 11)

        def inputs(T2):
            U = np.zeros((len(t), 6))
            for col, start, T in ((1, -math.pi / 2, 1.0), (4, 0.0, T2)):
                tau = np.minimum(t / T, 1.0)
                U[:, col] = start + math.pi / 2 * tau ** 3 * (10 - 15 * tau + 6 * tau ** 2)
                U[:, col + 1] = math.pi / 2 * 30 * tau ** 2 * (1 - tau) ** 2 / T
            return U

        np.testing.assert_allclose(rt.scenario_inputs(t), inputs(1.0), rtol=0, atol=1e-14)
        theta, rate = rt.scenario_start()
        np.testing.assert_allclose(theta, [-math.pi / 2, 0.0], atol=1e-15)
        np.testing.assert_array_equal(rate, [0.0, 0.0])
        self.assertEqual(rt.scenario_end_time, 2.0)
        rt.set_scenario(["coordinates.theta2.motion.duration=0.5", "integrator.t_end=1"])
        np.testing.assert_allclose(rt.scenario_inputs(t), inputs(0.5), rtol=0, atol=1e-13)
        self.assertEqual(rt.scenario_end_time, 1.0)
        with self.assertRaisesRegex(gmp.Error, "frequency: is not used by kind \"rest_to_rest\""):
            rt.set_scenario(["integrator.t_end=3", "coordinates.theta2.motion.frequency=1"])
        self.assertEqual(rt.scenario_end_time, 1.0, "a refused change changes nothing")

    def test_a_damaged_path_is_a_gmp_error(self):
        with self.assertRaises(gmp.Error) as e:
            gmp.read_database(db("no_such.h5"))
        self.assertIn("no_such.h5", str(e.exception))


class Simulation(unittest.TestCase):
    def test_run_is_the_step_loop_and_gmp_sims_run(self):
        # Case M from rest with no host force: run() (the loop in C++), step() one by one, and
        # gmp-sim on the same database.
        rt = gmp.Runtime(db("crank_motor.h5"))
        self.assertEqual(rt.inputs, ["phi1_force"])
        self.assertFalse(rt.imposed)
        n = 2000
        rt.reset()
        Y = rt.run(np.zeros((n, 1)))
        self.assertEqual(Y.shape, (n, len(rt.outputs)))
        rt.reset()
        Z = np.array([rt.step(np.zeros(1)) for _ in range(n)])
        np.testing.assert_array_equal(Y, Z)
        self.assertAlmostEqual(rt.time, n * rt.step_size, delta=1e-15)
        delta, delta_dot = rt.state()
        self.assertEqual(delta.shape, (rt.n_modes,))
        sim = gmp_sim(db("crank_motor.h5"), "--t-end", repr(n * rt.step_size))
        for j, name in enumerate(rt.outputs):
            np.testing.assert_allclose(Y[:, j], sim[name][1:n + 1], rtol=1e-14, atol=1e-15 * np.abs(Y[:, j]).max(),
                                       err_msg=name)
        self.assertGreater(Y[-1, 0], 0.0, "the motor turns the crank")

    def test_the_host_force_holds_the_crank(self):
        # The motor's stall torque is 10 N m: a host force of -10 N m on the crank at rest keeps it
        # there (the torque balance of the θ equation, as in the C API's test). Set before the reset,
        # the force enters the initial accelerations too.
        rt = gmp.Runtime(db("crank_motor.h5"))
        rt.set_input("phi1_force", -10.0)
        rt.reset()
        Y = rt.run(np.full((100, 1), -10.0))
        self.assertLess(abs(Y[-1, rt.outputs.index("phi1")]), 1e-9)

    def test_errors_carry_the_runtimes_message(self):
        with self.assertRaises(ValueError):
            gmp.Runtime(db("crank_motor.h5"), interpolation="quadratic")
        rt = gmp.Runtime(db("crank_motor.h5"), interpolation="cubic")
        with self.assertRaises(gmp.Error) as e:
            rt.step(np.zeros(1))
        self.assertIn("gmp_reset first", str(e.exception))
        rt.reset()
        with self.assertRaises(ValueError):
            rt.run(np.zeros((3, 2)))
        with self.assertRaises(KeyError):
            rt.set_input("torque", 1.0)
        with self.assertRaises(gmp.Error) as e:
            rt.step(np.array([math.nan]))
        self.assertIn("phi1_force = nan", str(e.exception))
        # The slider beam's grid is [0.15, 0.25] m: θ outside it is refused, never extrapolated.
        beam = gmp.Runtime(db("2eig.h5"))
        with self.assertRaises(gmp.Error) as e:
            beam.reset(theta=1.0)
        self.assertIn("outside", str(e.exception))


if __name__ == "__main__":
    unittest.main()
