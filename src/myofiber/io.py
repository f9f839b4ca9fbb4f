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


def write_netcdf(ds: xr.Dataset, path: str | Path) -> Path:
    """Atomic write: temp file in the same directory, then rename."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp{os.getpid()}")
    try:
        ds.to_netcdf(tmp, engine="netcdf4")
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
