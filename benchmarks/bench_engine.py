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


def timed(ps, act, load, seed, **kw):
    return benchmark.timed_loading(ps, act, load, seed, **kw)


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
    ps = resolve("paper")
    act = activation(ps)
    timed(ps, act, 100.0, 0)  # compile / load the cache
    timed(ps, act, 100.0, 0, r_active_fixed=0.45)
    rows = []
    for r in range(args.reps):
        res, wall = timed(ps, act, 100.0, 1 + r)
        rows.append((res.diagnostics["n_events"], res.diagnostics["n_null_events"], wall, res.slipped,
                     np.nanmean(res.R_active)))
    ev = np.array([x[0] for x in rows])
    walls = np.array([x[2] for x in rows])
    r_mean = float(np.mean([x[4] for x in rows]))
    n_ode, t_ode = min((ode_only(ps, act) for _ in range(3)), key=lambda x: x[1])
    print("\n== benchmark case: paper, 40 Hz, 100 pN, 0.5 s loading ==")
    print(f"events per replicate     {ev.mean():.0f}  (rejected binding proposals {np.mean([x[1] for x in rows]):.0f})")
    print(f"wall per replicate       median {np.median(walls):.4f} s, min {walls.min():.4f} s")
    print(f"events per second        {np.median(ev / walls):,.0f}")
    print(f"  ODE alone (grid only)  {t_ode:.4f} s for {n_ode} steps ({t_ode / n_ode * 1e6:.2f} us/step)")
    ps_lazy = ps.with_overrides("ode_sync_every_event=false")
    w2 = []
    e2 = []
    for r in range(args.reps):
        res, wall = timed(ps_lazy, act, 100.0, 1 + r)
        w2.append(wall)
        e2.append(res.diagnostics["n_events"])
    print(f"  ode_sync_every_event=false: median {np.median(w2):.4f} s, {np.median(np.array(e2) / np.array(w2)):,.0f} events/s")
    w3 = []
    e3 = []
    for r in range(args.reps):
        res, wall = timed(ps, act, 100.0, 1 + r, r_active_fixed=r_mean)
        w3.append(wall)
        e3.append(res.diagnostics["n_events"])
    print(f"  motors alone (R_active frozen at {r_mean:.3f}, no ODE): median {np.median(w3):.4f} s, "
          f"{np.median(np.array(e3) / np.array(w3)):,.0f} events/s")

    print("\n== cost per event vs Nm (N_sites and load scaled with Nm) ==")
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
            res, wall = timed(psn, actn, load, 10 + r, r_active_fixed=r_mean)
            if res.slipped:
                continue
            cm.append(wall / res.diagnostics["n_events"])
            evs.append(res.diagnostics["n_events"])
            res, wall = timed(psn, actn, load, 10 + r)
            if not res.slipped:
                cw.append(wall / res.diagnostics["n_events"])
        cmu = np.median(cm) * 1e6
        base = cmu if nm == 38 else base
        print(f"{nm:5d} {ns:8d} {load:7.1f} {np.median(evs):8.0f} {cmu:16.3f} {np.median(cw) * 1e6:18.3f}"
              f"   (motors: x{cmu / base:.2f} vs Nm=38)")


if __name__ == "__main__":
    main()
