"""Observables of docs/model/observables.md, each defined once, from the engine's records
(a `PhaseResult`, or anything with the same fields: the grid records `t`
(s), `x_load` (nm), `force` (pN), `R_active`, `n_attached`, `atp_cum`,
`f_mean_int` (pN*s per record interval), and per completed ATP cycle
`cycle_t_end` (s) and `cycle_swing` (nm)).

A slipped run has NaN observables; ensembles count it separately."""

from __future__ import annotations

import math

import numpy as np

ISOTONIC = ("velocity", "VB", "TB", "P_out", "P_in", "efficiency", "R_f", "d_mean", "f_mean",
            "R_active_mean", "n_attached_mean", "atp_rate", "n_cycles",
            "velocity_first_half", "velocity_second_half", "overlap_end")
UNITS = {
    "velocity": "nm/s", "VB": "1", "TB": "1", "P_out": "aW", "P_in": "aW", "efficiency": "1",
    "R_f": "1", "d_mean": "nm", "f_mean": "pN", "R_active_mean": "1", "n_attached_mean": "1",
    "atp_rate": "1/s", "n_cycles": "1", "load": "pN", "isometric_force": "pN",
    "time_to_peak": "ms", "t50": "ms", "return_time": "ms", "baseline": "pN", "peak_amplitude": "pN",
    "relaxation_half_time": "ms",
    "velocity_first_half": "nm/s", "velocity_second_half": "nm/s", "overlap_end": "nm",
    "net_work": "pN nm", "atp_per_cycle": "1", "loop_efficiency": "1", "net_power": "aW",
    "T0": "pN", "T1": "pN", "T2": "pN", "T1_rel": "1", "T2_rel": "1",
}
# CF long names, one per observable (docs/model/observables.md); ensembles and figure data use them
LONG_NAMES = {
    "velocity": "shortening velocity of the loaded node over the analysis window",
    "VB": "VB = shortening velocity / V_ref", "TB": "TB = load / T0",
    "P_out": "output power", "P_in": "power consumption (p0 x ATP hydrolyses / window)",
    "efficiency": "efficiency P_out / P_in", "R_f": "fraction of ATP cycles with a full swing (Ls)",
    "d_mean": "mean total swing per ATP cycle", "f_mean": "time-averaged mean force of attached motors",
    "R_active_mean": "time-averaged fraction of active regulatory units",
    "n_attached_mean": "time-averaged number of attached motors", "atp_rate": "ATP hydrolysis rate",
    "n_cycles": "ATP cycles completed in the analysis window",
    "velocity_first_half": "shortening velocity over the first half of the analysis window",
    "velocity_second_half": "shortening velocity over the second half of the analysis window",
    "overlap_end": "thin-filament length over the motor-bearing thick filament at the end of the window",
    "isometric_force": "length-clamp force (mean over the last isometric_average)",
    "net_work": "net work per cycle (-loop integral of F dx; > 0: the fibre does work)",
    "atp_per_cycle": "ATP hydrolyses per cycle", "loop_efficiency": "efficiency net work / (ATP x p0)",
    "net_power": "net power (net work x cycle frequency)",
    "T0": "isometric force before the step", "T1": "force at the step (elastic extreme)",
    "T2": "force after the quick recovery", "T1_rel": "T1 / T0", "T2_rel": "T2 / T0",
}
AW = 1000.0  # 1 aW = 1e-18 W = 1000 pN nm / s


def analysis_window(load_pN: float, ps) -> tuple[float, float]:
    """[t_ramp + window_offset, loading_duration] in s of the loading phase,
    t_ramp = T / load_rate (docs/model/observables.md)."""
    t0 = load_pN / ps["load_rate"] + ps["window_offset"]
    t1 = ps["loading_duration"]
    if not t1 > t0:
        raise ValueError(f"load {load_pN} pN: the ramp leaves no analysis window before {t1} s")
    return t0, t1


def _window_mask(t, t0, t1):
    return (t >= t0 - 1e-12) & (t <= t1 + 1e-12)


def shortening_velocity(t, x_load, t0, t1) -> float:
    """v = -slope (nm/s) of the least-squares line through the loaded node's
    displacement over [t0, t1] (shortening is motion towards the M-line, -x)."""
    m = _window_mask(t, t0, t1)
    if m.sum() < 2:
        return math.nan
    slope = np.polyfit(t[m], x_load[m], 1)[0]
    return -float(slope)


def hydrolyses_in_window(t, atp_cum, t0, t1) -> int:
    """ATP hydrolyses in (t0, t1], from the cumulative count on the grid."""
    i0 = int(np.searchsorted(t, t0 - 1e-12))
    i1 = int(np.searchsorted(t, t1 + 1e-12)) - 1
    return int(atp_cum[i1] - atp_cum[i0])


def power_input(n_hydrolyses: int, t0: float, t1: float, p0: float) -> float:
    """P_in = p0 * hydrolyses / window length (pN nm/s)."""
    return p0 * n_hydrolyses / (t1 - t0)


def cycle_statistics(cycle_t_end, cycle_swing, t0, t1, Ls) -> tuple[float, float, int]:
    """Cycles completed in [t0, t1]: (R_f = fraction whose total swing reached
    Ls, d_mean = mean total swing, n)."""
    m = (cycle_t_end >= t0) & (cycle_t_end <= t1)
    n = int(m.sum())
    if n == 0:
        return math.nan, math.nan, 0
    sw = cycle_swing[m]
    return float(np.mean(sw >= Ls * (1 - 1e-9))), float(sw.mean()), n


def mean_attached_force(t, f_mean_int, t0, t1) -> float:
    """Time average over [t0, t1] of the mean force of attached motors, from
    its integral per record interval (exact on grid-aligned windows)."""
    i0 = int(np.searchsorted(t, t0 - 1e-12))
    i1 = int(np.searchsorted(t, t1 + 1e-12)) - 1
    if i1 <= i0:
        return math.nan
    return float(np.sum(f_mean_int[i0 + 1:i1 + 1]) / (t[i1] - t[i0]))


def grid_mean(t, values, t0, t1) -> float:
    m = _window_mask(t, t0, t1)
    return float(np.mean(values[m])) if m.any() else math.nan


def filament_overlap(x_load_nm: float, ps) -> float:
    """Length (nm) of thin filament still over the motor-bearing part of the
    thick filament, the thin filament translated rigidly by the loaded node's
    displacement (its stretch, load / (EA/L) ~ a few nm, is neglected).  Thin
    nodes at j la + x, j = 0..N_sites-1; motors on the thick nodes of
    `layout.geometry` at m lm (docs/model/mechanics.md, docs/model/reference-set.md)."""
    from .layout import geometry

    _, motor_node = geometry(ps)
    y0, y1 = float(motor_node.min()) * ps["lm"], float(motor_node.max()) * ps["lm"]
    x0 = float(x_load_nm)
    x1 = x0 + (int(round(ps["N_sites"])) - 1) * ps["la"]
    return max(0.0, min(x1, y1) - max(x0, y0))


def half_window_velocities(t, x_load, t0, t1) -> tuple[float, float]:
    """Velocity (as `shortening_velocity`) over each half of [t0, t1]: a
    decelerating slide at light loads shows as unequal halves."""
    tm = 0.5 * (t0 + t1)
    return shortening_velocity(t, x_load, t0, tm), shortening_velocity(t, x_load, tm, t1)


def isotonic(res, load_pN: float, ps) -> dict[str, float]:
    """Every §9 observable of one isotonic run (NaN if it slipped)."""
    if res.slipped:
        out = {k: math.nan for k in ISOTONIC}
        out["TB"] = load_pN / ps["T0_ref"]
        return out
    t0, t1 = analysis_window(load_pN, ps)
    v = shortening_velocity(res.t, res.x_load, t0, t1)
    n_hyd = hydrolyses_in_window(res.t, res.atp_cum, t0, t1)
    p_out = load_pN * v
    p_in = power_input(n_hyd, t0, t1, ps["p0"])
    r_f, d_mean, n_cyc = cycle_statistics(res.cycle_t_end, res.cycle_swing, t0, t1, ps["Ls"])
    v1, v2 = half_window_velocities(res.t, res.x_load, t0, t1)
    i1 = int(np.searchsorted(res.t, t1 + 1e-12)) - 1
    return {
        "velocity": v,
        "VB": v / ps["V_ref"],
        "TB": load_pN / ps["T0_ref"],
        "P_out": p_out / AW,
        "P_in": p_in / AW,
        "efficiency": p_out / p_in if p_in > 0 else math.nan,
        "R_f": r_f,
        "d_mean": d_mean,
        "f_mean": mean_attached_force(res.t, res.f_mean_int, t0, t1),
        "R_active_mean": grid_mean(res.t, res.R_active, t0, t1),
        "n_attached_mean": grid_mean(res.t, res.n_attached, t0, t1),
        "atp_rate": n_hyd / (t1 - t0),
        "n_cycles": float(n_cyc),
        "velocity_first_half": v1,
        "velocity_second_half": v2,
        "overlap_end": filament_overlap(res.x_load[i1], ps),
    }


def isometric_force(res, ps) -> float:
    """Length-clamp force: mean force over the last `isometric_average` s
    (grid samples in (t_end - avg, t_end])."""
    if res.slipped:
        return math.nan
    t = res.t
    return float(np.mean(res.force[t > t[-1] - ps["isometric_average"] + 1e-12]))


def zero_velocity_load(loads, velocities) -> float:
    """The F-V zero-velocity ('isometric') load (docs/model/observables.md): linear
    interpolation between the two loads whose mean velocities bracket zero;
    if no load lengthens, the largest load at which runs still shorten."""
    loads = np.asarray(loads, float)
    v = np.asarray(velocities, float)
    order = np.argsort(loads)
    loads, v = loads[order], v[order]
    ok = np.isfinite(v)
    loads, v = loads[ok], v[ok]
    if loads.size == 0:
        return math.nan
    for i in range(loads.size - 1):
        if v[i] > 0 >= v[i + 1]:
            return float(loads[i] + v[i] * (loads[i + 1] - loads[i]) / (v[i] - v[i + 1]))
    if v[0] <= 0:
        return float(loads[0])  # lengthens (or stalls) at the smallest load
    return float(loads[v > 0].max())


def zero_velocity_bound(loads, velocities) -> str:
    """How far `zero_velocity_load` of the same curve is a bound: '' if it
    is bracketed (two loads bracket zero velocity, or a heavier load exists
    at which no run shortens without slipping: NaN mean); 'lower' if the
    largest load of the grid still shortens (the zero-velocity load is >=
    it); 'upper' if the smallest load already lengthens."""
    loads, v = np.asarray(loads, float), np.asarray(velocities, float)
    order = np.argsort(loads)
    v = v[order]
    ok = np.isfinite(v)
    if not ok.any():
        return ""
    vf = v[ok]
    if np.any((vf[:-1] > 0) & (vf[1:] <= 0)):
        return ""
    if vf[0] <= 0:
        return "upper"
    return "lower" if ok[-1] else ""


def efficiency_peak(v, eta) -> dict:
    """Peak efficiency η_max of a mean F-V curve, {"v", "eta", "edge"}:
    the largest mean efficiency against the mean velocity, refined by the
    vertex of the parabola through it and its two neighbours in velocity.
    A peak at the end of the grid is not refined: at the fastest point the
    peak velocity is a lower bound, at the slowest an upper bound ("edge";
    the efficiency itself a lower bound either way)."""
    v, eta = np.asarray(v, float), np.asarray(eta, float)
    ok = np.isfinite(v) & np.isfinite(eta)
    v, eta = v[ok], eta[ok]
    if v.size == 0:
        return {"v": math.nan, "eta": math.nan, "edge": ""}
    order = np.argsort(v)
    v, eta = v[order], eta[order]
    i = int(np.argmax(eta))
    if i == 0 or i == v.size - 1:
        edge = "" if v.size == 1 else ("lower" if i == v.size - 1 else "upper")
        return {"v": float(v[i]), "eta": float(eta[i]), "edge": edge}
    x, y = v[i - 1:i + 2], eta[i - 1:i + 2]
    a, b, c = np.polyfit(x, y, 2)
    if not a < 0:  # degenerate (collinear) top three: keep the point
        return {"v": float(v[i]), "eta": float(eta[i]), "edge": ""}
    vs = -b / (2 * a)
    return {"v": float(vs), "eta": float(c - b * b / (4 * a)), "edge": ""}


# ---- time-series metrics (twitch, tetanus) ---------------------------------
def twitch_metrics(time_ms, force, baseline_ms: float = 50.0) -> dict[str, float]:
    """Twitch timing from a (mean) force trace, time in ms from spike onset:
    baseline = mean over the `baseline_ms` before the spike; time_to_peak
    from the spike; t50 = from the peak until force falls half-way between
    peak and baseline; return_time = from the spike until force is back
    within 5% of the peak-to-baseline span (after the peak)."""
    t = np.asarray(time_ms, float)
    f = np.asarray(force, float)
    pre = (t < 0) & (t >= -baseline_ms)
    if not pre.any() or not (t >= 0).any():
        raise ValueError("trace needs samples before and after the spike")
    base = float(f[pre].mean())
    post = np.flatnonzero(t >= 0)
    ip = post[np.argmax(f[post])]
    peak = float(f[ip])
    span = peak - base
    out = {"baseline": base, "peak_amplitude": span, "time_to_peak": float(t[ip]),
           "t50": math.nan, "return_time": math.nan}
    if not span > 0:
        return out
    after = np.arange(ip, t.size)
    half = np.flatnonzero(f[after] <= base + 0.5 * span)
    if half.size:
        out["t50"] = _crossing(t, f, after[half[0]], base + 0.5 * span) - t[ip]
    back = np.flatnonzero(f[after] <= base + 0.05 * span)
    if back.size:
        out["return_time"] = _crossing(t, f, after[back[0]], base + 0.05 * span)
    return out


def _crossing(t, f, i, level) -> float:
    """Time where f falls through `level` between samples i-1 and i (linear)."""
    if i == 0 or f[i - 1] == f[i]:
        return float(t[i])
    return float(t[i - 1] + (f[i - 1] - level) * (t[i] - t[i - 1]) / (f[i - 1] - f[i]))


def relaxation_half_time(time_ms, force, t_end_ms: float) -> float:
    """Time from the end of the train until force falls to half its value at
    that moment (docs/model/observables.md)."""
    t = np.asarray(time_ms, float)
    f = np.asarray(force, float)
    i0 = int(np.searchsorted(t, t_end_ms - 1e-9))
    if i0 >= t.size:
        return math.nan
    level = 0.5 * f[i0]
    below = np.flatnonzero(f[i0:] <= level)
    if not below.size:
        return math.nan
    return _crossing(t, f, i0 + below[0], level) - t_end_ms


# ---- work loops (docs/protocols.md) -------------------------------------------------------
def cycle_bounds(time_ms, t_start_ms: float, period_ms: float, n_cycles: int) -> np.ndarray:
    """Indices into the record grid of the n_cycles + 1 cycle boundaries
    t_start + k period; each must be a record time (within 1e-6 ms)."""
    idx = np.empty(n_cycles + 1, np.int64)
    for k in range(n_cycles + 1):
        tk = t_start_ms + k * period_ms
        i = int(np.argmin(np.abs(time_ms - tk)))
        if abs(time_ms[i] - tk) > 1e-6:
            raise ValueError(f"cycle boundary {tk:g} ms is not a record time (the record step must divide "
                             f"the cycle period {period_ms:g} ms)")
        idx[k] = i
    return idx


def loop_work(force, x_load) -> float:
    """Net work of one loop (pN nm): -integral of F dx by the trapezoid
    rule over the records, positive when the fibre does work (it shortens,
    dx < 0, while it pulls, F > 0).  Under the quasi-static mechanics the
    force is continuous between records only to the record step, so the
    record step bounds the error (benchmarks/check_workloop_hmax.py)."""
    f = np.asarray(force, float)
    x = np.asarray(x_load, float)
    return float(-np.sum(0.5 * (f[1:] + f[:-1]) * np.diff(x)))


def work_loop_cycles(time_ms, force, x_load, atp_cum, t_start_ms: float, period_ms: float,
                     n_cycles: int, p0: float) -> dict[str, np.ndarray]:
    """Per cycle of one replicate: net work (pN nm), ATP hydrolyses, and the
    efficiency as in the paper (§9): work / (ATP x p0), p0 the free energy
    of one hydrolysis (pN nm).  NaN where the records are NaN (a slip)."""
    idx = cycle_bounds(np.asarray(time_ms, float), t_start_ms, period_ms, n_cycles)
    work = np.empty(n_cycles)
    atp = np.empty(n_cycles)
    for k in range(n_cycles):
        a, b = idx[k], idx[k + 1] + 1
        work[k] = loop_work(force[a:b], x_load[a:b])
        atp[k] = float(atp_cum[idx[k + 1]]) - float(atp_cum[idx[k]])
    with np.errstate(divide="ignore", invalid="ignore"):
        eff = np.where(atp > 0, work / (atp * p0), np.nan)
    return {"net_work": work, "atp": atp, "efficiency": eff}


# ---- quick length steps (Ford, Huxley & Simmons 1977) ---------------------------
def length_step_forces(time_ms, force, t_step_ms: float, baseline_ms: float,
                       t2_window_ms: tuple[float, float]) -> dict[str, float]:
    """T0: mean force over the baseline_ms before the step; T1: the force
    at the step (the record at the step time holds the state just after
    it, the extreme of the elastic response); T2: the mean force over
    [t_step + a, t_step + b] (the end of the quick recovery)."""
    t = np.asarray(time_ms, float)
    f = np.asarray(force, float)
    i = int(np.argmin(np.abs(t - t_step_ms)))
    if abs(t[i] - t_step_ms) > 1e-6:
        raise ValueError(f"the step time {t_step_ms:g} ms is not a record time")
    pre = (t >= t_step_ms - baseline_ms - 1e-9) & (t < t_step_ms - 1e-9)
    a, b = t2_window_ms
    post = (t >= t_step_ms + a - 1e-9) & (t <= t_step_ms + b + 1e-9)
    if not pre.any() or not post.any():
        raise ValueError("the baseline or the T2 window holds no record")
    return {"T0": float(np.mean(f[pre])), "T1": float(f[i]), "T2": float(np.mean(f[post]))}
