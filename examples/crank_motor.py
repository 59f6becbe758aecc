"""The motor-driven slider-crank (case M) from Python: opens its database, runs the scenario it
stores (0.15 s) in one call (the loop in C++, through the C API), prints the last w_mid (the last row of gmp-sim's output) and,
given a second argument, plots the rod's mid-span deflection and the crank's speed.

    mpirun -np 2 build/bin/gmp-build inputs/slider_crank_motor.toml -o crank.h5
    PYTHONPATH=build/python /usr/bin/python3 examples/crank_motor.py crank.h5 crank.png
"""
import sys

import numpy as np

import gmp

path = sys.argv[1] if len(sys.argv) > 1 else "crank.h5"
rt = gmp.Runtime(path)                    # interpolation="linear" (the default) or "cubic"
theta0, rate0 = rt.scenario_start()       # the scenario the database stores: phi1 at rest, 0
rt.reset_coordinates(0.0, theta0, rate0)  # t0 = 0
steps = round(rt.scenario_end_time / rt.step_size)  # 0.15 s at the database's h = 2e-5 s
t = rt.step_size * np.arange(1, steps + 1)
Y = rt.run(rt.scenario_inputs(t))         # phi1_force = 0: the motor alone drives it
w_mid = Y[:, rt.outputs.index("w_mid")]
print("t = %g s: w_mid = %.6g m" % (rt.time, w_mid[-1]))

if len(sys.argv) > 2:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, (a, b) = plt.subplots(2, 1, sharex=True, figsize=(7, 5))
    a.plot(t, 1e3 * w_mid)
    a.set_ylabel("w_mid [mm]")
    b.plot(t, Y[:, rt.outputs.index("phi1_dot")])
    b.set_ylabel("phi1_dot [rad/s]")
    b.set_xlabel("t [s]")
    fig.suptitle("slider-crank M, reduced (%d modes)" % rt.n_modes)
    fig.savefig(sys.argv[2], dpi=100)
    print("wrote " + sys.argv[2])
