"""The figures of a fit (docs/fitting.md), from its fit.json document and
trials.csv: the objective against the trials, the parameters' traces, the
targets at the best point against their bands, and, when the targets form
groups, the trade-off between the groups over the trials.  Like the Morris
figures they draw from a document, not a figure dataset (so they are not
in the registry)."""

from __future__ import annotations

import csv
import math
from pathlib import Path
from types import SimpleNamespace

import numpy as np

from .save import footer, save
from .style import plt, resolve


def _rows(path):
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


def _num(x):
    try:
        return float(x)
    except (TypeError, ValueError):
        return math.nan


def _stamp(doc):
    """A stand-in for a figure dataset's attributes (save.save reads them):
    the best point's parameter hash and the fit's commit."""
    p = doc.get("provenance", {})
    return SimpleNamespace(attrs={"parameters_hash": p.get("parameters_hash", "?"),
                                  "git_commit": p.get("git_commit", "unknown"), "git_dirty": p.get("git_dirty")})


def pareto(a, b) -> np.ndarray:
    """Mask of the points not dominated in (a, b), both minimised."""
    a, b = np.asarray(a, float), np.asarray(b, float)
    keep = np.ones(a.size, bool)
    for i in range(a.size):
        keep[i] = not np.any((a <= a[i]) & (b <= b[i]) & ((a < a[i]) | (b < b[i])))
    return keep


def draw(doc: dict, trials_csv, figdir, formats=("png",), style: dict | None = None) -> list[Path]:
    """Every figure of a fit into figdir/<stem>.<format>."""
    s = resolve(style)
    figdir = Path(figdir)

    def _save(fig, stem):
        fig.set_dpi(s["dpi"])
        footer(fig, _stamp(doc), s)
        return save(fig, [figdir / f"{stem}.{fmt}" for fmt in formats], _stamp(doc))

    rows = _rows(trials_csv)
    n = np.array([int(r["number"]) for r in rows])
    obj = np.array([_num(r["objective"]) for r in rows])
    order = np.argsort(n)
    n, obj = n[order], obj[order]
    rows = [rows[i] for i in order]
    cand = {c["trial"]: c["objective"] for c in doc["candidates"]}
    best = doc["best"]["trial"]
    out = []

    fig, ax = plt.subplots(figsize=(6, 3.5))
    ax.plot(n, obj, "o", ms=3, color="0.5", label="trial")
    ax.plot(n, np.minimum.accumulate(obj), "-", color="k", lw=1, label="best so far")
    ax.plot(list(cand), list(cand.values()), "s", mfc="none", color="C3", label="evaluated again")
    ax.set_yscale("symlog", linthresh=1.0)
    ax.set(xlabel="trial", ylabel="objective (sum of squared scores)", title=f"fit {doc['name']}")
    ax.legend(fontsize=8)
    out += _save(fig, "objective")

    space = doc["space"]
    fig, axes = plt.subplots(len(space), 1, figsize=(6, 1.6 * len(space) + 0.6), sharex=True, squeeze=False)
    for ax, p in zip(axes[:, 0], space):
        v = np.array([_num(r[p["key"]]) for r in rows])
        ax.plot(n, v, "o", ms=3, color="0.4")
        i = int(np.nonzero(n == best)[0][0]) if best in n else None
        if i is not None:
            ax.plot(n[i], v[i], "*", ms=10, color="C3")
        ax.set_ylim(p["lo"] - 0.05 * (p["hi"] - p["lo"]), p["hi"] + 0.05 * (p["hi"] - p["lo"]))
        ax.set_ylabel(p["name"] + (" (factor)" if p["kind"] == "scale" else ""), fontsize=8)
    axes[-1, 0].set_xlabel("trial")
    out += _save(fig, "parameters")

    ts = doc["targets"]
    fig, ax = plt.subplots(figsize=(6, 0.45 * len(ts) + 1.2))
    span = 3.0
    for i, t in enumerate(ts):
        v, sem = t["value"], t["sem"] or 0.0
        if t["rule"] == "wls":  # a data file: every row's residual (model - data) / sd, met within +-2
            ax.fill_between([-2.0, 2.0], i - 0.3, i + 0.3, color="C0", alpha=0.15, lw=0)
            res = [r["residual"] for r in t["data"]["rows"]]
            ax.plot(res, [i] * len(res), "|", ms=10, color="C2" if t["met"] else "C3")
            continue
        if t["rule"] == "z":  # z, met within +-2
            x, scale, met = t["score"], t["target"]["sd"], (-2.0, 2.0)
        else:  # the value against its band: the band is [-1, 1] (one-sided: its edge at -1 or 1)
            lo, hi = t["band"]["lo"], t["band"]["hi"]
            if lo is not None and hi is not None:
                scale = (hi - lo) / 2
                x, met = (v - (lo + hi) / 2) / scale if v is not None else math.nan, (-1.0, 1.0)
            elif lo is not None:
                scale = abs(lo) or 1.0
                x, met = -1 + (v - lo) / scale if v is not None else math.nan, (-1.0, span)
            else:
                scale = abs(hi) or 1.0
                x, met = 1 + (v - hi) / scale if v is not None else math.nan, (-span, 1.0)
        ax.fill_between(list(met), i - 0.3, i + 0.3, color="C0", alpha=0.15, lw=0)
        ax.errorbar([x], [i], xerr=[sem / scale], fmt="o", color="C2" if t["met"] else "C3")
    ax.set_yticks(range(len(ts)), [t["id"] for t in ts], fontsize=8)
    ax.axvline(0, color="0.7", lw=0.8)
    ax.set(xlabel="at the best point: z, or the value against its band (the band is [-1, 1]), ± sem; "
                  "a data file: each row's z",
           title="targets at the best point (shaded: the band, or |z| ≤ 2; green: met)")
    out += _save(fig, "targets")

    groups = [k[len("group:"):] for k in (rows[0] if rows else {}) if k.startswith("group:")]
    if len(groups) >= 2:
        pairs = [(a, b) for i, a in enumerate(groups) for b in groups[i + 1:]][:3]
        fig, axes = plt.subplots(1, len(pairs), figsize=(4 * len(pairs), 3.6), squeeze=False)
        for ax, (a, b) in zip(axes[0], pairs):
            x = np.array([_num(r[f"group:{a}"]) for r in rows])
            y = np.array([_num(r[f"group:{b}"]) for r in rows])
            ok = np.isfinite(x) & np.isfinite(y)
            front = np.zeros_like(ok)
            front[ok] = pareto(x[ok], y[ok])
            ax.plot(x[ok], y[ok], "o", ms=3, color="0.6", label="trial")
            f = np.argsort(x[front])
            ax.plot(x[front][f], y[front][f], "o-", ms=4, color="C3", label="front")
            ax.set_xscale("symlog", linthresh=1.0)
            ax.set_yscale("symlog", linthresh=1.0)
            ax.set(xlabel=f"{a} (sum of squared scores)", ylabel=f"{b}")
            ax.legend(fontsize=8)
        fig.suptitle("trade-off between the target groups over the trials")
        out += _save(fig, "front")
    return out
