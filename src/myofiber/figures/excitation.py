"""Fig. 2: excitation alone (Ca2+, R_active, membrane potential) at each
stimulation frequency."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from .. import io
from . import axes as A
from .data import dataset, drawn
from .save import save
from .style import palette


def saturated_r_active(ds: xr.Dataset, window_ms: float) -> float:
    """Fig. 2c: mean R_active over the last `window_ms` of the run."""
    t = ds["time"].values
    sel = t >= t[-1] - window_ms
    return float(ds["R_active"].values[sel].mean())


def fig2_data(paths: list, window_ms: float) -> xr.Dataset:
    if isinstance(paths, (str, Path, xr.Dataset)):
        paths = [paths]
    if not paths:
        raise ValueError("fig2: paths: no input files")
    paths, runs = zip(*map(dataset, paths))
    for p, r in zip(paths, runs):  # another kind used to end in a raw KeyError
        io.check_dataset(r, p, kinds="excitation", variables=("time", "Ca_MP", "R_active", "V"))
    freqs = [json.loads(r.attrs["protocol"])["frequency_hz"] for r in runs]
    order = np.argsort(freqs)
    runs = [runs[i] for i in order]
    paths = [str(paths[i]) for i in order]
    freqs = [freqs[i] for i in order]
    time = runs[0]["time"]
    for p, r in zip(paths, runs):
        if r.sizes["time"] != time.size or not np.allclose(r["time"], time):
            raise ValueError(f"{p}: time grid differs from {paths[0]}")
    hashes = {r.attrs.get("parameters_hash") for r in runs}
    if len(hashes) != 1:
        raise ValueError(f"fig2 inputs come from different parameter sets: {sorted(map(str, hashes))}")
    runs = [r.reset_coords(drop=True) for r in runs]  # each file's scalar frequency becomes the dimension
    time = runs[0]["time"]

    def stack(v):
        return np.stack([r[v].values for r in runs])
    ds = xr.Dataset(
        {
            "Ca_MP": (("frequency", "time"), stack("Ca_MP"), runs[0]["Ca_MP"].attrs),
            "R_active": (("frequency", "time"), stack("R_active"), runs[0]["R_active"].attrs),
            "V": (("frequency", "time"), stack("V"), runs[0]["V"].attrs),
            "R_active_saturated": (("frequency",), [saturated_r_active(r, window_ms) for r in runs],
                                   {"units": "1", "long_name": f"mean R_active over the last {window_ms:g} ms of the run",
                                    "cell_methods": "time: mean"}),
        },
        coords={"frequency": ("frequency", np.array(freqs), {"units": "Hz", "long_name": "stimulation frequency"}),
                "time": time},
    )
    ds.attrs.update(io.provenance(None, None, inputs=paths, figure="fig2", window_ms=window_ms))
    ds.attrs["parameters_hash"] = hashes.pop()
    ds.attrs["parameters"] = runs[0].attrs.get("parameters", "")
    return ds


def fig2(ds: xr.Dataset, outs=None, style=None) -> list[Path] | Figure:
    drawn(ds, "fig2")
    s, fig, ax = A.setup(style, 2, 2)
    freqs = ds["frequency"].values
    cols = palette(len(freqs), s)
    t = ds["time"].values
    for i, f in enumerate(freqs):
        lab = f"{f:g} Hz"
        ax[0, 0].plot(t, ds["Ca_MP"].values[i], color=cols[i], lw=0.8, label=lab)
        ax[0, 1].plot(t, ds["R_active"].values[i], color=cols[i], lw=1.0, label=lab)
    ax[0, 0].set(xlabel="time (ms)", ylabel=r"$Ca_{MP}$ (µM)", title="(a) myoplasmic Ca$^{2+}$")
    ax[0, 1].set(xlabel="time (ms)", ylabel=r"$R_{active}$", title="(b) active regulatory units")
    # one colour key for (a) and (b), in (b) beside its curves, outside the data
    A.legend(ax[0, 1], s, ncol=1, loc="upper left", bbox_to_anchor=(1.01, 1.0), title="stimulation")
    ax[1, 0].plot(freqs, ds["R_active_saturated"].values, "o-", color="k")
    window = json.loads(ds.attrs.get("window_ms", "null") or "null")
    ax[1, 0].set(xlabel="stimulation frequency (Hz)", ylabel=r"$\bar R_{active}$",
                 title="(c) saturated $R_{active}$" + (f" (mean of the last {window:g} ms)" if window else ""))
    # (d) the first 100 ms of up to four trains spread over the frequencies, offset for legibility
    show = sorted({int(round(x)) for x in np.linspace(0, len(freqs) - 1, min(4, len(freqs)))})
    sel = t <= 100.0
    for k, i in enumerate(show):
        ax[1, 1].plot(t[sel], ds["V"].values[i, sel] + 150.0 * k, color=cols[i], lw=0.8)
        ax[1, 1].text(1.01, (k + 0.5) / max(len(show), 1), f"{freqs[i]:g} Hz\n(+{150 * k} mV)", color=cols[i],
                      va="center", fontsize=s["font_size"] - 1, transform=ax[1, 1].transAxes)
    ax[1, 1].set(xlabel="time (ms)", ylabel="V (mV, offset)", title="(d) T-tubule membrane potential",
                 xlim=(0, 100))
    A.suptitle(fig, "Fig. 2 — excitation alone (deterministic)", ds, s)
    fig.tight_layout()
    return save(fig, outs, ds)
