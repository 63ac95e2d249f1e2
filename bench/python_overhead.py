#!/usr/bin/python3
"""Per-call overhead of the Python bindings against the C++ call, in the same process.

    PYTHONPATH=build/python taskset -c 1 /usr/bin/python3 bench/python_overhead.py

For each quantity: the median time of one call from Python (timeit, 15 repeats), the median of
the same evaluation timed inside C++ (a loop over compute_model_plant, eqs. 5-8, which every
model-plant quantity runs), and their difference, the overhead of crossing into Python and back
(argument conversion, the returned numpy array). Then the batch call J_d_batch over N
configurations, per configuration.
"""
import statistics
import timeit

import numpy as np

import spacehil

REPEATS = 15
CALLS = 20000


def median_per_call(stmt, number=CALLS):
    return statistics.median(t / number for t in timeit.repeat(stmt, number=number, repeat=REPEATS))


def main():
    m = spacehil.model("iiwa14")
    theta = np.ascontiguousarray(m.theta_default)
    r_s = np.zeros(3)
    Th = np.zeros(3)
    cpp = statistics.median(m._cpp_seconds_per_plant_call(theta, CALLS) for _ in range(REPEATS))
    rows = []
    for name, stmt in [
        ("J_d(theta)", lambda: m.J_d(theta)),
        ("J_d(theta, r_s, Theta_s)", lambda: m.J_d(theta, r_s, Th)),
        ("H3(theta)", lambda: m.H3(theta)),
        ("fk(theta)", lambda: m.fk(theta)),
    ]:
        py = median_per_call(stmt)
        rows.append((name, py, cpp if name != "fk(theta)" else None))
    # The plant's update (what a Python loop calls every cycle) and a read of J_d from it.
    sc = spacehil.Scenario.paper()
    plant = spacehil.ModelPlant(sc)
    plant.reset(theta)
    th = [theta + 1e-6 * k for k in range(2)]
    k = [0]

    def update():
        k[0] ^= 1
        plant.update(th[k[0]], 0.001)
    rows.append(("ModelPlant.update(theta, dt)", median_per_call(update), None))
    rows.append(("ModelPlant.J_d()", median_per_call(plant.J_d), None))
    print("%-30s %12s %12s %12s %8s" % ("call", "Python [us]", "C++ [us]", "overhead", "ratio"))
    for name, py, c in rows:
        if c is None:
            print("%-30s %12.3f %12s %12s %8s" % (name, py * 1e6, "-", "-", "-"))
        else:
            print("%-30s %12.3f %12.3f %12.3f %8.2f" % (name, py * 1e6, c * 1e6, (py - c) * 1e6, py / c))
    for N in (1, 10, 100, 1000):
        thetas = theta + np.random.default_rng(1).uniform(-0.1, 0.1, (N, m.n))
        per = median_per_call(lambda: m.J_d_batch(thetas), number=max(1, CALLS // N)) / N
        print("J_d_batch N=%-5d per config %8.3f us (C++ alone %.3f us, ratio %.2f)"
              % (N, per * 1e6, cpp * 1e6, per / cpp))


if __name__ == "__main__":
    main()
