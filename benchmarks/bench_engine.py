"""Benchmark of the cross-bridge engine (issue 3; numbers in NOTES-engine.md).

1. The benchmark case: one isotonic replicate, paper set, 40 Hz, 100 pN
   (0.5 s ODE-only activation, then 0.5 s force-controlled loading with the
   train continuing): events, events per second, wall time of the loading
   phase; split into the excitation ODE alone and the motors alone
   (R_active frozen, no ODE).
2. Cost per event for Nm = 38, 76, 152, 304 (N_sites scaled with Nm so the
   thin filament still covers the motors, load scaled with Nm), motors only
   (R_active frozen at the benchmark's mean) and with the ODE.

Run: python benchmarks/bench_engine.py [--reps N]
"""

from __future__ import annotations

import argparse
import platform
import time

import numpy as np

from myofiber import benchmark
from myofiber import excitation as ex
from myofiber import protocols
from myofiber.params import resolve


def activation(ps, f_hz=40.0):
    """The isotonic protocol's activation phase (myofiber.protocols)."""
    return protocols.activation(ps, f_hz, ps["loading_duration"])


def timed(ps, act, load, seed, cpu=False, **kw):
    return benchmark.timed_loading(ps, act, load, seed, cpu=cpu, **kw)


def ode_only(ps, act):
    """The excitation ODE over the loading phase on the same step schedule."""
    rec = ps.to_record()
    y = act.y.copy()
    ws = ex.make_workspace(rec)
    t = time.perf_counter()
    n = ex.advance(y, act.t_ms, act.t_off_ms, rec, act.spikes, act.t_off_ms, ws)
    return n, time.perf_counter() - t


def main(argv=None):
    ap = argparse.ArgumentParser()
    ap.add_argument("--reps", type=int, default=5)
    args = ap.parse_args(argv)
    print(f"python {platform.python_version()}, {platform.processor() or platform.machine()}, one core")
    print("times are CPU seconds of this thread (the machine is shared; wall in parentheses)")
    ps = resolve("paper")
    act = activation(ps)
    timed(ps, act, 100.0, 0)  # compile / load the cache
    timed(ps, act, 100.0, 0, r_active_fixed=0.45)
    rows = []
    for r in range(args.reps):
        res, (wall, cpu) = timed(ps, act, 100.0, 1 + r, cpu=True)
        dg = res.diagnostics
        rows.append((dg["n_events"], dg["n_null_events"], cpu, wall, np.nanmean(res.R_active),
                     dg["n_grid_steps"], dg["n_ode_partial_steps"], dg["n_ode_ahead_steps"]))
    ev, cpu, wall = (np.array([x[k] for x in rows]) for k in (0, 2, 3))
    r_mean = float(np.mean([x[4] for x in rows]))
    n_ode, t_ode = min((ode_only(ps, act) for _ in range(3)), key=lambda x: x[1])
    print("\n== benchmark case: paper, 40 Hz, 100 pN, 0.5 s loading ==")
    print(f"events per replicate     {ev.mean():.0f}  (rejected binding proposals {np.mean([x[1] for x in rows]):.0f})")
    print(f"ODE steps per replicate  grid {np.mean([x[5] for x in rows]):.0f}, partial {np.mean([x[6] for x in rows]):.0f}, "
          f"ahead again {np.mean([x[7] for x in rows]):.0f}")
    print(f"time per replicate       median {np.median(cpu):.4f} s ({np.median(wall):.4f} s wall)")
    print(f"events per second        {np.median(ev / cpu):,.0f} ({np.median(ev / wall):,.0f} per wall s)")
    print(f"  ODE alone (grid only)  {t_ode:.4f} s wall for {n_ode} steps ({t_ode / n_ode * 1e6:.2f} us/step)")
    c3, e3 = [], []
    for r in range(args.reps):
        res, (wall, c) = timed(ps, act, 100.0, 1 + r, cpu=True, r_active_fixed=r_mean)
        c3.append(c)
        e3.append(res.diagnostics["n_events"])
    print(f"  motors alone (R_active frozen at {r_mean:.3f}, no ODE): median {np.median(c3):.4f} s, "
          f"{np.median(np.array(e3) / np.array(c3)):,.0f} events/s")

    print("\n== cost per event vs Nm (N_sites and load scaled with Nm; CPU time) ==")
    print(f"{'Nm':>5} {'N_sites':>8} {'load':>7} {'events':>8} {'us/event motors':>16} {'us/event with ODE':>18}")
    base = None
    for nm in (38, 76, 152, 304):
        ns = int(round(223 * nm / 76))
        psn = resolve("paper", overrides=[f"Nm={nm}", f"N_sites={ns}"])
        actn = activation(psn)
        load = 100.0 * nm / 76
        timed(psn, actn, load, 0, r_active_fixed=r_mean)
        cm, cw, evs = [], [], []
        for r in range(args.reps):
            res, (_, c) = timed(psn, actn, load, 10 + r, cpu=True, r_active_fixed=r_mean)
            if res.slipped:
                continue
            cm.append(c / res.diagnostics["n_events"])
            evs.append(res.diagnostics["n_events"])
            res, (_, c) = timed(psn, actn, load, 10 + r, cpu=True)
            if not res.slipped:
                cw.append(c / res.diagnostics["n_events"])
        cmu = np.median(cm) * 1e6
        base = cmu if nm == 38 else base
        print(f"{nm:5d} {ns:8d} {load:7.1f} {np.median(evs):8.0f} {cmu:16.3f} {np.median(cw) * 1e6:18.3f}"
              f"   (motors: x{cmu / base:.2f} vs Nm=38)")


if __name__ == "__main__":
    main()
