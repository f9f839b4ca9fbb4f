"""NetCDF output with provenance: every output says where it came from
(docs/reliability.md).  Files are written to a temporary name in the target directory
and renamed into place, so a killed job never leaves a file that looks
complete."""

from __future__ import annotations

import datetime as _dt
import errno
import hashlib
import json
import os
import platform
import re
import shlex
import stat
import subprocess
import sys
from importlib import metadata
from pathlib import Path

import numpy as np

from . import __version__
from .record import Record

SOFTWARE = ("numpy", "scipy", "numba", "xarray", "netCDF4", "matplotlib", "snakemake")


def git_state(repo: str | Path | None = None) -> dict[str, str]:
    """Commit and dirty flag of the git work tree at `repo` (the directory the
    workflow runs in, passed by the CLI's `--workdir-git`; default: the
    current directory).  "unknown" outside a repository."""
    repo = Path(repo) if repo is not None else Path.cwd()
    try:
        commit = subprocess.run(["git", "rev-parse", "HEAD"], cwd=repo, capture_output=True,
                                text=True, check=True, timeout=10).stdout.strip()
        status = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=repo,
                                capture_output=True, text=True, check=True, timeout=10).stdout
        top = subprocess.run(["git", "rev-parse", "--show-toplevel"], cwd=repo, capture_output=True,
                             text=True, check=True, timeout=10).stdout.strip()
        out = {"git_commit": commit, "git_dirty": "true" if status.strip() else "false", "git_workdir": top}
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
    try:  # the installed distribution (may differ from the imported source)
        out["myofiber_installed"] = metadata.version("myofiber")
    except metadata.PackageNotFoundError:
        out["myofiber_installed"] = "not installed"
    for name in SOFTWARE:
        try:
            out[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            pass
    return out


def provenance(ps=None, command: list[str] | str | None = None, workdir: str | Path | None = None,
               **extra) -> dict[str, str]:
    """Global attributes: code version, parameters (resolved, JSON, hash),
    recipe, command, software versions, creation time, plus `extra`.
    `workdir`: the directory whose git state is recorded (default: cwd)."""
    attrs: dict[str, str] = {
        "Conventions": "CF-1.10",
        "source": "myofiber single-fibre model (Xu & Chen 2026; docs/model/)",
        "created": _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds"),
        "software_versions": json.dumps(software_versions(), sort_keys=True),
        "command": command if isinstance(command, str) else " ".join(command or sys.argv),
        "host": platform.node(),
        "myofiber_location": str(Path(__file__).resolve().parent),
    }
    attrs.update(git_state(workdir))
    if ps is not None:
        attrs["parameters"] = ps.canonical_json()
        attrs["parameters_hash"] = ps.hash()
        attrs["parameter_recipe"] = json.dumps(ps.recipe())
    for k, v in extra.items():
        attrs[k] = v if isinstance(v, str) else json.dumps(v, sort_keys=True, default=str)
    return attrs


class InputError(ValueError):
    """An input file that is missing, unreadable, or from the wrong step; the
    message names the file."""


def _pid_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # exists, owned by someone else
        return True
    return True


def temp_path(path: str | Path) -> Path:
    """Temp name for an atomic write of `path`: `.NAME.HOST-PID.tmpSUFFIX` in
    the same directory (the suffix stays last, so writers that pick the
    format from it still work).  Temps of `path` left by dead processes of
    this host (a SIGKILL skips every `finally`) are removed first."""
    path = Path(path)
    host = platform.node().replace("-", "_").replace(".", "_") or "host"
    if path.parent.is_dir():
        for old in path.parent.glob(f".{glob_escape(path.name)}.*.tmp{glob_escape(path.suffix)}"):
            tag = old.name[len(path.name) + 2:].rsplit(".tmp", 1)[0]
            h, _, pid = tag.rpartition("-")
            if h == host and pid.isdigit() and not _pid_alive(int(pid)):
                try:
                    old.unlink()
                except OSError:
                    pass
    return path.with_name(f".{path.name}.{host}-{os.getpid()}.tmp{path.suffix}")


def glob_escape(text: str) -> str:
    import glob

    return glob.escape(text)


def check_writable(path: str | Path, what: str = "--out") -> Path:
    """Before computing: can `path` be written?  It must not be a directory,
    and its nearest existing ancestor must be a writable directory (probed
    by creating and removing a temp file, which also catches read-only file
    systems for root).  Raises InputError naming the option and path."""
    path = Path(path)
    if path.is_dir():
        raise InputError(f"{what} {path}: is a directory")
    if not path.name or path.name in (".", ".."):
        raise InputError(f"{what} {path!s}: not a file name")
    anc = path.parent
    while not anc.exists():
        if anc == anc.parent:
            break
        anc = anc.parent
    if not anc.is_dir():
        raise InputError(f"{what} {path}: {anc} is not a directory")
    probe = anc / f".myofiber-probe.{os.getpid()}"
    try:
        probe.touch()
        probe.unlink()
    except OSError as exc:
        raise InputError(f"{what} {path}: cannot write in {anc} ({exc.strerror or exc})") from None
    return path


def free_bytes(directory: str | Path) -> int:
    """Bytes an unprivileged writer may still use on the file system of `directory`."""
    st = os.statvfs(directory)
    return st.f_bavail * st.f_frsize


_SPECIAL = ((stat.S_ISFIFO, "a FIFO"), (stat.S_ISCHR, "a character device"), (stat.S_ISBLK, "a block device"),
            (stat.S_ISSOCK, "a socket"), (stat.S_ISDIR, "a directory"))


def _same_file(a: Path, b: Path) -> bool:
    if a.resolve() == b.resolve():
        return True
    try:
        return os.path.samefile(a, b)  # hard links, bind mounts
    except OSError:
        return False


def check_outputs(outputs, inputs=(), size: float = 0.0) -> list[Path]:
    """The one output rule (docs/reliability.md), before computing.  `outputs`: paths or
    (option, path) pairs; `inputs`: the command's input files; `size`: an
    estimate of the bytes written (all outputs).  Every output can be
    written (check_writable); an existing one is a regular file: a FIFO,
    device, socket or directory is refused, and so is a symbolic link (an
    atomic write would replace the link, not write its target: say which
    one you mean); no output is an input (resolved paths, or the same inode)
    or another output; and the file system has room for `size`.  Raises
    InputError naming the option and path."""
    pairs = [(o if isinstance(o, tuple) else ("--out", o)) for o in outputs]
    pairs = [(what, Path(p)) for what, p in pairs if p]
    seen: dict[Path, str] = {}
    for what, path in pairs:
        if path.is_symlink():
            raise InputError(f"{what} {path}: is a symbolic link (to {os.readlink(path)}); "
                             "name the file itself or remove the link")
        if path.exists():
            mode = path.stat().st_mode
            for test, name in _SPECIAL:
                if test(mode):
                    raise InputError(f"{what} {path}: is {name}, not a regular file; refusing to replace it")
        check_writable(path, what)
        for q in inputs:
            if _same_file(path, Path(q)):
                raise InputError(f"{what} {path}: is the input {q}; refusing to overwrite an input")
        key = path.resolve()
        if key in seen:
            raise InputError(f"{what} {path}: is also {seen[key]}; two outputs cannot be one file")
        seen[key] = f"{what} {path}"
    if pairs and size > 0:
        anc = pairs[0][1].resolve().parent
        while not anc.exists():
            anc = anc.parent
        free = free_bytes(anc)
        if free < size:
            raise InputError(f"{pairs[0][0]} {pairs[0][1]}: {free / 1e6:.3g} MB free in {anc}, the output "
                             f"needs about {size / 1e6:.3g} MB")
    return [p for _, p in pairs]


def _write_error(path: Path, exc: BaseException) -> OSError:
    """A failed write as an OSError naming the path and the OS reason:
    netCDF4 reports a full disk as "NetCDF: HDF error", so the free space
    tells that case apart."""
    if isinstance(exc, OSError) and exc.errno is not None:
        return OSError(exc.errno, exc.strerror or str(exc), str(path))
    try:
        full = free_bytes(path.parent) < 1 << 20
    except OSError:
        full = False
    if full:
        return OSError(errno.ENOSPC, os.strerror(errno.ENOSPC), str(path))
    return OSError(errno.EIO, f"write failed ({type(exc).__name__}: {exc})", str(path))


def write_text(path: str | Path, text: str) -> Path:
    """Atomic text write: a temp name in the same directory (temp_path),
    then rename; a failure leaves neither the temp nor a partial file and
    is an OSError naming the path.  The caller checked the output first
    (check_outputs)."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temp_path(path)
    try:
        try:
            tmp.write_text(text)
            os.replace(tmp, path)
        except OSError as exc:
            raise _write_error(path, exc) from None
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def relative_inputs(ds: xr.Dataset, out: str | Path) -> xr.Dataset:
    """Rewrite the `inputs` attribute (paths as given, relative to the cwd)
    relative to the directory of `out`, the file that will list them, so
    that `lineage` finds them from anywhere."""
    if "inputs" not in ds.attrs:
        return ds
    base = Path(out).resolve().parent
    paths = json.loads(ds.attrs["inputs"])
    ds.attrs["inputs"] = json.dumps([os.path.relpath(Path(p).resolve(), base) for p in paths])
    ds.attrs["inputs_relative_to"] = "file"
    return ds


def read_checked(path: str | Path, kinds: str | tuple[str, ...] = (), variables=(),
                 figure: str | None = None) -> xr.Dataset:
    """Read a NetCDF made by an earlier step and check that it is from the
    right one: its `protocol` kind is in `kinds` (simulation files) or its
    `figure` attribute is `figure` (figure datasets), and it has every
    name in `variables`.  Every failure is an InputError naming the file."""
    path = Path(path)
    if not path.is_file():
        raise InputError(f"{path}: no such file" if not path.exists() else f"{path}: not a file")
    try:
        ds = read_netcdf(path)
    except (OSError, ValueError, RuntimeError, KeyError, IndexError) as exc:
        # netCDF4 raises OSError for truncated/empty files, xarray ValueError
        # when no backend recognises it
        raise InputError(f"{path}: not a readable NetCDF file ({type(exc).__name__}: "
                         f"{str(exc).splitlines()[0] if str(exc) else ''})") from None
    if figure is not None and figure not in (ds.attrs.get("figure"), ds.attrs.get("builder")):
        got = ds.attrs.get("figure") or json.loads(ds.attrs.get("protocol", "{}") or "{}").get("kind", "?")
        raise InputError(f"{path}: expected the dataset of {figure}, got {got!r}")
    return check_dataset(ds, path, kinds, variables)


def check_dataset(ds: xr.Dataset, name, kinds: str | tuple[str, ...] = (), variables=()) -> xr.Dataset:
    """The checks of `read_checked` on a dataset already read (`name` for the
    messages): its `protocol` kind is in `kinds`, and every name in
    `variables` is there and numeric."""
    kinds = (kinds,) if isinstance(kinds, str) else tuple(kinds)
    if kinds:
        try:
            kind = json.loads(ds.attrs.get("protocol", "{}")).get("kind", "")
        except (json.JSONDecodeError, AttributeError):
            raise InputError(f"{name}: attribute 'protocol' is not a JSON object") from None
        if kind not in kinds:
            raise InputError(f"{name}: expected a file of kind {'/'.join(kinds)}, got kind {kind or 'none'!r}")
    missing = [v for v in variables if v not in ds.variables]
    if missing:
        raise InputError(f"{name}: lacks variable(s) {', '.join(missing)}")
    text = [f"{v} ({ds[v].dtype})" for v in variables if ds[v].dtype.kind not in "biuf"]
    if text:
        raise InputError(f"{name}: variable(s) {', '.join(text)} not numeric")
    return ds


def check_units(ds: xr.Dataset, name, expected) -> None:
    """Each variable of `expected` ({name: unit}) present in `ds` carries that
    unit (the same unit in UDUNITS terms: "pN nm" is "pN*nm"); a file whose
    numbers are in another unit, even a convertible one, is refused rather
    than mixed with others.  InputError naming the file and variable."""
    import cf_units

    for var, unit in expected.items():
        if var not in ds.variables:
            continue
        got = ds[var].attrs.get("units")
        try:
            same = got is not None and cf_units.Unit(got) == cf_units.Unit(unit)
        except ValueError:
            same = False
        if not same:
            raise InputError(f"{name}: {var} has units {got!r}, expected {unit!r}")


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
    what = None
    if kind == "excitation":
        what = "excitation alone (docs/model/excitation.md)"
    elif kind:
        from .protocols import registry

        e = registry.entry(registry.kind_of(proto))
        what = e.title if e is not None else f"{kind} protocol ensemble"
    if figure:
        what = f"data of figure {figure}"
    elif what is None:
        what = "output"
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


def _cf_ready(ds, command=None):
    """A shallow copy with the condition as a scalar coordinate and the CF
    global attributes (the caller's dataset or Record is left as it is)."""
    out = ds.copy(deep=False)
    cond = out.attrs.get("condition")
    if cond and "condition" not in out.variables:
        out = out.assign_coords(condition=((), str(cond), {"long_name": "pipeline condition (parameter set) name"}))
    out.attrs.update(cf_globals(out, command))
    return out


def _encoding(ds) -> dict:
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


def _cf_encoded(rec: Record, encoding: dict) -> dict:
    """{name: (dims, data, attrs, fill value, compressed)} of a Record as
    xarray's CF encoder gives them to netCDF4 (so that a Record's file and
    its Dataset's file are the same): a float variable gets a NaN
    _FillValue; a requested integer dtype takes the fill value where the
    data are NaN; a string becomes a UTF-8 character array along a
    `string<N>` dimension; each data variable lists the non-dimension
    coordinates whose dimensions it has in `coordinates`."""
    aux = [k for k in rec.coord_names if rec[k].dims != (k,)]
    out = {}
    for name, v in rec.variables.items():
        enc = encoding.get(name, {})
        dims, data, attrs, fill = v.dims, v.data, dict(v.attrs), None
        if data.dtype.kind in "USO":
            raw = np.char.encode(data.astype(str), "utf-8")
            n = max(1, raw.dtype.itemsize)
            data = raw.astype(f"S{n}").reshape(raw.shape + (1,)).view("S1")
            dims = dims + (f"string{n}",)
            attrs["_Encoding"] = "utf-8"
        elif data.dtype.kind not in "iuf":
            # xarray writes these with attributes of its own (a bool as int8 with dtype: bool, ...)
            raise TypeError(f"variable {name!r}: a Record writes integers, floats and strings, not {data.dtype}")
        else:
            dtype = np.dtype(enc.get("dtype", data.dtype))
            fill = enc.get("_FillValue", np.nan if dtype.kind == "f" else None)
            if dtype != data.dtype:
                if data.dtype.kind == "f" and fill is not None:
                    data = np.where(np.isnan(data), fill, data)
                data = (np.round(data) if dtype.kind in "iu" else data).astype(dtype)
        if name not in rec.coord_names:
            mine = sorted(c for c in aux if set(rec[c].dims) <= set(v.dims))
            if mine:
                attrs["coordinates"] = " ".join(mine)
        out[name] = (dims, data, attrs, fill, bool(enc.get("zlib")))
    lone = [c for c in aux if not any(c in a.get("coordinates", "").split() for _, _, a, _, _ in out.values())]
    if lone:
        raise ValueError(f"coordinate(s) {', '.join(lone)} belong to no data variable")
    return out


def _write_record(rec: Record, path: Path, encoding: dict) -> None:
    """A Record's NetCDF-4 file, written with netCDF4 itself (no xarray)."""
    import netCDF4

    variables = _cf_encoded(rec, encoding)
    with netCDF4.Dataset(path, mode="w", format="NETCDF4", clobber=True) as nc:
        for dims, data, *_ in variables.values():
            for d, n in zip(dims, data.shape):
                if d not in nc.dimensions:
                    nc.createDimension(d, n)
        for name, (dims, data, attrs, fill, zlib) in variables.items():
            var = nc.createVariable(name, data.dtype, dims, compression="zlib" if zlib else None,
                                    complevel=COMPRESSION["complevel"], shuffle=True, fill_value=fill)
            var.setncatts(attrs)
            var.set_auto_maskandscale(False)
            var.set_auto_chartostring(False)
            var[...] = data
        nc.setncatts(rec.attrs)


def write_netcdf(ds, path: str | Path, command: list[str] | None = None) -> Path:
    """Atomic write of a Dataset or a Record: temp file in the same
    directory, then rename.  Adds the CF global attributes (`cf_globals`)
    and compresses the variables."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = temp_path(path)
    try:
        ds = _cf_ready(ds, command)
        try:
            if isinstance(ds, Record):
                _write_record(ds, tmp, _encoding(ds))
            else:
                ds.to_netcdf(tmp, engine="netcdf4", encoding=_encoding(ds))
            os.replace(tmp, path)
        except (OSError, RuntimeError) as exc:
            raise _write_error(path, exc) from None
    finally:
        if tmp.exists():
            tmp.unlink()
    return path


def read_netcdf(path: str | Path) -> xr.Dataset:
    import xarray as xr

    with xr.open_dataset(path, engine="netcdf4") as ds:
        return ds.load()


def lineage(path: str | Path, _chain: tuple[str, ...] = ()) -> dict:
    """A file's provenance and, recursively, that of the files it was made
    from.  Inputs are resolved relative to the file that lists them (or to
    the cwd for files written before that convention); a file already on
    the current chain is reported as a cycle instead of being followed."""
    path = Path(path)
    key = str(path.resolve())
    node = {"file": str(path)}
    if key in _chain:
        node["cycle"] = True
        return node
    ds = read_checked(path)
    keys = ("created", "git_commit", "git_dirty", "git_diff_sha256", "git_workdir", "condition", "parameters_hash",
            "parameter_recipe", "command", "seeds", "protocol", "protocol_sha256", "protocol_text",
            "snakemake_rule", "wildcards", "figure")
    node.update({k: ds.attrs[k] for k in keys if k in ds.attrs})
    try:
        inputs = json.loads(ds.attrs.get("inputs", "[]"))
    except json.JSONDecodeError:
        raise InputError(f"{path}: attribute 'inputs' is not JSON") from None
    if not isinstance(inputs, list):
        raise InputError(f"{path}: attribute 'inputs' is not a list")
    base = path.parent if ds.attrs.get("inputs_relative_to") == "file" else Path.cwd()
    node["inputs"] = []
    for p in inputs:
        q = base / p
        if not q.exists():
            node["inputs"].append({"file": str(q), "missing": True})
        else:
            node["inputs"].append(lineage(q, _chain + (key,)))
    return node


def to_dataset(ps, frequency_hz: float, duration_ms: float, sample_ms: float,
               t_off_ms: float | None = None) -> xr.Dataset:
    """Deprecated name of protocols.paper.excitation_trace: it runs the
    excitation model, which this module (files and provenance) does not."""
    import warnings

    from .protocols import paper

    warnings.warn("myofiber.io.to_dataset runs a simulation: call myofiber.protocols.paper.excitation_trace",
                  DeprecationWarning, stacklevel=2)
    return paper.excitation_trace(ps, frequency_hz, duration_ms, sample_ms, t_off_ms)


# the model's molar concentrations (params, docs/model/parameters.md) in UDUNITS spelling:
# uM -> umol/L, mM -> mmol/L, also inside compound units (uM*um^3/ms)
_MOLAR = re.compile(r"(?<![A-Za-z])([unpm]?)M(?![A-Za-z])")


def udunits(unit: str) -> str:
    return _MOLAR.sub(lambda m: f"{m.group(1)}mol/L" if m.group(1) else "mol/L", unit)
