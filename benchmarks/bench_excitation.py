"""Excitation speed (issue 2): 0.5 s of a 100 Hz train after the first call's
compilation, as wall time and as a ratio against scipy's LSODA (rtol 1e-6)
on the same equations in the same process.

Target: under 0.1 s wall and at least 50x faster than LSODA.

    python benchmarks/bench_excitation.py [--repeat N]

Best of N runs for ROS2, best of N // 3 for LSODA (the machine is shared:
a disturbed run only ever looks slower).
"""

import argparse
import time

import numpy as np
from scipy.integrate import solve_ivp

from myofiber import excitation as E
from myofiber import params as P


def numba_run(rec, y0, spikes, t_end, ws):
    y = y0.copy()
    return E.advance(y, 0.0, t_end, rec, spikes, t_end, ws), y


def lsoda_run(rec, y0, spikes, t_end):
    def f(t, y):
        d = np.empty(35)
        E.rhs(t, y, rec, spikes, t_end, d)
        return d
    # integrate piecewise between spike onsets so LSODA sees no jump of V
    y = y0.copy()
    edges = [s for s in spikes if s < t_end] + [t_end]
    nfev = 0
    for a, b in zip(edges[:-1], edges[1:]):
        sol = solve_ivp(f, (a, b), y, method="LSODA", rtol=1e-6, atol=1e-9)
        y = sol.y[:, -1]
        nfev += sol.nfev
    return nfev, y


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=9)
    args = ap.parse_args()
    ps = P.resolve("paper")
    rec = ps.to_record()
    y0 = E.rest_state(ps, rec)
    t_end = 500.0
    spikes = E.spike_train(100.0, 0.0, t_end)
    ws = E.make_workspace(rec)
    numba_run(rec, y0, spikes, t_end, ws)  # compile / load cache
    lsoda_run(rec, y0, spikes, 20.0)
    best = np.inf
    for _ in range(args.repeat):
        t = time.perf_counter()
        nsteps, y_nb = numba_run(rec, y0, spikes, t_end, ws)
        best = min(best, time.perf_counter() - t)
    t_ls = np.inf
    for _ in range(max(1, args.repeat // 3)):  # best of a few: the machine is shared
        t = time.perf_counter()
        nfev, y_ls = lsoda_run(rec, y0, spikes, t_end)
        t_ls = min(t_ls, time.perf_counter() - t)
    d_nb = E.derived_outputs(y_nb[None], ps)["R_active"][0]
    d_ls = E.derived_outputs(y_ls[None], ps)["R_active"][0]
    print(f"ROS2 (numba): 0.5 s of 100 Hz in {best * 1e3:.1f} ms wall, {nsteps} steps "
          f"({best / nsteps * 1e6:.2f} us/step)")
    print(f"LSODA rtol 1e-6: {t_ls * 1e3:.1f} ms wall, {nfev} rhs evaluations")
    print(f"speed-up: {t_ls / best:.0f}x   (targets: < 100 ms, >= 50x)")
    print(f"R_active at 0.5 s: ROS2 {d_nb:.6f}, LSODA {d_ls:.6f}")


if __name__ == "__main__":
    main()
