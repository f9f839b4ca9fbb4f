"""Analysis of a work loop (Josephson 1985): a sinusoidal length change
with a burst of stimulation in every cycle.  Per replicate and cycle the
net work (the loop's area), the ATP used and the efficiency, from the
recorded traces (observables.work_loop_cycles); per replicate their
means over the cycles after the settling ones; summaries over replicates.

Options (the protocol file's `analysis`): `phase`, the name of the sine
phase (default: the only phase with a sine); `settle_cycles` (default 1),
cycles left out at its start."""

from __future__ import annotations

import math

import numpy as np

from .. import observables as obs

OPTIONS = {"phase", "settle_cycles"}
PER_REPLICATE = ("net_work", "atp_per_cycle", "loop_efficiency", "net_power")


def _sine_phase(c, options):
    from .schedule import ProtocolError

    sines = [ph for ph in c.phases if ph.control.get("sine_amplitude_nm") is not None
             and ph.control.get("sine_frequency_hz")]
    if "phase" in options:
        try:
            ph = c.phase(options["phase"])
        except KeyError:
            raise ProtocolError(f"protocol {c.spec.origin}: analysis.phase {options['phase']!r} is not a phase") from None
        if ph not in sines:
            raise ProtocolError(f"protocol {c.spec.origin}: analysis.phase {ph.name!r} has no sine")
        return ph
    if len(sines) != 1:
        raise ProtocolError(f"protocol {c.spec.origin}: analysis work_loop needs `phase` (the file has "
                            f"{len(sines)} sine phases)")
    return sines[0]



def burst_start_ms(phase: float, period_ms: float) -> float:
    """The burst onset, ms after the start of a cycle, of a burst at `phase`
    (a fraction of the cycle from the start of shortening; negative while
    the fibre is still stretched).  The inverse of burst_phase."""
    return (float(phase) % 1.0) * float(period_ms)


def burst_phase(start_ms: float, period_ms: float) -> float:
    """The burst onset as a fraction of the cycle from the start of
    shortening (the sine's phase 90 deg starts each cycle at the longest
    length), in (-0.5, 0.5]: negative while the fibre is still stretched.
    The inverse of burst_start_ms."""
    p = float(start_ms) / float(period_ms)
    return p - 1.0 if p > 0.5 else p


def study_variables(wl: dict, point: dict) -> dict:
    """The protocol's variables at one point of the work-loop study (its
    config `wl`; `point`: {"freq", "phase"} as the file name writes them):
    the study's fractions of a cycle turned into times."""
    period = 1000.0 / float(wl["cycle_hz"])
    start = burst_start_ms(point["phase"], period)
    return {
        "frequency_hz": point["freq"],
        "cycle_hz": wl["cycle_hz"],
        "period_ms": period,
        "amplitude_nm": wl["amplitude_nm"],
        "burst_start_ms": start,
        "burst_stop_ms": start + float(wl["duty"]) * period,
        "loops_ms": wl["cycles"] * period,
    }


def analyse(ds, c, ps, options):
    # the engine (through schedule) and xarray only when a run is analysed:
    # the study plan reads the burst-phase rules below at every DAG parse
    from .. import ensemble as ens
    from .schedule import ProtocolError

    unknown = set(options) - OPTIONS
    if unknown:
        raise ProtocolError(f"protocol {c.spec.origin}: analysis: unknown option(s) {sorted(unknown)}; "
                            f"known: {sorted(OPTIONS)}")
    ph = _sine_phase(c, options)
    settle = options.get("settle_cycles", 1)
    if not (isinstance(settle, int) and not isinstance(settle, bool) and settle >= 0):
        raise ProtocolError(f"protocol {c.spec.origin}: analysis.settle_cycles must be an integer >= 0, "
                            f"got {settle!r}")
    f = ph.control["sine_frequency_hz"]
    period = 1000.0 / f
    n = int(math.floor((ph.t_end_ms - ph.t_start_ms) / period + 1e-9))
    if n <= settle:
        raise ProtocolError(f"protocol {c.spec.origin}: phase {ph.name} holds {n} whole cycle(s) of "
                            f"{period:g} ms, not more than settle_cycles = {settle}")
    t = ds["time"].values
    start = ph.t_start_ms - c.origin_ms
    try:
        obs.cycle_bounds(t, start, period, n)
    except ValueError as exc:
        raise ProtocolError(f"protocol {c.spec.origin}: phase {ph.name}: {exc}") from None
    F, X, A = ds["force"].values, ds["x_load"].values, ds["atp_cum"].values.astype(float)
    A = np.where(ds["slipped"].values[:, None] > 0, np.nan, A)
    per = [obs.work_loop_cycles(t, F[r], X[r], A[r], start, period, n, ps["p0"]) for r in range(F.shape[0])]
    work = np.stack([p["net_work"] for p in per])
    atp = np.stack([p["atp"] for p in per])
    eff = np.stack([p["efficiency"] for p in per])
    ds = ds.assign_coords(cycle=("cycle", np.arange(n), {"units": "1", "long_name": "cycle index in phase " + ph.name}))
    ds["cycle_work"] = (("replicate", "cycle"), work, {"units": "pN nm", "long_name": obs.LONG_NAMES["net_work"]})
    ds["cycle_atp"] = (("replicate", "cycle"), atp, {"units": "1", "long_name": "ATP hydrolyses in the cycle"})
    ds["cycle_efficiency"] = (("replicate", "cycle"), eff, {"units": "1", "long_name": obs.LONG_NAMES["loop_efficiency"]})
    keep = slice(settle, n)
    w, a = work[:, keep].mean(axis=1), atp[:, keep].mean(axis=1)
    with np.errstate(divide="ignore", invalid="ignore"):
        e = np.where(a > 0, w / (a * ps["p0"]), np.nan)
    for name, v in (("net_work", w), ("atp_per_cycle", a), ("loop_efficiency", e),
                    ("net_power", w * f / obs.AW)):
        ds[name] = ens._var(("replicate",), v, name)
        ds[name].attrs["long_name"] += f" (mean over cycles {settle} to {n - 1})"
    ens.summarize(ds, list(PER_REPLICATE))
    ds.attrs["work_loop"] = (f'{{"phase": "{ph.name}", "cycle_hz": {f!r}, "cycles": {n}, '
                             f'"settle_cycles": {settle}, "amplitude_nm": {ph.control["sine_amplitude_nm"]!r}}}')
    return ds
