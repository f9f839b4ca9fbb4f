"""Drawing helpers the plotters share: the figure grid, error-bar curves
that mark what they cannot draw, legends, the title and footer."""

from __future__ import annotations

import json
import math

import numpy as np
from matplotlib.lines import Line2D

from .data import UNSTEADY_FRACTION, UNSTEADY_SEMS
from .save import footer
from .style import plt, resolve

LETTERS = "abcdefghijklmnopqrstuvwxyz"


def setup(style, nrows, ncols, height_scale=1.0):
    """(resolved style, figure, 2-d array of axes)."""
    s = resolve(style)
    plt.rcParams.update({"font.size": s["font_size"]})
    fig, ax = plt.subplots(nrows, ncols, figsize=(s["width_in"], s["height_in"] * height_scale),
                           dpi=s["dpi"], squeeze=False)
    return s, fig, ax


def eb(ax, x, y, yerr, xerr=None, hollow=None, **kw):
    """Error-bar curve.  A point without a finite mean (every run slipped, or
    the load missing) is marked by a cross on the x axis instead of being
    dropped; points flagged in `hollow` (unsteady slide) get hollow markers."""
    x, y = np.asarray(x, float), np.asarray(y, float)
    ok = np.isfinite(x) & np.isfinite(y)
    lost = np.isfinite(x) & ~np.isfinite(y)
    color = kw.get("color")
    if lost.any():
        ax.plot(x[lost], np.full(lost.sum(), 0.02), transform=ax.get_xaxis_transform(), ls="none", marker="x",
                ms=5, mew=1.2, color=color, clip_on=False, zorder=5)
        ax._myo_lost = True
    if not ok.any():
        return None
    ye = None if yerr is None else np.nan_to_num(np.asarray(yerr, float)[ok])
    xe = None if xerr is None else np.nan_to_num(np.asarray(xerr, float)[ok])
    kw.setdefault("capsize", 2)
    kw.setdefault("ms", 3.5)
    kw.setdefault("lw", 1.0)
    kw.setdefault("elinewidth", 0.7)
    out = ax.errorbar(x[ok], y[ok], yerr=ye, xerr=xe, **kw)
    if hollow is not None:
        h = np.asarray(hollow, bool) & ok
        if h.any() and kw.get("marker", "none") not in ("none", "", None):
            ax.plot(x[h], y[h], ls="none", marker=kw["marker"], ms=kw["ms"] + 0.6, mfc="white",
                    mec=color, mew=1.0, zorder=4)
            ax._myo_hollow = True
    return out


def legend(ax, s, **kw):
    """Legend of the curves of this axes (one entry per label); the keys of
    the hollow and crossed marks are one line under the figure (`marks_key`)."""
    h, l = ax.get_legend_handles_labels()
    seen, hh, ll = set(), [], []
    for a, b in zip(h, l):
        if b not in seen:
            seen.add(b)
            hh.append(a)
            ll.append(b)
    if hh:
        kw.setdefault("frameon", True)
        kw.setdefault("framealpha", 0.85)
        kw.setdefault("edgecolor", "none")
        kw.setdefault("fontsize", s["font_size"] - 1)
        ax.legend(hh, ll, **kw)


def marks_key(fig, s):
    """One legend line under the figure for the marks any panel uses."""
    hh, ll = [], []
    if any(getattr(a, "_myo_hollow", False) for a in fig.axes):
        hh.append(Line2D([], [], ls="none", marker="o", mfc="white", mec="0.3"))
        ll.append(f"hollow marker: the two half-window velocities differ by > {UNSTEADY_FRACTION:.0%} "
                  f"(and > {UNSTEADY_SEMS:g} sem): a decelerating slide, not a steady state")
    if any(getattr(a, "_myo_lost", False) for a in fig.axes):
        hh.append(Line2D([], [], ls="none", marker="x", color="0.3"))
        ll.append("× on the axis: no finite mean at that load (every run slipped, or no run)")
    unplaced = getattr(fig, "_myo_unplaced", 0)
    if unplaced:
        hh.append(Line2D([], [], ls="none", marker="x", color="0.3"))
        ll.append(f"not drawn: {unplaced} (frequency, load) point(s) without a finite mean velocity "
                  "(every run slipped), which has no place on a velocity axis")
    if hh:
        fig.legend(hh, ll, loc="upper left", bbox_to_anchor=(0.0, 0.0), ncol=1, frameon=False,
                   fontsize=s["font_size"] - 1)


def replicates_text(ds) -> str:
    n = json.loads(ds.attrs.get("replicates", "null") or "null")
    if not n:
        return ""
    n = sorted(set(n)) if isinstance(n, list) else [n]
    return f"n = {n[0]} replicates" if len(n) == 1 else f"n = {n[0]}–{n[-1]} replicates"


def suptitle(fig, text, ds, s=None):
    """Title with the replicate count; the hashes and commit go to a footer
    and to the file metadata (save.save), not into the title."""
    s = s or resolve(None)
    text = text.rstrip()
    n = replicates_text(ds)
    lines = text.split("\n")
    lines[0] = f"{lines[0]}, {n}" if n else lines[0]
    fig.suptitle("\n".join(lines), fontsize=s["font_size"] + 1)
    footer(fig, ds, s)
    marks_key(fig, s)


def unsteady(ds, sel):
    return ds["unsteady"].sel(sel).values.astype(bool) if "unsteady" in ds else None


def floor0(a, axis="y"):
    """Start the axis at 0 unless some data (error bars included) lie below
    it, in which case keep them visible and mark the zero line."""
    lo = a.dataLim.y0 if axis == "y" else a.dataLim.x0
    if lo >= 0:
        (a.set_ylim if axis == "y" else a.set_xlim)(0, None)
    else:
        (a.axhline if axis == "y" else a.axvline)(0.0, color="0.6", lw=0.6, zorder=0)


def same_limits(rows, x=False):
    """The same y (and x) range across each row of axes, so the columns
    compare by eye."""
    for row in rows:
        lo = min(a.get_ylim()[0] for a in row)
        hi = max(a.get_ylim()[1] for a in row)
        for a in row:
            a.set_ylim(lo, hi)
        if x:
            xlo = min(a.get_xlim()[0] for a in row)
            xhi = max(a.get_xlim()[1] for a in row)
            for a in row:
                a.set_xlim(xlo, xhi)


def condition_text(ds) -> str:
    c = ds.attrs.get("condition")
    return f", condition {c}" if c else ""


def mean_sem(ds, name, sel):
    return {s: ds[f"{name}_{s}"].sel(sel).values for s in ("mean", "sem")}


def num(v, fmt: str) -> str:
    """A table number; "—" where there is none (NaN), never a raw 'nan'."""
    v = float(v)
    return format(v, fmt) if math.isfinite(v) else "—"
