"""Saving a figure: every format from its suffix, atomically, with the
parameter hashes and the code commit in the file's metadata and a footer."""

from __future__ import annotations

from pathlib import Path

from matplotlib.figure import Figure

from .. import io
from .style import plt


def formats() -> set[str]:
    """The file formats matplotlib writes (the suffixes `save` accepts)."""
    return set(Figure().canvas.get_supported_filetypes())


def stamp(ds) -> tuple[str, str]:
    """(parameter hashes, code commit) of a figure dataset (or anything
    with the same `attrs`)."""
    hashes = ds.attrs.get("parameters_hash", "?") if ds is not None else "?"
    t1 = ds.attrs.get("T1_reference_hash") if ds is not None else None
    if t1 and t1 != hashes:
        hashes = f"{hashes}; T1 from {t1}"
    commit = ds.attrs.get("git_commit", "unknown") if ds is not None else "unknown"
    if ds is not None and ds.attrs.get("git_dirty") == "true":
        commit += " (dirty)"
    return str(hashes), str(commit)


def _version() -> str:
    from .. import __version__

    return __version__


def metadata(fig, ds, fmt: str) -> dict:
    title = fig._suptitle.get_text().split("\n")[0] if fig._suptitle is not None else "myofiber figure"
    hashes, commit = stamp(ds)
    what = f"parameters {hashes}; code {commit}"
    if fmt == "pdf":  # PDF info dictionary: only its standard keys
        return {"Title": title, "Subject": what, "Creator": f"myofiber {_version()}",
                "Keywords": f"parameters_hash={hashes} git_commit={commit}"}
    return {"Title": title, "Software": f"myofiber {_version()}", "Description": what,
            "parameters_hash": hashes, "git_commit": commit}


def footer(fig, ds, s):
    hashes, commit = stamp(ds)
    short = commit[:12] + (" (dirty)" if commit.endswith("(dirty)") else "")
    fig.text(0.995, 0.002, f"parameters {hashes} · code {short}", ha="right", va="bottom",
             fontsize=max(s["font_size"] - 3, 5), color="0.55")


def save(fig, outs, ds=None) -> list[Path] | Figure:
    """Save to every path in `outs` (format from the suffix), each written
    to a temporary name and moved into place only when all are drawn, with
    the parameter hashes and the commit in the file's metadata.  The outputs
    follow the CLI's output rule (io.check_outputs), for API calls too.  No
    `outs` (None): return the Figure itself (e.g. to show in a notebook).
    The one atomic writer of figures (text goes through io.write_text,
    NetCDF through io.write_netcdf)."""
    if outs is None:
        return fig
    paths = list(map(Path, [outs] if isinstance(outs, (str, Path)) else outs))
    done = []
    try:
        io.check_outputs([("outs", p) for p in paths])
        for path in paths:
            path.parent.mkdir(parents=True, exist_ok=True)
            tmp = io.temp_path(path)
            done.append((tmp, path))
            fmt = path.suffix.lstrip(".").lower()
            meta = metadata(fig, ds, fmt) if fmt in ("png", "pdf") else None
            fig.savefig(tmp, dpi=fig.dpi, bbox_inches="tight", metadata=meta)
        for tmp, path in done:
            tmp.replace(path)
    finally:
        plt.close(fig)
        for tmp, _ in done:
            tmp.unlink(missing_ok=True)
    return paths
