"""Resting state and twitch study (docs/twitch-study.md).

    python docs/twitch-study/run_study.py [--replicates 100] [--seed 6] [--out results/twitch-study]

Measures, for five model variants, (1) the resting fibre under length
control for 1 s from rest, (2) the twitch of the protocols (docs/model/protocols.md),
(3) the isometric clamp force at 20 and 40 Hz; writes one NetCDF per
measurement (with provenance), `numbers.json`, and the figures
`twitch_traces.png` and `rest_traces.png` next to this script's output.
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import xarray as xr  # noqa: E402

from myofiber import engine, ensemble, io, observables  # noqa: E402
from myofiber.protocols import paper  # noqa: E402
from myofiber import excitation as ex  # noqa: E402
from myofiber import params as P  # noqa: E402

VARIANTS = {
    "paper": ("paper", []),
    "reference": ("reference", []),
    "ryr_shorten2007": ("paper", ["ryr_shorten2007"]),
    "no_ru_feedback": ("paper", ["no_ru_feedback"]),
    "no_thick_feedback": ("paper", ["no_thick_feedback"]),
}
BANDS = {"time_to_peak": (33.6, 50.4), "t50": (12.6, 23.4), "return_time": (175.0, 325.0)}


def rest_clamp(ps, replicates, seed, duration_s=1.0):
    """Resting fibre (V = V0) under length control from rest, motors started
    as in §6, for `duration_s`."""
    rows = []
    y0 = ex.rest_state(ps)
    for r in range(replicates):
        res = engine.run_phase(ps, y0, 0.0, duration_s, np.empty(0), np.inf, "length", 0.0,
                               ensemble.replicate_seed(seed, "rest", r))
        rows.append(res)
    nm = int(ps["Nm"])
    ds = xr.Dataset(
        {
            "force": (("replicate", "time"), np.stack([r.force for r in rows]), {"units": "pN"}),
            "n_attached": (("replicate", "time"), np.stack([r.n_attached for r in rows]), {"units": "1"}),
            "R_active": (("replicate", "time"), np.stack([r.R_active for r in rows]), {"units": "1"}),
            "out_of_srx": (("replicate", "time"), np.stack([r.n_active for r in rows]) / nm,
                           {"units": "1", "long_name": "fraction of motors out of SRX"}),
        },
        coords={"time": ("time", rows[0].t * 1e3, {"units": "ms"}), "replicate": np.arange(replicates)})
    ds.attrs.update(io.provenance(ps, sys.argv, protocol=json.dumps({"kind": "rest_clamp", "duration_s": duration_s}),
                                  seeds=json.dumps({"base_seed": seed, "label": "rest"})))
    return ds


def bootstrap_twitch(t, f, rng, n=300):
    value = observables.twitch_metrics(t, np.nanmean(f, axis=0))
    draws = {k: [] for k in value}
    for _ in range(n):
        m = observables.twitch_metrics(t, np.nanmean(f[rng.integers(0, f.shape[0], f.shape[0])], axis=0))
        for k in value:
            draws[k].append(m[k])
    ci = {k: [float(np.nanpercentile(v, 2.5)), float(np.nanpercentile(v, 97.5))] for k, v in draws.items()}
    undefined = {k: float(np.mean(~np.isfinite(v))) for k, v in draws.items()}
    return {k: float(v) for k, v in value.items()}, ci, undefined


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--replicates", type=int, default=100)
    ap.add_argument("--seed", type=int, default=6)
    ap.add_argument("--out", default="results/twitch-study")
    args = ap.parse_args()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    numbers = {"command": " ".join(sys.argv), "replicates": args.replicates, "seed": args.seed,
               "git": io.git_state(), "variants": {}}
    traces, rests = {}, {}
    for name, (set_name, overlays) in VARIANTS.items():
        ps = P.resolve(set_name, overlays)
        print(f"[{name}] rest clamp", file=sys.stderr)
        rest = rest_clamp(ps, args.replicates, args.seed)
        io.write_netcdf(rest, out / f"rest_{name}.nc")
        print(f"[{name}] twitch", file=sys.stderr)
        tw = paper.series_ensemble("twitch", ps, args.replicates, args.seed)
        tw.attrs.update(io.provenance(ps, sys.argv, protocol=tw.attrs["protocol"], seeds=tw.attrs["seeds"]))
        io.write_netcdf(tw, out / f"twitch_{name}.nc")
        clamp = {}
        for f_hz in (20.0, 40.0):
            print(f"[{name}] isometric {f_hz:g} Hz", file=sys.stderr)
            im = paper.isometric_ensemble(ps, f_hz, args.replicates, args.seed)
            im.attrs.update(io.provenance(ps, sys.argv, protocol=im.attrs["protocol"], seeds=im.attrs["seeds"]))
            io.write_netcdf(im, out / f"isometric_{name}_{f_hz:g}Hz.nc")
            clamp[f"{f_hz:g}Hz"] = {"mean": float(im["isometric_force_mean"]), "sem": float(im["isometric_force_sem"]),
                                    "n": int(im["isometric_force_n"])}
        rng = np.random.default_rng(0)
        t, f = tw["time"].values, tw["force"].values
        value, ci, undef = bootstrap_twitch(t, f, rng)
        settled = rest["force"].values[:, rest["time"].values > 700.0].mean(axis=1)
        v = {
            "parameters_hash": ps.hash(),
            "rest": {
                "settled_force_mean": float(settled.mean()), "settled_force_sd": float(settled.std(ddof=1)),
                "attached_mean_last300ms": float(rest["n_attached"].values[:, rest["time"].values > 700.0].mean()),
                "R_active_last300ms": float(rest["R_active"].values[:, rest["time"].values > 700.0].mean()),
                "out_of_srx_last300ms": float(rest["out_of_srx"].values[:, rest["time"].values > 700.0].mean()),
                "force_at_150ms": float(rest["force"].values[:, 150].mean()),
            },
            "twitch": value, "twitch_ci95": ci, "twitch_undefined_fraction": undef,
            "meets_bands": {k: bool(np.isfinite(value[k]) and BANDS[k][0] <= value[k] <= BANDS[k][1]) for k in BANDS},
            "isometric_clamp": clamp,
        }
        numbers["variants"][name] = v
        traces[name] = (t, np.nanmean(f, axis=0), np.nanstd(f, axis=0, ddof=1) / np.sqrt(f.shape[0]))
        rests[name] = rest
    (out / "numbers.json").write_text(json.dumps(numbers, indent=2))

    fig, ax = plt.subplots(1, 2, figsize=(11, 4.2), dpi=130)
    for name, (t, m, s) in traces.items():
        sel = t >= -50
        ax[0].plot(t[sel], m[sel], label=name, lw=1.2)
        ax[0].fill_between(t[sel], (m - s)[sel], (m + s)[sel], alpha=0.25)
        base = m[(t < 0) & (t >= -50)].mean()
        ax[1].plot(t[sel], m[sel] - base, label=name, lw=1.2)
    ax[0].set(xlabel="time from the spike (ms)", ylabel="force (pN)", title="twitch: mean ± sem")
    ax[1].set(xlabel="time from the spike (ms)", ylabel="force − baseline (pN)", title="twitch above its baseline")
    for a in ax:
        a.axvline(0, color="k", lw=0.6, ls=":")
    ax[0].legend(fontsize=8, frameon=False)
    fig.tight_layout()
    fig.savefig(out / "twitch_traces.png")
    fig, ax = plt.subplots(1, 4, figsize=(14, 3.6), dpi=130)
    for name, ds in rests.items():
        t = ds["time"].values
        for a, var, lab in zip(ax, ("force", "n_attached", "R_active", "out_of_srx"),
                               ("force (pN)", "attached motors", "R_active", "fraction out of SRX")):
            a.plot(t, ds[var].mean("replicate"), label=name, lw=1.0)
            a.set(xlabel="time (ms)", ylabel=lab)
    ax[0].legend(fontsize=7, frameon=False)
    fig.suptitle("resting fibre under length control, from rest (mean of replicates)")
    fig.tight_layout()
    fig.savefig(out / "rest_traces.png")
    print(json.dumps({k: {"twitch": v["twitch"], "clamp": v["isometric_clamp"], "rest": v["rest"]["settled_force_mean"]}
                      for k, v in numbers["variants"].items()}, indent=1))


if __name__ == "__main__":
    main()
