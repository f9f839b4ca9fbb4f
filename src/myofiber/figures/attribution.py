"""The attribution matrix: targets x factors, one panel for "one in"
(paper + factor) and one for "one out" (reference - factor); colour = the
shift as a fraction of the paper->reference difference (clipped to ±1.5),
'*' where |shift| > 3 sem.  Drawn from the study's document."""

from __future__ import annotations

from pathlib import Path
from types import SimpleNamespace

import matplotlib
import numpy as np

from ..attribution import shift_fraction, significant
from .save import footer, save
from .style import plt, resolve

CLIP = 1.5  # |shift fraction| beyond this takes the end colour


def draw_matrix(doc: dict, outs, style: dict | None = None) -> list[Path]:
    """The matrix of `doc` (attribution.build, with its provenance) into
    every path of `outs`, in the configured style (dpi and font size; the
    size follows the number of targets and factors)."""
    s = resolve(style)
    small = max(s["font_size"] - 2, 4)
    kinds = [k for k in ("one_in", "one_out") if doc["rows"] and doc["rows"][0][k]]
    targets = [r["target"] for r in doc["rows"]]
    widest = max((len(doc["rows"][0][k]) for k in kinds), default=1)
    fig, axes = plt.subplots(1, max(1, len(kinds)), squeeze=False, dpi=s["dpi"],
                             figsize=(4 + 2.2 * len(kinds) + 0.5 * widest, 0.35 * len(targets) + 2.5))
    im = None
    for ax, kind in zip(axes[0], kinds):
        factors = list(doc["rows"][0][kind])
        m = np.full((len(targets), len(factors)), np.nan)
        for i, row in enumerate(doc["rows"]):
            for j, f in enumerate(factors):
                fr = shift_fraction(row, kind, f)
                if fr is not None:
                    m[i, j] = fr
                    ax.text(j, i, ("*" if significant(row, kind, f) else "") + f"{fr:.2f}", ha="center",
                            va="center", fontsize=small - 1, color="white" if abs(fr) > 1.0 else "black")
        cmap = matplotlib.colormaps["RdBu_r"].with_extremes(bad="0.85")  # diverging: the sign is the point
        im = ax.imshow(np.clip(m, -CLIP, CLIP), cmap=cmap, vmin=-CLIP, vmax=CLIP, aspect="auto")
        ax.set_xticks(range(len(factors)), factors, rotation=60, ha="right", fontsize=small)
        ax.set_yticks(range(len(targets)), targets if kind == kinds[0] else [""] * len(targets), fontsize=small)
        ax.set_title("one in: paper + factor" if kind == "one_in" else "one out: reference − factor",
                     fontsize=s["font_size"] - 1)
    if im is not None:
        fig.colorbar(im, ax=axes[0].tolist(), shrink=0.8,
                     label="shift / (reference − paper)   (* : |shift| > 3 sem)")
    fig.suptitle("Attribution: paper set vs the authors' program, factor by factor", fontsize=s["font_size"] + 1)
    prov = doc.get("provenance", {})
    stamp = SimpleNamespace(attrs={"parameters_hash": "per variant (attribution.json)",
                                   "git_commit": prov.get("git_commit", "unknown"), "git_dirty": prov.get("git_dirty")})
    footer(fig, stamp, s)
    return save(fig, outs, stamp)
