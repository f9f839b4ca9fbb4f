"""Figures of the global sensitivity study (sensitivity.py): a mu*-sigma
plane per output and the claim's robustness.  They draw from the study's
document (morris.json), not from a figure dataset."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import numpy as np

from ..morris import CLAIM_CENTER, CLAIM_HALF_WIDTH, CLAIM_MAX_SPREAD, factor_name, figure_names
from .save import footer, save
from .style import plt, resolve


def _stamp(doc):
    """A stand-in for a figure dataset's attributes (save.save reads them)."""
    p = doc.get("provenance", {})
    return SimpleNamespace(attrs={"parameters_hash": "per point (morris.json)",
                                  "git_commit": p.get("git_commit", "unknown"), "git_dirty": p.get("git_dirty")})


def _mu_sigma(doc, oid, s):
    e = doc["outputs"][oid]
    fig, ax = plt.subplots(figsize=(0.6 * s["width_in"], 0.6 * s["height_in"]), dpi=s["dpi"])
    names = [factor_name(f) for f in doc["factors"]]
    for i, name in enumerate(names):
        st = e["factors"][name]
        if st["mu_star"] is None:
            continue
        sig = st["significant"]
        ax.errorbar(st["mu_star"], st["sigma"], xerr=st["mu_star_conf"], fmt="o", ms=5, capsize=2,
                    color=f"C{i % 10}", mfc=f"C{i % 10}" if sig else "white")
        ax.annotate(name, (st["mu_star"], st["sigma"]), fontsize=s["font_size"] - 2, xytext=(3, 3),
                    textcoords="offset points")
        if st.get("step_floor") is not None:  # the floor of this factor's own steps
            ax.plot(st["step_floor"], st["sigma"], marker="|", ms=12, color=f"C{i % 10}")
    floor = e["noise"]["floor"]
    if floor is not None:
        ax.axvline(floor, color="0.4", ls="--", lw=1)
        # above the axes, where no factor's label can sit
        ax.text(floor, 1.0, " noise floor (repeats); |: floor of the factor's steps", va="bottom",
                transform=ax.get_xaxis_transform(), fontsize=s["font_size"] - 2, color="0.4")
    ax.set_xlabel(f"μ* (per factor range, {e['unit']})")
    ax.set_ylabel("σ")
    ax.set_xlim(left=0)
    ax.set_ylim(bottom=0)
    fig.suptitle(f"Morris μ*–σ, {oid}, set {doc['set']} ({e['trajectories']} trajectories; filled: significant)",
                 fontsize=s["font_size"] + 1)
    return fig


def _robustness(doc, s):
    c = doc["claim"]
    fig, (a, b, c3) = plt.subplots(1, 3, figsize=(s["width_in"], 0.55 * s["height_in"]), dpi=s["dpi"],
                                   gridspec_kw={"width_ratios": [1, 3, 2]}, layout="constrained")
    if c["fraction"] is not None:
        lo, hi = c["ci"]
        a.bar([0], [c["fraction"]], color="C0", yerr=[[c["fraction"] - lo], [hi - c["fraction"]]], capsize=4)
    a.set_xticks([0], [f"{c['holds']}/{c['points']}"])
    a.set_ylim(0, 1)
    a.set_ylabel("fraction of the design points")
    a.set_title(f"claim holds ({c['conf_level']:.0%} {c['interval']})", fontsize=s["font_size"])
    fl = sorted(c["flips"].items(), key=lambda kv: -kv[1]["flips"])
    frac = [v["flips"] / v["steps"] if v["steps"] else np.nan for _, v in fl]
    b.bar(range(len(fl)), frac, color="C1")
    b.set_xticks(range(len(fl)), [k for k, _ in fl], rotation=60, ha="right", fontsize=s["font_size"] - 1)
    b.set_ylim(0, 1)
    b.set_ylabel("fraction of the factor's steps")
    b.set_title("steps that flip the claim", fontsize=s["font_size"])
    freqs = doc["design"]["frequencies"]
    c3.axhspan(CLAIM_CENTER - CLAIM_HALF_WIDTH, CLAIM_CENTER + CLAIM_HALF_WIDTH, color="0.9")
    for p in doc["points"]:
        if p.get("u") is not None:  # a design point (the repeats are the set's own point)
            c3.plot(freqs, [np.nan if v is None else v for v in p["vvmax"]], "-o", ms=2, lw=0.6,
                    color="C2" if p["outputs"]["claim_holds"]["value"] == 1 else "C3", alpha=0.6)
    c3.set_xscale("log")
    c3.set_xticks(freqs, [f"{f:g}" for f in freqs])
    c3.minorticks_off()
    c3.set_xlabel("frequency (Hz)")
    c3.set_ylabel("v/Vmax at the peak")
    c3.set_title("design points (green: claim holds)", fontsize=s["font_size"])
    fig.suptitle(f"Robustness of the claim, set {doc['set']}: peak v/Vmax in {CLAIM_CENTER:g} ± "
                 f"{CLAIM_HALF_WIDTH:g} at every frequency, spread < {CLAIM_MAX_SPREAD:g}",
                 fontsize=s["font_size"] + 1)
    return fig


def draw(doc: dict, figure_dir, formats, style: dict | None = None) -> list[Path]:
    """Every figure of one set's document into figure_dir/<stem>.<format>."""
    s = resolve(style)
    written = []
    outputs = list(doc["outputs"])
    makers = [lambda o=o: _mu_sigma(doc, o, s) for o in outputs] + [lambda: _robustness(doc, s)]
    for stem, make in zip(figure_names(outputs), makers):
        fig = make()
        footer(fig, _stamp(doc), s)
        written += save(fig, [Path(figure_dir) / f"{stem}.{fmt}" for fmt in formats], _stamp(doc))
    return written
