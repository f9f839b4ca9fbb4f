"""Fig. S1: isometric force of a twitch and a tetanus, with their timing."""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from .. import observables as obs
from . import axes as A
from . import data as D
from .save import save


def figS1_data(paths: list[str], pre_ms: float = 50.0) -> xr.Dataset:
    """One twitch and one tetanus file of the same parameter set; traces from
    `pre_ms` before the stimulus (docs/model/protocols.md), with the timing metrics."""
    runs = D.read(paths)
    D.require_kind(runs, ("twitch", "tetanus"), "figS1")
    by = D.unique_by(runs, lambda r: r.kind, "figS1", "protocol")
    if set(by) != {"twitch", "tetanus"}:
        raise ValueError(f"figS1: need one twitch and one tetanus file, got {sorted(by)} ({D.names(runs)})")
    D.require_same(runs, "hash", "figS1", "parameter set (parameters_hash)")
    tw, te = by["twitch"], by["tetanus"]
    data, coords = {}, {}
    for prefix, r in (("twitch", tw), ("tetanus", te)):
        d, c = D.series_block(r, prefix, pre_ms)
        data.update(d)
        coords.update(c)
    m = obs.twitch_metrics(tw.ds["time"].values, tw.ds["force_mean"].values, baseline_ms=50.0)
    for k, v in m.items():
        data[f"twitch_{k}"] = ((), v, {"units": obs.UNITS.get(k, "ms"),
                                       "long_name": f"twitch {k.replace('_', ' ')} of the mean trace"})
    t_off = te.protocol.get("t_off_ms", math.nan)
    t_off = float(t_off) if t_off not in ("inf", None) else math.inf
    spikes = np.asarray(te.protocol.get("stimulus_spikes_ms", [0.0]), float)
    data["tetanus_relaxation_half_time"] = ((), obs.relaxation_half_time(te.ds["time"].values,
                                                                        te.ds["force_mean"].values, t_off),
                                            {"units": "ms", "long_name": "time from the end of the train "
                                             "to half the force at that moment (mean trace)"})
    data["tetanus_t_off"] = ((), t_off, {"units": "ms", "long_name": "end of the stimulus train"})
    data["tetanus_train_frequency"] = ((), 1000.0 / float(np.median(np.diff(spikes))) if spikes.size > 1 else math.nan,
                                       {"units": "Hz", "long_name": "frequency of the tetanus train"})
    data["twitch_spike"] = ((), float(json.loads(tw.ds.attrs["protocol"]).get("stimulus_spikes_ms", [0.0])[0]),
                            {"units": "ms", "long_name": "stimulus (spike onset)"})
    ds = xr.Dataset(data, coords=coords)
    cond = {"condition": tw.condition} if tw.condition else {}
    return D.finish(ds, runs, "figS1", pre_ms=pre_ms, **cond)


def _ms(v) -> str:
    return f"{float(v):.1f} ms" if math.isfinite(float(v)) else "not reached"


def figS1(ds: xr.Dataset, outs=None, style=None) -> list[Path] | Figure:
    D.drawn(ds, "figS1")
    s, fig, axes = A.setup(style, 1, 2, 0.55)
    ax = axes[0]
    for a, p in zip(ax, ("twitch", "tetanus")):
        t = ds[f"{p}_time"].values
        m, e = ds[f"{p}_force_mean"].values, ds[f"{p}_force_sem"].values
        a.fill_between(t, m - e, m + e, color="C0", alpha=0.3, lw=0, label="± sem")
        a.plot(t, m, color="C0", lw=1.0, label=f"mean of {int(ds[f'{p}_n'])} replicates")
        a.set(xlabel="time from the stimulus onset (ms)", ylabel="force (pN)", xlim=(t[0], t[-1]))
    t0 = float(ds["twitch_spike"])
    ax[0].axvline(t0, color="crimson", lw=0.9, ls="--", label="stimulus (one action potential)")
    ax[0].set_title("(a) single twitch")
    txt = (f"time to peak {_ms(ds['twitch_time_to_peak'])}\nt50 {_ms(ds['twitch_t50'])}\n"
           f"back within 5%: {_ms(ds['twitch_return_time'])}\n(of the mean trace)")
    box = dict(boxstyle="round", fc="white", ec="0.8", alpha=0.9)
    ax[0].text(0.03, 0.04, txt, transform=ax[0].transAxes, ha="left", va="bottom", fontsize=s["font_size"] - 1,
               bbox=box)
    toff = float(ds["tetanus_t_off"])
    fr = float(ds["tetanus_train_frequency"])
    ax[1].axvspan(0.0, toff, color="crimson", alpha=0.12, lw=0, label=f"{fr:g} Hz train")
    ax[1].set_title("(b) tetanus")
    rh = float(ds["tetanus_relaxation_half_time"])
    rh = f"{rh:.1f} ms" if math.isfinite(rh) else "not reached in the record"
    ax[1].text(0.03, 0.04, f"relaxation half-time (mean trace)\n{rh}",
               transform=ax[1].transAxes, ha="left", va="bottom", fontsize=s["font_size"] - 1, bbox=box)
    for a in ax:
        a.set_ylim(bottom=min(0.0, a.get_ylim()[0]))
        A.legend(a, s, loc="lower right")
    A.suptitle(fig, f"Fig. S1 — isometric force{A.condition_text(ds)}, mean ± sem", ds, s)
    fig.tight_layout()
    return save(fig, outs, ds)
