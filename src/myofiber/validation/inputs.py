"""Indexing the input files: each ensemble file is matched to a (column,
role) by its `condition` attribute and to a (kind, frequency) by its
`protocol` attribute; only the variables the statistics read are loaded."""

from __future__ import annotations

import json

from ..protocols import registry

# the protocol kinds the validation reads and their variables: the registry's
NEEDS = registry.VALIDATION_NEEDS


class NotRun(Exception):
    """The inputs a target needs are not among the files (reported 'not run')."""


_kind = registry.kind_of


def _freq(f):
    return None if f is None else float(f)


def _read(path):
    """The variables the statistics read, loaded; the rest left on disk (a
    twitch file of 1000 replicates holds ~150 MB of traces, most unused)."""
    import xarray as xr

    with xr.open_dataset(path, engine="netcdf4") as ds:
        try:
            kind = _kind(json.loads(ds.attrs.get("protocol", "{}")))
        except json.JSONDecodeError:
            kind = ""
        keep = [v for v in NEEDS.get(kind, ()) if v in ds.data_vars]
        return ds[keep].load() if kind in NEEDS else ds.isel({d: slice(0, 0) for d in ds.dims})[[]].load()


def index(paths, columns):
    """({column: {role: {(kind, frequency or None): Dataset}}}, ignored),
    ignored = [{"file", "reason"}] for inputs no target of any column reads."""
    by_condition: dict = {}
    for col, roles in columns.items():
        for role, cond in roles.items():
            by_condition.setdefault(cond, []).append((col, role))
    out = {col: {role: {} for role in roles} for col, roles in columns.items()}
    ignored = []
    for p in paths:
        try:
            ds = _read(p)
        except (OSError, ValueError) as exc:  # missing, truncated, not NetCDF
            raise ValueError(f"{p}: cannot read it as NetCDF ({exc.__class__.__name__}: {exc})") from None
        if "protocol" not in ds.attrs:
            ignored.append({"file": str(p), "reason": "no protocol attribute (not an ensemble file)"})
            continue
        try:
            proto = json.loads(ds.attrs["protocol"])
        except json.JSONDecodeError:
            raise ValueError(f"{p}: the protocol attribute is not valid JSON") from None
        kind = _kind(proto)
        if kind not in NEEDS:
            ignored.append({"file": str(p), "reason": f"protocol kind {kind!r} is not read by the validation"})
            continue
        cond = ds.attrs.get("condition")
        if not cond:
            ignored.append({"file": str(p), "reason": "no condition attribute"})
            continue
        if cond not in by_condition:
            ignored.append({"file": str(p), "reason": f"condition {cond!r} is not in any column"})
            continue
        missing = [v for v in NEEDS[kind] if v not in ds.variables]
        if missing:
            raise ValueError(f"{p}: a {kind} file without {', '.join(missing)}")
        ds.attrs["_path"] = str(p)
        key = (kind, _freq(proto.get("frequency_hz")))
        for col, role in by_condition[cond]:
            group = out[col][role]
            if key in group:
                raise ValueError(f"two inputs for {col}/{role} {key[0]}"
                                 f"{'' if key[1] is None else f' {key[1]:g} Hz'}: {group[key].attrs['_path']} and {p}")
            group[key] = ds
    for col, roles in out.items():
        for role, group in roles.items():
            if not group:
                raise ValueError(f"--columns: {col}/{role} (condition {columns[col][role]!r}) matches no input "
                                 "file; give its files or leave the role out")
            hashes = {}
            for ds in group.values():
                hashes.setdefault(ds.attrs.get("parameters_hash", "?"), []).append(ds.attrs["_path"])
            if len(hashes) > 1:
                detail = "; ".join(f"{h}: {', '.join(v)}" for h, v in sorted(hashes.items()))
                raise ValueError(f"{col}/{role}: the inputs carry different parameter hashes ({detail})")
    return out, ignored


def _need(roles, role, kind, freq=None):
    if role not in roles:
        raise NotRun(f"role {role!r} is not mapped to a condition in this column")
    ds = roles[role].get((kind, _freq(freq)))
    if ds is None:
        raise NotRun(f"no {kind} input" + ("" if freq is None else f" at {float(freq):g} Hz") + f" for role {role!r}")
    return ds


def _iso_all(roles, role):
    if role not in roles:
        raise NotRun(f"role {role!r} is not mapped to a condition in this column")
    iso = {k[1]: ds for k, ds in roles[role].items() if k[0] == "isotonic"}
    if not iso:
        raise NotRun(f"no isotonic inputs for role {role!r}")
    return dict(sorted(iso.items()))
