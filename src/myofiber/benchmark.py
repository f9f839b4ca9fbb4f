"""The engine benchmark behind `myofiber bench` (simulation layer: it stands
on protocols and engine; benchmarks/bench_engine.py extends it).

Case: one isotonic replicate (activation by the ODE alone, then the
force-controlled loading phase, train continuing), timed over the loading
phase after a warm-up compilation.  Reported in the same process: events/s
of the whole coupled replicate, of the motors alone (R_active frozen at the
replicate's mean, no ODE) and their ratio.  Rates are given per second of
wall time and per second of this thread's CPU time: on a shared machine the
CPU time is the steadier of the two (a disturbed run only looks slower).
"""

from __future__ import annotations

import time

import numpy as np

from . import engine, protocols


def timed_loading(ps, act, load_pN, seed, cpu=False, **kw):
    """(PhaseResult, seconds) of one loading phase from the activation `act`:
    wall seconds, or (wall, CPU) seconds with cpu=True."""
    t1, c1 = time.perf_counter(), time.thread_time()
    res = engine.run_phase(ps, act.y, act.t_ms, ps["loading_duration"], act.spikes, act.t_off_ms,
                           "force", load_pN, seed=seed, **kw)
    wall, c = time.perf_counter() - t1, time.thread_time() - c1
    return (res, (wall, c)) if cpu else (res, wall)


def run(ps, frequency_hz, load_pN, seed, repeat, out=print):
    """Time `repeat` replicates, whole and motors alone; print per replicate
    and the medians.  Returns (events/s whole, events/s motors, ratio)."""
    t_c = time.perf_counter()
    act = protocols.activation(ps, frequency_hz, ps["loading_duration"])
    r0, _ = timed_loading(ps, act, load_pN, seed)  # warm-up / compile
    timed_loading(ps, act, load_pN, seed, r_active_fixed=float(np.nanmean(r0.R_active)))
    out(f"warm-up (compile/load cache, activation): {time.perf_counter() - t_c:.2f} s")
    whole, motors = [], []
    for r in range(repeat):
        res, (wall, cpu) = timed_loading(ps, act, load_pN, seed + r, cpu=True)
        ne = res.diagnostics["n_events"]
        r_mean = float(np.nanmean(res.R_active))
        res_m, (wall_m, cpu_m) = timed_loading(ps, act, load_pN, seed + r, cpu=True,
                                               r_active_fixed=r_mean)
        ne_m = res_m.diagnostics["n_events"]
        whole.append((ne / wall, ne / cpu))
        motors.append((ne_m / wall_m, ne_m / cpu_m))
        out(f"replicate {r}: events {ne}  wall {wall:.4f} s (CPU {cpu:.4f} s)  "
            f"events/s {ne / wall:,.0f}  slipped {res.slipped} | motors alone (R_active = "
            f"{r_mean:.3f}): events {ne_m}  wall {wall_m:.4f} s  events/s {ne_m / wall_m:,.0f}")
    ew, ec = (float(np.median([x[k] for x in whole])) for k in (0, 1))
    mw, mc = (float(np.median([x[k] for x in motors])) for k in (0, 1))
    out(f"{'(medians)':34s} {'per wall s':>12} {'per CPU s':>12}")
    out(f"{'events/s, whole coupled replicate':34s} {ew:12,.0f} {ec:12,.0f}")
    out(f"{'events/s, motors alone':34s} {mw:12,.0f} {mc:12,.0f}")
    out(f"{'ratio whole / motors alone':34s} {ew / mw:12.2f} {ec / mc:12.2f}")
    return ew, mw, ew / mw
