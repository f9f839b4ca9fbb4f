"""The targets file (config/validation_targets.yaml) and the report's
columns: loading and checking them, the roles the targets read, the ids of
the attribution study's targets, and the bands."""

from __future__ import annotations

import math
from pathlib import Path

from .. import yamlio
from .statistics import STATISTICS


def schema() -> dict:
    """The targets file's schema; its `statistic` enum is the registered
    statistics (one list: a new statistic needs no schema edit)."""
    doc = yamlio.schema("validation_targets.schema.yaml")
    doc["$defs"]["target"]["properties"]["statistic"]["enum"] = list(STATISTICS)
    return doc


def load_targets(path) -> dict:
    """The targets file, checked against its schema (ValueError naming the
    file and the offending entry)."""
    import jsonschema

    from ..yamlio import YAMLInputError, load_strict

    path = Path(path)
    try:
        doc = load_strict(path)  # a duplicate key is an error, not the last one winning
    except (OSError, YAMLInputError) as exc:
        raise ValueError(f"targets file {path}: {exc}") from None
    try:
        jsonschema.validate(doc, schema())
    except jsonschema.ValidationError as exc:
        where = "/".join(str(p) for p in exc.absolute_path)
        raise ValueError(f"targets file {path}: {where or 'top level'}: {exc.message}") from None
    ids = [t["id"] for t in doc["targets"]]
    dup = sorted({i for i in ids if ids.count(i) > 1})
    if dup:
        raise ValueError(f"targets file {path}: duplicate target ids {dup}")
    return doc


def check_columns(columns) -> dict:
    """{column: {role: condition}}, each a non-empty string."""
    if not isinstance(columns, dict) or not columns:
        raise ValueError("--columns must be a JSON object {column: {role: condition}}")
    for col, roles in columns.items():
        if not isinstance(roles, dict) or not roles or not all(
                isinstance(k, str) and isinstance(v, str) and v for k, v in roles.items()):
            raise ValueError(f"--columns: column {col!r} must map roles to condition names, got {roles!r}")
    return columns


def target_roles(targets: dict) -> set[str]:
    """The roles the targets read: each target's `role` (default base), its
    `control_role`, the role of a nested spec (motor_unit's t1), and
    twitch_control (read when a column maps it)."""
    roles = {"base", "twitch_control"}

    def walk(node):
        if isinstance(node, dict):
            for k, v in node.items():
                if k in ("role", "control_role") and isinstance(v, str):
                    roles.add(v)
                walk(v)
        elif isinstance(node, list):
            for v in node:
                walk(v)

    walk(targets.get("targets", []))
    return roles


def check_roles(columns: dict, targets: dict) -> None:
    """Every role of --columns is one the targets read (a typo would only
    turn rows into 'not run')."""
    known = target_roles(targets)
    for col, roles in columns.items():
        unknown = sorted(r for r in roles if r not in known)
        if unknown:
            raise ValueError(f"--columns: column {col!r} maps unknown role(s) {', '.join(map(repr, unknown))}; "
                             f"the targets read {', '.join(sorted(known))}")


# ids of the attribution targets: <prefix>_f<frequency> -> (statistic, options)
_ID_PREFIX = {"vb_peak": ("vb_peak", {}), "eta_peak": ("eta_peak", {}), "vvmax_peak": ("vvmax_peak", {}),
              "zero_velocity_load": ("zero_velocity_load", {}), "clamp_force": ("clamp_force", {}),
              "hill_vmax": ("hill", {"parameter": "Vmax"}), "hill_a_over_t0": ("hill", {"parameter": "a_over_T0"}),
              "hill_b": ("hill", {"parameter": "b"})}
_ID_PLAIN = {"twitch_time_to_peak": ("twitch", {"metric": "time_to_peak"}, "ms"),
             "twitch_t50": ("twitch", {"metric": "t50"}, "ms"),
             "twitch_return": ("twitch", {"metric": "return_time"}, "ms"),
             "resting_force": ("resting_force", {}, "pN")}
_UNIT = {"vb_peak": "1", "eta_peak": "1", "vvmax_peak": "1", "zero_velocity_load": "pN", "clamp_force": "pN",
         "hill_vmax": "nm/s", "hill_a_over_t0": "1", "hill_b": "nm/s"}


def spec_from_id(target_id: str, role: str = "base") -> dict:
    """A target spec from an id such as `vb_peak_f40` or `twitch_t50` (the
    attribution study's targets, computed by the same statistics)."""
    if target_id in _ID_PLAIN:
        stat, opts, unit = _ID_PLAIN[target_id]
        return dict(id=target_id, statistic=stat, role=role, unit=unit, **opts)
    prefix, sep, f = target_id.rpartition("_f")
    if sep and prefix in _ID_PREFIX:
        try:
            freq = float(f)
        except ValueError:
            freq = math.nan
        if math.isfinite(freq) and freq > 0:
            stat, opts = _ID_PREFIX[prefix]
            return dict(id=target_id, statistic=stat, role=role, unit=_UNIT[prefix], frequency=freq, **opts)
    raise ValueError(f"unknown target id {target_id!r}")


def band_limits(band: dict | None):
    if not band:
        return None
    if "center" in band:
        c = float(band["center"])
        h = abs(c) * float(band["rel"]) if "rel" in band else float(band["abs"])
        return c - h, c + h
    return float(band.get("lo", -math.inf)), float(band.get("hi", math.inf))


def band_text(band: dict | None, check: str | None = None) -> str:
    if band and band.get("text"):
        return band["text"]
    if band and "center" in band:
        return f"{band['center']:g} ± {band['rel']:.0%}" if "rel" in band else f"{band['center']:g} ± {band['abs']:g}"
    if band:
        lo, hi = band_limits(band)
        return f"≥ {lo:g}" if math.isinf(hi) else (f"≤ {hi:g}" if math.isinf(lo) else f"{lo:g}–{hi:g}")
    return f"check: {check}" if check else "—"
