"""Parameter sets: YAML base + named overlays + one-off overrides -> one
immutable, hashed record (docs/model/: "every number is a parameter in config/").

Resolution order:
  1. the base set `config/params/paper.yaml`;
  2. the overlays, in order (`config/params/overlays/NAME.yaml`, key `set:`);
  3. overrides `name=value` (optionally `name=value[unit]`, the unit must be
     the declared one);
  4. derived parameters (`value: null` with a `derived:` expression) are
     computed from the others;
  5. scalings `name*=factor` multiply the value (a derived parameter is scaled
     after it is derived, any other before, so `q*=2` also moves `q_bind`).

The result carries a canonical JSON form and its SHA-256 hash; two recipes
that give the same values give the same hash.  `to_record()` gives the flat
numpy record the Numba kernels read.
"""

from __future__ import annotations

import ast
import copy
import functools
import hashlib
import json
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path
from types import MappingProxyType
from typing import Iterable, Mapping

import numpy as np

from .yamlio import YAMLInputError, load_strict


@functools.lru_cache(maxsize=128)
def _parsed(path: str, mtime_ns: int, size: int):
    return load_strict(path)


def _read_yaml(path: Path):
    """A parameter or overlay file, parsed once per process and version of
    the file (keyed by its modification time and size): the workflow
    resolves every condition, and each job parses the workflow again, so
    the pure-Python YAML parser was most of a job's start-up."""
    try:
        st = path.stat()
    except OSError:
        return load_strict(path)  # its own error naming the file
    return copy.deepcopy(_parsed(str(path.resolve()), st.st_mtime_ns, st.st_size))

__all__ = [
    "ParameterError",
    "ParamSet",
    "config_dir",
    "load_spec",
    "available_overlays",
    "overlay_info",
    "resolve",
    "parse_override",
]

# Every constraint but `positive_or_inf` also demands a finite value: inf is
# allowed only where a parameter declares that it means something (a rigid
# anchor, a constant rate, a window of the whole period).
CONSTRAINTS = ("any", "positive", "positive_or_inf", "nonnegative", "fraction")
GROUPS = (
    "excitation",
    "excitation_numerics",
    "mechanics",
    "motors",
    "simulation",
    "protocol",
    "observables",
)


class ParameterError(ValueError):
    """Bad parameter input; the message names the culprit."""


def config_dir() -> Path:
    """The default configuration: the package data `myofiber/data` (holding
    `params/`), read with importlib.resources so that an installed package
    finds it.  In the repository `src/myofiber/data/params` is a symlink to
    `config/params`, the copy the workflow and the docs name; a wheel ships
    the files themselves.  The CLI's `--config-dir` points elsewhere by
    passing `base_dir` to `resolve`."""
    # a plain directory for every install pip makes (not a zip import)
    return Path(str(resources.files("myofiber").joinpath("data")))


def _params_dir(base_dir: Path | None) -> Path:
    return Path(base_dir) if base_dir is not None else config_dir() / "params"


def _kind(value) -> str:
    if isinstance(value, bool):
        return "bool"
    if isinstance(value, int):
        return "int"
    if isinstance(value, float) or value is None:
        return "float"
    raise TypeError(type(value).__name__)


@dataclass(frozen=True)
class Spec:
    """Declaration of one parameter (from the base YAML)."""

    name: str
    default: float | int | bool | None
    unit: str
    group: str
    constraint: str
    source: str
    kind: str  # float | int | bool
    derived: str | None = None


def load_spec(base_dir: Path | None = None) -> dict[str, Spec]:
    """Read and check the base parameter file."""
    path = _params_dir(base_dir) / "paper.yaml"
    if not path.is_file():
        raise ParameterError(f"base parameter file not found: {path}")
    try:
        doc = _read_yaml(path)
    except YAMLInputError as exc:
        raise ParameterError(str(exc)) from None
    if not isinstance(doc, dict) or not isinstance(doc.get("parameters"), dict):
        raise ParameterError(f"{path}: expected a mapping with a 'parameters' mapping")
    specs: dict[str, Spec] = {}
    for name, entry in doc["parameters"].items():
        if not isinstance(entry, dict) or "value" not in entry:
            raise ParameterError(f"{path}: parameter {name!r} needs a mapping with 'value'")
        for key in ("unit", "group", "constraint", "source"):
            if key not in entry:
                raise ParameterError(f"{path}: parameter {name!r} lacks {key!r}")
        if entry["group"] not in GROUPS:
            raise ParameterError(f"{path}: parameter {name!r} has unknown group {entry['group']!r}")
        if entry["constraint"] not in CONSTRAINTS:
            raise ParameterError(
                f"{path}: parameter {name!r} has unknown constraint {entry['constraint']!r}"
            )
        value = entry["value"]
        if value is None and not entry.get("derived"):
            raise ParameterError(f"{path}: parameter {name!r} is null but has no 'derived' rule")
        specs[name] = Spec(
            name=name,
            default=value,
            unit=str(entry["unit"]),
            group=entry["group"],
            constraint=entry["constraint"],
            source=str(entry["source"]),
            kind=_kind(value),
            derived=entry.get("derived"),
        )
    return specs


def available_overlays(base_dir: Path | None = None) -> list[str]:
    d = _params_dir(base_dir) / "overlays"
    return sorted(p.stem for p in d.glob("*.yaml"))


def overlay_is_path(name: str) -> bool:
    """An overlay given as a file path (it has a directory part or ends in
    .yaml/.yml) rather than a name of the config's overlays/."""
    return "/" in name or name.endswith((".yaml", ".yml"))


def _load_overlay(name: str, base_dir: Path | None, allow_path: bool = True) -> dict:
    """One overlay file: `set:` (a mapping, may be empty or absent when there
    are includes), `include:` (a list of overlay names), `description:`."""
    if allow_path and isinstance(name, str) and overlay_is_path(name):
        # a file of one's own (e.g. a fit's best.yaml), given on the command line or
        # to resolve(); an `include:` names overlays of the config (no path)
        path = Path(name)
        if not path.is_file():
            raise ParameterError(f"overlay file {name!r} not found")
    elif not isinstance(name, str) or not name.isidentifier():
        raise ParameterError(f"overlay name {name!r} is not a plain name (nor a path ending in .yaml)")
    else:
        path = _params_dir(base_dir) / "overlays" / f"{name}.yaml"
        if not path.is_file():
            raise ParameterError(
                f"unknown overlay {name!r}; available: {', '.join(available_overlays(base_dir))}"
            )
    try:
        doc = _read_yaml(path)
    except YAMLInputError as exc:
        raise ParameterError(f"overlay {name!r}: {exc}") from None
    if not isinstance(doc, dict):
        raise ParameterError(f"overlay {name!r} ({path}) needs a mapping")
    include = doc.get("include", [])
    if not isinstance(include, list) or not all(isinstance(i, str) for i in include):
        raise ParameterError(f"overlay {name!r} ({path}): 'include' must be a list of overlay names")
    if len(set(include)) != len(include):
        raise ParameterError(f"overlay {name!r} ({path}): 'include' lists an overlay twice")
    settings = doc.get("set", {} if include else None)
    if not isinstance(settings, dict):
        raise ParameterError(f"overlay {name!r} ({path}) needs a 'set' mapping (or an 'include' list)")
    return {"description": str(doc.get("description", "")), "include": include, "set": settings}


def _overlay_settings(name: str, base_dir: Path | None, specs: Mapping[str, Spec],
                      stack: tuple[str, ...] = ()) -> list[tuple[str, str, object]]:
    """(overlay, parameter, value) in the order they apply: an overlay's
    includes first (recursively, in their listed order), then its own `set`."""
    if name in stack:
        raise ParameterError(f"overlay {name!r} includes itself: {' -> '.join(stack + (name,))}")
    doc = _load_overlay(name, base_dir, allow_path=not stack)
    out: list[tuple[str, str, object]] = []
    for inc in doc["include"]:
        out += _overlay_settings(inc, base_dir, specs, stack + (name,))
    for pname, value in doc["set"].items():
        if pname not in specs:
            raise ParameterError(f"overlay {name!r}: unknown parameter {pname!r}")
        out.append((name, pname, _coerce(specs[pname], value, f"overlay {name!r}")))
    return out


def overlay_info(name: str, base_dir: Path | None = None) -> dict:
    """What an overlay is, for studies that report it (e.g. attribution):
    `description`, its own `settings`, its `includes`, and `resolved` (every
    setting it makes, includes applied; JSON-safe values)."""
    specs = load_spec(base_dir)
    doc = _load_overlay(name, base_dir)
    own: dict = {}
    resolved: dict = {}
    for origin, pname, value in _overlay_settings(name, base_dir, specs):
        resolved[pname] = _json_value(value)
        if origin == name:
            own[pname] = _json_value(value)
    return {"name": name, "description": doc["description"], "settings": own,
            "includes": list(doc["include"]), "resolved": resolved}


def _coerce(spec: Spec, value, origin: str):
    """Check a value against its declaration; returns the typed value."""
    if isinstance(value, str):
        value = _parse_scalar(value, spec, origin)
    if spec.kind == "bool":
        if not isinstance(value, bool):
            raise ParameterError(f"{origin}: parameter {spec.name!r} is a boolean, got {value!r}")
        return value
    if isinstance(value, bool):
        raise ParameterError(f"{origin}: parameter {spec.name!r} is a number, got boolean {value!r}")
    if spec.kind == "int":
        if isinstance(value, float) and value.is_integer():
            value = int(value)
        if not isinstance(value, int):
            raise ParameterError(f"{origin}: parameter {spec.name!r} is an integer, got {value!r}")
    elif not isinstance(value, (int, float)):
        raise ParameterError(f"{origin}: parameter {spec.name!r} is a number, got {value!r}")
    else:
        value = float(value)
    _check_constraint(spec, value, origin)
    return value


def _parse_scalar(text: str, spec: Spec, origin: str):
    t = text.strip()
    if spec.kind == "bool":
        low = t.lower()
        if low in ("true", "yes", "on", "1"):
            return True
        if low in ("false", "no", "off", "0"):
            return False
        raise ParameterError(f"{origin}: parameter {spec.name!r} is a boolean, got {text!r}")
    try:
        return int(t) if spec.kind == "int" and t.lstrip("+-").isdigit() else float(t)
    except (ValueError, OverflowError):
        raise ParameterError(f"{origin}: parameter {spec.name!r} needs a number, got {text!r}") from None


def _check_constraint(spec: Spec, value, origin: str) -> None:
    if spec.kind == "bool":
        return
    v = float(value)
    if math.isnan(v):
        raise ParameterError(f"{origin}: parameter {spec.name!r} is NaN")
    c = spec.constraint
    if math.isinf(v) and not (c == "positive_or_inf" and v > 0):
        raise ParameterError(f"{origin}: parameter {spec.name!r} must be finite ({spec.unit}), got {value!r}")
    if c in ("positive", "positive_or_inf") and not v > 0:
        raise ParameterError(f"{origin}: parameter {spec.name!r} must be > 0 ({spec.unit}), got {value!r}")
    if c == "nonnegative" and not v >= 0:
        raise ParameterError(f"{origin}: parameter {spec.name!r} must be >= 0 ({spec.unit}), got {value!r}")
    if c == "fraction" and not 0 <= v <= 1:
        raise ParameterError(f"{origin}: parameter {spec.name!r} must be in [0, 1], got {value!r}")


def check_values(values, origin: str, base_dir: Path | None = None) -> None:
    """Resolved values as a file records them (`ParamSet.canonical_json`,
    non-finite numbers as text) against the declarations: every name is a
    parameter, every value has its declared type and meets its constraint.
    ParameterError naming `origin` and the parameter."""
    if not isinstance(values, Mapping):
        raise ParameterError(f"{origin}: the parameter values are not a mapping, got {type(values).__name__}")
    specs = load_spec(base_dir)
    for name, value in values.items():
        if name not in specs:
            raise ParameterError(f"{origin}: {name!r} is not a parameter of this version")
        _coerce(specs[name], value, origin)


def _norm_unit(u: str) -> str:
    return u.replace(" ", "").replace("µ", "u").replace("μ", "u")


def parse_override(text: str) -> tuple[str, str, str | None]:
    """`name=value`, `name=value[unit]` or `name*=factor` -> (name, op, value)."""
    if not isinstance(text, str) or "=" not in text:
        raise ParameterError(f"override {text!r} is not of the form name=value or name*=factor")
    lhs, rhs = text.split("=", 1)
    op = "set"
    if lhs.endswith("*"):
        op, lhs = "scale", lhs[:-1]
    name = lhs.strip()
    if not name.isidentifier():
        raise ParameterError(f"override {text!r}: {name!r} is not a parameter name")
    return name, op, rhs.strip()


_ALLOWED_AST = (ast.Expression, ast.BinOp, ast.Name, ast.Constant, ast.Load,
                ast.Mult, ast.Div, ast.Add, ast.Sub, ast.UnaryOp, ast.USub)
_RELATION_AST = _ALLOWED_AST + (ast.Compare, ast.Lt, ast.LtE, ast.Gt, ast.GtE)


def load_relations(base_dir: Path | None = None) -> list[tuple[str, str]]:
    """The base file's `relations:` [(rule, why)], comparisons between
    parameters that every resolved set must satisfy."""
    path = _params_dir(base_dir) / "paper.yaml"
    try:
        doc = _read_yaml(path)
    except YAMLInputError as exc:
        raise ParameterError(str(exc)) from None
    out = []
    for entry in doc.get("relations", []) or []:
        if not isinstance(entry, dict) or not isinstance(entry.get("rule"), str):
            raise ParameterError(f"{path}: each relation needs a 'rule' string, got {entry!r}")
        tree = ast.parse(entry["rule"], mode="eval")
        if not isinstance(tree.body, ast.Compare) or any(not isinstance(n, _RELATION_AST) for n in ast.walk(tree)):
            raise ParameterError(f"{path}: relation {entry['rule']!r} is not a comparison of parameters")
        out.append((entry["rule"], str(entry.get("why", entry["rule"]))))
    return out


def _check_relations(relations, values: Mapping, origin: str) -> None:
    for rule, why in relations:
        tree = ast.parse(rule, mode="eval")
        names = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
        unknown = names - set(values)
        if unknown:
            raise ParameterError(f"relation {rule!r} names unknown parameter(s) {sorted(unknown)}")
        ok = eval(compile(tree, "<relation>", "eval"), {"__builtins__": {}}, {n: values[n] for n in names})
        if not ok:
            got = ", ".join(f"{n} = {values[n]!r}" for n in sorted(names))
            raise ParameterError(f"{origin}: {rule} fails ({got}): {why}")


def _eval_derived(expr: str, values: Mapping, owner: str):
    tree = ast.parse(expr, mode="eval")
    for node in ast.walk(tree):
        if not isinstance(node, _ALLOWED_AST):
            raise ParameterError(f"derived rule of {owner!r} uses unsupported syntax: {expr!r}")
    names = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name)}
    missing = [n for n in names if values.get(n) is None]
    if missing:
        return None
    try:
        return float(eval(compile(tree, "<derived>", "eval"), {"__builtins__": {}}, {n: values[n] for n in names}))
    except (ZeroDivisionError, OverflowError) as exc:
        raise ParameterError(f"derived parameter {owner!r} = {expr}: {exc}") from None


def _json_value(v):
    if isinstance(v, float) and not math.isfinite(v):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf")
    return v


@dataclass(frozen=True)
class ParamSet:
    """A resolved parameter set: immutable values plus how they were made."""

    values: Mapping[str, float | int | bool]
    specs: Mapping[str, Spec] = field(repr=False)
    set_name: str = "paper"
    overlays: tuple[str, ...] = ()
    overrides: tuple[str, ...] = ()
    base_dir: str | None = field(default=None, repr=False, compare=False)

    def __getitem__(self, name: str):
        try:
            return self.values[name]
        except KeyError:
            raise ParameterError(f"unknown parameter {name!r}") from None

    def __getattr__(self, name: str):
        if name.startswith("_") or name in ("values", "specs", "base_dir"):
            raise AttributeError(name)
        try:
            return self.values[name]
        except KeyError:
            raise AttributeError(name) from None

    def unit(self, name: str) -> str:
        return self.specs[name].unit

    def subset(self, groups: Iterable[str]) -> dict:
        """Values of the parameters in `groups` (JSON-safe), for job params."""
        groups = set(groups)
        unknown = groups - set(GROUPS)
        if unknown:
            raise ParameterError(f"unknown parameter group(s): {sorted(unknown)}")
        return {k: _json_value(v) for k, v in sorted(self.values.items()) if self.specs[k].group in groups}

    def canonical_json(self, groups: Iterable[str] | None = None) -> str:
        vals = self.subset(groups) if groups is not None else {k: _json_value(v) for k, v in self.values.items()}
        return json.dumps(vals, sort_keys=True, separators=(",", ":"))

    def hash(self, groups: Iterable[str] | None = None) -> str:
        return hashlib.sha256(self.canonical_json(groups).encode()).hexdigest()[:16]

    def recipe(self) -> dict:
        return {"set": self.set_name, "overlays": list(self.overlays), "overrides": list(self.overrides)}

    def to_record(self) -> np.void:
        """Flat float64 record for the Numba kernels (bools as 0/1)."""
        names = sorted(self.values)
        dtype = np.dtype([(n, np.float64) for n in names])
        arr = np.zeros(1, dtype=dtype)
        for n in names:
            arr[n] = float(self.values[n])
        return arr[0]

    def __reduce__(self):  # picklable (process pools): mapping proxies are not
        return (_rebuild, (dict(self.values), dict(self.specs), self.set_name, self.overlays, self.overrides,
                           self.base_dir))

    def with_overrides(self, *overrides: str) -> "ParamSet":
        return resolve(self.set_name, self.overlays, self.overrides + tuple(overrides), base_dir=self.base_dir)


def _rebuild(values, specs, set_name, overlays, overrides, base_dir=None) -> ParamSet:
    return ParamSet(MappingProxyType(values), MappingProxyType(specs), set_name, overlays, overrides, base_dir)


def resolve(
    set_name: str = "paper",
    overlays: Iterable[str] = (),
    overrides: Iterable[str] | Mapping[str, object] = (),
    base_dir: Path | None = None,
) -> ParamSet:
    """Resolve a parameter set.  `set_name` is `paper` or the name of an
    overlay (so `reference` is `paper` + the `reference` overlay)."""
    specs = load_spec(base_dir)
    overlays = tuple(overlays)
    if isinstance(overrides, Mapping):
        overrides = tuple(f"{k}={v}" for k, v in overrides.items())
    overrides = tuple(overrides)
    chain = (() if set_name == "paper" else (set_name,)) + overlays
    values: dict = {n: s.default for n, s in specs.items()}

    for ov in chain:
        for _, name, value in _overlay_settings(ov, base_dir, specs):
            values[name] = value

    scales: list[tuple[str, float, str]] = []
    for text in overrides:
        name, op, rhs = parse_override(text)
        if name not in specs:
            raise ParameterError(f"override {text!r}: unknown parameter {name!r}")
        spec = specs[name]
        if op == "scale":
            try:
                factor = float(rhs)
            except ValueError:
                raise ParameterError(f"override {text!r}: scale factor {rhs!r} is not a number") from None
            if not math.isfinite(factor):
                raise ParameterError(f"override {text!r}: scale factor {rhs!r} must be finite")
            if spec.kind != "float":
                raise ParameterError(f"override {text!r}: only real-valued parameters can be scaled")
            scales.append((name, factor, text))
            continue
        if rhs.endswith("]") and "[" in rhs:
            rhs, unit = rhs[:-1].split("[", 1)
            if _norm_unit(unit) != _norm_unit(spec.unit):
                raise ParameterError(
                    f"override {text!r}: parameter {name!r} is in {spec.unit}, not {unit.strip()}"
                )
        values[name] = _coerce(spec, rhs, f"override {text!r}")

    scale_after: list[tuple[str, float]] = []
    for name, factor, text in scales:
        if values[name] is None:  # derived: scale once it has been derived
            scale_after.append((name, factor))
        else:
            values[name] = values[name] * factor

    # derived parameters may depend on each other: iterate to a fixed point
    pending = [n for n, v in values.items() if v is None]
    while pending:
        progressed = False
        for name in list(pending):
            v = _eval_derived(specs[name].derived, values, name)
            if v is not None:
                values[name] = v
                pending.remove(name)
                progressed = True
        if not progressed:
            raise ParameterError(f"derived parameters cannot be resolved: {pending}")
    for name, factor in scale_after:
        values[name] = values[name] * factor

    for name, value in values.items():
        _check_constraint(specs[name], value, f"parameter set {set_name!r}")
    _check_relations(load_relations(base_dir), values, f"parameter set {set_name!r}")
    return ParamSet(
        values=MappingProxyType(dict(values)),
        specs=MappingProxyType(specs),
        set_name=set_name,
        overlays=overlays,
        overrides=overrides,
        base_dir=None if base_dir is None else str(base_dir),
    )

