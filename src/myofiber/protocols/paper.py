"""The paper's protocols as ensembles (docs/model/protocols.md): the force-velocity
runs, the isometric clamp, the twitch (and its no-stimulus control) and the
tetanus.  Each compiles its built-in protocol file (`builtin/*.yaml`) and
runs it through the same entry as any protocol file
(`schedule.run_replicate`); what is particular to each is only its
observables and the layout of its file, which the figures and the
validation read.  `excitation_trace` runs the excitation model alone
(Fig. 2)."""

from __future__ import annotations

import json
import math
from functools import partial

import numpy as np

from .. import ensemble as ens
from .. import observables as obs
from ..record import Record
from . import registry, schedule, simulate
from .schedule import builtin

__all__ = ["builtin", "excitation_trace", "isotonic_ensemble", "isometric_ensemble", "series_ensemble",
           "isotonic_record", "isometric_record", "series_record"]


def _protocol_attrs(ds, c, base_seed, labels, **protocol):
    ds.attrs.update(ens._attrs(c.name, base_seed, labels, protocol))
    ds.attrs["protocol_sha256"] = c.spec.sha256
    ds.attrs["protocol_text"] = c.spec.text
    return ds


# ---- force-velocity ---------------------------------------------------------------
def _isotonic_one(item, ps, y0):
    c, load, seed = item
    res, retries = schedule.run_replicate(c, ps, seed, y0)
    row = obs.isotonic(res, load, ps)
    row.update(slipped=res.slipped, t_slip=res.t_slip, retries=retries,
               n_events=res.diagnostics["n_events"], d2_clamps=res.diagnostics["d2_clamps"])
    return row


def isotonic_ensemble(ps, frequency_hz: float, loads, replicates: int, base_seed: int = 0,
                      jobs: int = 1, progress=None):
    """Force-velocity ensemble at one frequency: every load x replicate (the
    activation phase, deterministic, is computed once), as an xarray Dataset."""
    return isotonic_record(ps, frequency_hz, loads, replicates, base_seed, jobs, progress).to_dataset()


def isotonic_record(ps, frequency_hz: float, loads, replicates: int, base_seed: int = 0,
                    jobs: int = 1, progress=None) -> Record:
    """`isotonic_ensemble` as a Record (what the `isotonic` command writes)."""
    ens._check_replicates(replicates)
    loads = [float(x) for x in loads]
    if not loads:
        raise ValueError("need at least one load")
    for x in loads:
        if not x > 0:
            raise ValueError(f"load must be > 0 pN, got {x!r}")
    comp = [builtin("isotonic", ps, frequency_hz=frequency_hz, load_pN=x) for x in loads]
    y0 = schedule.prefix_state(comp[0], ps)  # the same activation for every load
    labels = [f"isotonic/f={frequency_hz:g}/T={x:g}" for x in loads]
    items = [(c, x, ens.replicate_seed(base_seed, lab, r))
             for c, x, lab in zip(comp, loads, labels) for r in range(replicates)]
    rows = ens._map(partial(_isotonic_one, ps=ps, y0=y0), items, jobs, f"isotonic {frequency_hz:g} Hz", progress)
    names = [n for n in obs.ISOTONIC if n != "TB"] + ["t_slip", "n_events", "d2_clamps", "retries"]
    counts = ("n_events", "d2_clamps", "retries")
    extra_attrs = {"t_slip": {"units": "s", "long_name": "time of the slip in the loading phase (NaN: none)"},
                   "n_events": {"long_name": "stochastic motor events"},
                   "d2_clamps": {"long_name": "D2 clamps of the regulatory-unit update"},
                   "retries": {"long_name": "early-slip retries (docs/model/engine.md)"},
                   # per-replicate means (not over replicates): what each averages, in CF terms
                   "d_mean": {"ancillary_variables": "n_cycles"},
                   **{n: {"cell_methods": "time: mean"} for n in ("f_mean", "R_active_mean", "n_attached_mean")}}
    data = {}
    for name in names:
        arr = np.array([r[name] for r in rows], float).reshape(len(loads), replicates)
        if name in counts:
            arr = arr.astype(np.int64)
        data[name] = ens._var(("load", "replicate"), arr, name, **extra_attrs.get(name, {}))
    slipped = np.array([r["slipped"] for r in rows], np.int8).reshape(len(loads), replicates)
    data["slipped"] = (("load", "replicate"), slipped, {"units": "1", "long_name": "run slipped (1) or not"})
    T0 = float(ps["T0_ref"])
    ds = Record(data, coords={"load": ("load", loads, {"units": "pN", "long_name": "filament load"}),
                              "TB": ("load", [x / T0 for x in loads], {"units": "1", "long_name": obs.LONG_NAMES["TB"],
                                                                      "T0_pN": T0}),
                              "replicate": ens._replicate_coord(replicates)})
    ds["n_slipped"] = (("load",), slipped.sum(axis=1).astype(np.int32),
                       {"units": "1", "long_name": "replicates that slipped"})
    # a count, NaN where the run slipped: an integer on disk with a fill value
    ds["n_cycles"].encoding.update(dtype="int32", _FillValue=np.int32(-1))
    ens.summarize(ds, [n for n in obs.ISOTONIC if n != "TB"])
    ds = ens._frequency_coord(ds, frequency_hz)
    return _protocol_attrs(ds, comp[0], base_seed, labels, frequency_hz=frequency_hz, loads_pN=loads,
                           replicates=replicates)


# ---- length clamps ------------------------------------------------------------------
def _clamp_one(seed, c, ps, y0):
    res, _ = schedule.run_replicate(c, ps, seed, y0)
    return {"res_force": res.force, "t": res.t, "R_active": res.R_active, "n_attached": res.n_attached,
            "n_active": res.n_active, "n_events": res.diagnostics["n_events"],
            "d2_clamps": res.diagnostics["d2_clamps"],
            "isometric_force": obs.isometric_force(res, ps) if c.name == "isometric" else None}


def _clamp_vars(rows) -> dict:
    """The per-replicate traces and counts every length-clamp ensemble keeps."""
    return {
        "force": (("replicate", "time"), np.stack([r["res_force"] for r in rows]),
                  {"units": "pN", "long_name": "thin-filament force (length clamp reaction)"}),
        "R_active": (("replicate", "time"), np.stack([r["R_active"] for r in rows]),
                     {"units": "1", "long_name": "fraction of active regulatory units"}),
        "n_attached": (("replicate", "time"), np.stack([r["n_attached"] for r in rows]),
                       {"units": "1", "long_name": "number of attached motors"}),
        "n_events": (("replicate",), np.array([r["n_events"] for r in rows], np.int64),
                     {"units": "1", "long_name": "stochastic motor events"}),
        "d2_clamps": (("replicate",), np.array([r["d2_clamps"] for r in rows], np.int64),
                      {"units": "1", "long_name": "D2 clamps of the regulatory-unit update"}),
    }


def _run_clamp(c, ps, label, replicates, base_seed, jobs, desc, progress):
    ens._check_replicates(replicates)
    simulate.check_size(c, replicates)
    y0 = schedule.prefix_state(c, ps)
    seeds = [ens.replicate_seed(base_seed, label, r) for r in range(replicates)]
    return ens._map(partial(_clamp_one, c=c, ps=ps, y0=y0), seeds, jobs, desc, progress)


def isometric_ensemble(ps, frequency_hz: float, replicates: int, base_seed: int = 0,
                       jobs: int = 1, progress=None):
    """The isometric clamp at one frequency, as an xarray Dataset."""
    return isometric_record(ps, frequency_hz, replicates, base_seed, jobs, progress).to_dataset()


def isometric_record(ps, frequency_hz: float, replicates: int, base_seed: int = 0,
                     jobs: int = 1, progress=None) -> Record:
    """`isometric_ensemble` as a Record (what the `isometric` command writes)."""
    c = builtin("isometric", ps, frequency_hz=frequency_hz)
    label = f"isometric/f={frequency_hz:g}"
    rows = _run_clamp(c, ps, label, replicates, base_seed, jobs, f"isometric {frequency_hz:g} Hz", progress)
    t = rows[0]["t"] * 1e3
    ds = Record(
        {
            **_clamp_vars(rows),
            "isometric_force": ens._var(("replicate",), [r["isometric_force"] for r in rows], "isometric_force"),
        },
        coords={"time": ("time", t, {"units": "ms", "long_name": "time from the start of the length clamp"}),
                "replicate": ens._replicate_coord(replicates)})
    ens.summarize(ds, ["isometric_force"])
    ds = ens._frequency_coord(ds, frequency_hz)
    return _protocol_attrs(ds, c, base_seed, [label], frequency_hz=frequency_hz, replicates=replicates)


def series_ensemble(kind: str, ps, replicates: int, base_seed: int = 0, jobs: int = 1,
                    stimulate: bool = True, progress=None):
    """`series_record` as an xarray Dataset."""
    return series_record(kind, ps, replicates, base_seed, jobs, stimulate, progress).to_dataset()


def series_record(kind: str, ps, replicates: int, base_seed: int = 0, jobs: int = 1,
                  stimulate: bool = True, progress=None) -> Record:
    """Twitch or tetanus: force(t) per replicate on the record grid, time in
    ms from the stimulus onset (negative during the pre-stimulation phase).
    stimulate=False (the twitch only): its paired control, the built-in
    `twitch_control` (same phases, record and seeds, no spike), so that
    replicate r of the two files can be subtracted."""
    if kind not in ("twitch", "tetanus"):
        raise ValueError(f"unknown series protocol {kind!r}; known: twitch, tetanus")
    name = kind if stimulate else f"{kind}_control"
    if registry.entry(name) is None:
        raise ValueError(f"protocol {kind!r} has no no-stimulus control")
    c = builtin(name, ps)
    rows = _run_clamp(c, ps, c.seed_label, replicates, base_seed, jobs, kind, progress)
    t_pre = c.origin_ms - c.t0_ms
    t = rows[0]["t"] * 1e3 - t_pre
    ds = Record(
        {
            **_clamp_vars(rows),
            "n_active": (("replicate", "time"), np.stack([r["n_active"] for r in rows]),
                         {"units": "1", "long_name": "motors out of SRX"}),
        },
        coords={"time": ("time", t, {"units": "ms", "long_name": "time from the stimulus onset"}),
                "replicate": ens._replicate_coord(replicates)})
    ens.summarize(ds, ["force", "R_active", "n_attached"])
    after = c.duration_ms - c.origin_ms
    spikes = (c.spikes_ms - c.origin_ms).tolist()
    t_off = c.t_off_ms - c.origin_ms if math.isfinite(c.t_off_ms) else "inf"
    return _protocol_attrs(ds, c, base_seed, [c.seed_label], replicates=replicates, t_pre_s=ps["t_pre"],
                           stimulated=bool(stimulate), stimulus_spikes_ms=spikes, t_off_ms=t_off, after_ms=after)


# ---- the excitation model alone ---------------------------------------------------
def excitation_trace(ps, frequency_hz: float, duration_ms: float, sample_ms: float,
                     t_off_ms: float | None = None):
    """The excitation model alone under a stimulus train (Fig. 2), as an
    xarray Dataset: every state, the membrane potential, the RyR open
    fraction, the myoplasmic calcium and R_active, time in ms from the
    stimulation onset."""
    import xarray as xr

    from .. import excitation
    from ..io import udunits

    times, states, V = excitation.simulate(ps, frequency_hz, duration_ms, sample_ms, t_off_ms)
    der = excitation.derived_outputs(states, ps)
    data = {
        "V": (("time",), V, {"units": "mV", "long_name": "T-tubule membrane potential"}),
        "r_open": (("time",), der["r_open"], {"units": "1", "long_name": "RyR open fraction"}),
        "Ca_MP": (("time",), der["Ca_MP"], {"units": "umol/L", "long_name": "volume-weighted myoplasmic [Ca2+]"}),
        "R_active": (("time",), der["R_active"],
                     {"units": "1", "long_name": "fraction of active regulatory units (D2 + A)/Tn_tot"}),
    }
    for i, (name, unit) in enumerate(zip(excitation.STATE_NAMES, excitation.STATE_UNITS)):
        data[name] = (("time",), states[:, i], {"units": udunits(unit), "long_name": f"excitation state {name}"})
    ds = xr.Dataset(data, coords={"time": ("time", times, {"units": "ms", "long_name": "time from stimulation onset"})})
    ds = ds.assign_coords(frequency=((), float(frequency_hz), {"units": "Hz", "long_name": "stimulation frequency"}))
    t_off = duration_ms if t_off_ms is None else t_off_ms
    ds.attrs["protocol"] = json.dumps({"kind": "excitation", "frequency_hz": frequency_hz,
                                       "duration_ms": duration_ms, "sample_ms": sample_ms, "t_off_ms": t_off})
    return ds
