"""The engine benchmark behind `myofiber bench` (simulation layer: it stands
on protocols and engine; benchmarks/bench_engine.py extends it).

Case: one isotonic replicate (activation by the ODE alone, then the
force-controlled loading phase, train continuing), timed over the loading
phase after a warm-up compilation.  Reported in the same process: events/s
of the whole coupled replicate, of the motors alone (R_active frozen at the
replicate's mean, no ODE) and their ratio.
"""

from __future__ import annotations

import time

import numpy as np

from . import engine, protocols


def timed_loading(ps, act, load_pN, seed, **kw):
    """(PhaseResult, wall seconds) of one loading phase from the activation `act`."""
    t1 = time.perf_counter()
    res = engine.run_phase(ps, act.y, act.t_ms, ps["loading_duration"], act.spikes, act.t_off_ms,
                           "force", load_pN, seed=seed, **kw)
    return res, time.perf_counter() - t1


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
        res, wall = timed_loading(ps, act, load_pN, seed + r)
        ne = res.diagnostics["n_events"]
        r_mean = float(np.nanmean(res.R_active))
        res_m, wall_m = timed_loading(ps, act, load_pN, seed + r, r_active_fixed=r_mean)
        ne_m = res_m.diagnostics["n_events"]
        whole.append(ne / wall)
        motors.append(ne_m / wall_m)
        out(f"replicate {r}: events {ne}  wall {wall:.4f} s  events/s {ne / wall:,.0f}  "
            f"slipped {res.slipped} | motors alone (R_active = {r_mean:.3f}): events {ne_m}  "
            f"wall {wall_m:.4f} s  events/s {ne_m / wall_m:,.0f}")
    ew, em = float(np.median(whole)), float(np.median(motors))
    out(f"events/s, whole coupled replicate (median): {ew:,.0f}")
    out(f"events/s, motors alone (median):            {em:,.0f}")
    out(f"ratio whole / motors alone:                 {ew / em:.2f}")
    return ew, em, ew / em
