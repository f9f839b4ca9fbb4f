"""NetCDF output with provenance (DEVELOPERS.md: every output says where it
came from).  Files are written to a temporary name in the target directory
and renamed into place, so a killed job never leaves a file that looks
complete."""

from __future__ import annotations

import datetime as _dt
import hashlib
import json
import os
import platform
import re
import shlex
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import xarray as xr

from . import __version__

SOFTWARE = ("numpy", "scipy", "numba", "xarray", "netCDF4", "matplotlib", "snakemake")


def git_state(repo: Path | None = None) -> dict[str, str]:
    """Commit and dirty flag of the code that runs (unknown outside a repo)."""
    repo = repo or Path(__file__).resolve().parents[2]
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=repo, capture_output=True,
                                text=True, check=True, timeout=10).stdout.strip()
        status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=repo,
                                capture_output=True, text=True, check=True, timeout=10).stdout
        out = {"git_commit": commit, "git_dirty": "true" if status.strip() else "false"}
        if status.strip():
            # a dirty tree: the hash of the uncommitted diff tells apart runs of
            # different uncommitted code on the same commit
            diff = subprocess.run(["git", "diff", "HEAD"], cwd=repo, capture_output=True,
                                  check=True, timeout=30).stdout
            out["git_diff_sha256"] = hashlib.sha256(diff).hexdigest()[:16]
        return out
    except (OSError, subprocess.SubprocessError):
        return {"git_commit": "unknown", "git_dirty": "unknown"}


def software_versions() -> dict[str, str]:
    out = {"python": platform.python_version(), "myofiber": __version__}
    for name in SOFTWARE:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pass
    return out


def provenance(ps=None, command: list[str] | str | None = None, **extra) -> dict[str, str]:
    """Global attributes: code version, parameters (resolved, JSON, hash),
    recipe, command, software versions, creation time, plus `extra`."""
    attrs: dict[str, str] = {
        "Conventions": "CF-1.10",
        "source": "myofiber single-fibre model (Xu & Chen 2026; MODEL.md)",
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "software_versions": json.dumps(software_versions(), sort_keys=True),
        "command": command if isinstance(command, str) else " ".join(command or sys.argv),
        "host": platform.node(),
    }
    attrs.update(git_state())
    if ps is not None:
        attrs["parameters"] = ps.canonical_json()
        attrs["parameters_hash"] = ps.hash()
        attrs["parameter_recipe"] = json.dumps(ps.recipe())
    for k, v in extra.items():
        attrs[k] = v if isinstance(v, str) else json.dumps(v, sort_keys=True, default=str)
    smk = os.environ.get("MYOFIBER_SNAKEMAKE_RULE")
    if smk:
        attrs["snakemake_rule"] = smk
    return attrs


REFERENCES = ("Xu & Chen, Effects of stimulation frequencies on energy efficiency of a muscle fiber "
              "during contraction, Biophysical Journal (2026)")
COMPRESSION = {"zlib": True, "complevel": 4}


def _title(ds: xr.Dataset) -> str:
    """A one-line CF title from what the file says about itself."""
    try:
        proto = json.loads(ds.attrs.get("protocol", "{}"))
    except (TypeError, json.JSONDecodeError):
        proto = {}
    kind = proto.get("kind") if isinstance(proto, dict) else None
    figure = ds.attrs.get("figure")
    cond = ds.attrs.get("condition")
    what = {"excitation": "excitation alone (MODEL.md §1-4)",
            "isotonic": "isotonic (force-velocity) ensemble (MODEL.md §8-9)",
            "isometric": "isometric length-clamp ensemble (MODEL.md §8)",
            "twitch": "twitch ensemble (MODEL.md §8)", "tetanus": "tetanus ensemble (MODEL.md §8)"}.get(kind)
    if figure:
        what = f"data of figure {figure}"
    elif what is None:
        what = "output"
    if kind == "twitch" or kind == "tetanus":
        if proto.get("stimulated") is False:
            what += ", no-stimulus control"
    if "frequency_hz" in proto and not figure:
        what += f", {float(proto['frequency_hz']):g} Hz"
    return f"myofiber {what}" + (f", condition {cond}" if cond else "")


def cf_globals(ds: xr.Dataset, command: list[str] | None = None) -> dict[str, str]:
    """CF 1.10 global attributes beside the provenance ones: title, history
    (creation time and the shell-quoted command line), references,
    date_created (= the provenance `created`).  Rewritten on every write:
    a file made from others (an aggregate) must not carry their history."""
    now = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    argv = command if command is not None else [Path(sys.argv[0]).name or "myofiber"] + sys.argv[1:]
    return {"Conventions": "CF-1.10", "title": _title(ds), "references": REFERENCES,
            "date_created": ds.attrs.get("created", now),
            "history": f"{now}: {shlex.join(str(a) for a in argv)}"}


def _cf_ready(ds: xr.Dataset, command=None) -> xr.Dataset:
    """A shallow copy with the condition as a scalar coordinate and the CF
    global attributes (the caller's dataset is left as it is)."""
    out = ds.copy(deep=False)
    cond = out.attrs.get("condition")
    if cond and "condition" not in out.variables:
        out = out.assign_coords(condition=((), str(cond), {"long_name": "pipeline condition (parameter set) name"}))
    out.attrs.update(cf_globals(out, command))
    return out


def _encoding(ds: xr.Dataset) -> dict:
    """zlib level 4 on every numeric variable (coordinates included); strings
    as CF character arrays (netCDF4 1.7.5 crashes reading a scalar
    variable-length string while another handle of the file is open)."""
    enc = {}
    for name, v in ds.variables.items():
        if v.dtype.kind in "biufc" and v.ndim > 0:
            # keep a requested on-disk type (a count with NaN for slipped runs: int + _FillValue)
            enc[name] = {k: v.encoding[k] for k in ("dtype", "_FillValue") if k in v.encoding}
            enc[name].update(COMPRESSION)
        elif v.dtype.kind in "USO":
            enc[name] = {"dtype": "S1"}
    return enc


def write_netcdf(ds: xr.Dataset, path: str | Path, command: list[str] | None = None) -> Path:
    """Atomic write: temp file in the same directory, then rename.  Adds the
    CF global attributes (`cf_globals`) and compresses the variables."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        ds = _cf_ready(ds, command)
        ds.to_netcdf(tmp, engine="netcdf4", encoding=_encoding(ds))
        os.replace(tmp, path)
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def read_netcdf(path: str | Path) -> xr.Dataset:
    with xr.open_dataset(path, engine="netcdf4") as ds:
        return ds.load()


def lineage(path: str | Path) -> dict:
    """A file's provenance and, recursively, that of the files it was made from."""
    ds = read_netcdf(path)
    keys = ("created", "git_commit", "git_dirty", "git_diff_sha256", "condition", "parameters_hash", "parameter_recipe",
            "command", "seeds", "protocol", "snakemake_rule", "wildcards")
    node = {"file": str(path)}
    node.update({k: ds.attrs[k] for k in keys if k in ds.attrs})
    inputs = json.loads(ds.attrs.get("inputs", "[]"))
    node["inputs"] = [lineage(p) if Path(p).exists() else {"file": p, "missing": True} for p in inputs]
    return node


# ---- the excitation run as a dataset (moved from excitation.py) ----------------
def to_dataset(ps, frequency_hz: float, duration_ms: float, sample_ms: float,
               t_off_ms: float | None = None) -> xr.Dataset:
    """Excitation run as an xarray Dataset (time in ms from stimulation onset)."""
    from . import excitation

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


# the model's molar concentrations (params, MODEL.md) in UDUNITS spelling:
# uM -> umol/L, mM -> mmol/L, also inside compound units (uM*um^3/ms)
_MOLAR = re.compile(r"(?<![A-Za-z])([unpm]?)M(?![A-Za-z])")


def udunits(unit: str) -> str:
    return _MOLAR.sub(lambda m: f"{m.group(1)}mol/L" if m.group(1) else "mol/L", unit)
