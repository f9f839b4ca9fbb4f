"""Figure data (one NetCDF per figure, aggregated from the simulation files)
and figure panels (PNG/PDF).  Every figure dataset lists its inputs, so
`myofiber provenance` can walk back to the runs that made each number."""

from __future__ import annotations

import json
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from . import io  # noqa: E402

DEFAULT_STYLE = {"dpi": 150, "width_in": 10.0, "height_in": 7.5, "font_size": 9, "cmap": "viridis"}


def _style(style: dict | None) -> dict:
    s = dict(DEFAULT_STYLE)
    s.update(style or {})
    return s


def _colors(n: int, cmap: str):
    cm = plt.get_cmap(cmap)
    return [cm(x) for x in np.linspace(0.0, 0.9, max(n, 1))]


def _save(fig, outs) -> list[Path]:
    """Save to every path in `outs` (format from the suffix), atomically."""
    written = []
    for path in map(Path, [outs] if isinstance(outs, (str, Path)) else outs):
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(f".{path.stem}.tmp{path.suffix}")
        fig.savefig(tmp, dpi=fig.dpi, bbox_inches="tight")
        tmp.replace(path)
        written.append(path)
    plt.close(fig)
    return written


# ---- Fig. 2 ------------------------------------------------------------------
def saturated_r_active(ds: xr.Dataset, window_ms: float) -> float:
    """Fig. 2c: mean R_active over the last `window_ms` of the run."""
    t = ds["time"].values
    sel = t >= t[-1] - window_ms
    return float(ds["R_active"].values[sel].mean())


def fig2_data(paths: list[str], window_ms: float) -> xr.Dataset:
    runs = [io.read_netcdf(p) for p in paths]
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
    stack = lambda v: np.stack([r[v].values for r in runs])
    ds = xr.Dataset(
        {
            "Ca_MP": (("frequency", "time"), stack("Ca_MP"), runs[0]["Ca_MP"].attrs),
            "R_active": (("frequency", "time"), stack("R_active"), runs[0]["R_active"].attrs),
            "V": (("frequency", "time"), stack("V"), runs[0]["V"].attrs),
            "R_active_saturated": (("frequency",), [saturated_r_active(r, window_ms) for r in runs],
                                   {"units": "1", "long_name": "mean R_active over the last window",
                                    "cell_methods": f"time: mean (last {window_ms:g} ms)"}),
        },
        coords={"frequency": ("frequency", np.array(freqs), {"units": "Hz"}), "time": time},
    )
    ds.attrs.update(io.provenance(None, None, inputs=paths, figure="fig2", window_ms=window_ms))
    ds.attrs["parameters_hash"] = hashes.pop()
    ds.attrs["parameters"] = runs[0].attrs.get("parameters", "")
    return ds


def fig2(ds: xr.Dataset, outs, style=None) -> list[Path]:
    s = _style(style)
    plt.rcParams.update({"font.size": s["font_size"]})
    fig, ax = plt.subplots(2, 2, figsize=(s["width_in"], s["height_in"]), dpi=s["dpi"])
    freqs = ds["frequency"].values
    cols = _colors(len(freqs), s["cmap"])
    t = ds["time"].values
    for i, f in enumerate(freqs):
        lab = f"{f:g} Hz"
        ax[0, 0].plot(t, ds["Ca_MP"].values[i], color=cols[i], lw=0.8, label=lab)
        ax[0, 1].plot(t, ds["R_active"].values[i], color=cols[i], lw=1.0, label=lab)
    ax[0, 0].set(xlabel="time (ms)", ylabel=r"$Ca_{MP}$ (µM)", title="(a) myoplasmic Ca$^{2+}$")
    ax[0, 1].set(xlabel="time (ms)", ylabel=r"$R_{active}$", title="(b) active regulatory units")
    ax[0, 0].legend(fontsize=s["font_size"] - 1, ncol=2, frameon=False, loc="upper left",
                    title="stimulation")
    ax[1, 0].plot(freqs, ds["R_active_saturated"].values, "o-", color="k")
    ax[1, 0].set(xlabel="stimulation frequency (Hz)", ylabel=r"$\bar R_{active}$",
                 title="(c) saturated $R_{active}$ (mean of the last "
                       f"{json.loads(ds.attrs.get('window_ms', '100'))} ms)")
    # (d) the first 100 ms of a few trains, offset for legibility
    show = [i for i, f in enumerate(freqs) if f in (10, 40, 100, 200)] or list(range(min(4, len(freqs))))
    sel = t <= 100.0
    for k, i in enumerate(show):
        ax[1, 1].plot(t[sel], ds["V"].values[i, sel] + 150.0 * k, color=cols[i], lw=0.8)
        ax[1, 1].text(101.0, -80.0 + 150.0 * k, f"{freqs[i]:g} Hz\n(+{150 * k} mV)", color=cols[i],
                      va="center", fontsize=s["font_size"] - 1)
    ax[1, 1].set(xlabel="time (ms)", ylabel="V (mV, offset)", title="(d) T-tubule membrane potential",
                 xlim=(0, 128))
    fig.suptitle(f"Fig. 2 — excitation alone (parameters {ds.attrs.get('parameters_hash', '?')})")
    fig.tight_layout()
    return _save(fig, outs)


FIGURES = {"fig2": (fig2_data, fig2)}
