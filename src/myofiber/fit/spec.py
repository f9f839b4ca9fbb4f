"""The fit spec (docs/fitting.md): a YAML file read with the strict loader,
checked against `schemas/fit_spec.schema.json` and then against the model
(parameters, overlays, targets).  Every error is a `SpecError` of one line
naming the file and the key."""

from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

from .. import validation as val
from ..params import ParameterError, load_spec, overlay_info, resolve

# the roles a validation target reads, as overlays on the point (the figure
# sets' conditions: the 20 mM Pi variant, with calcium precipitation)
DEFAULT_ROLES = {"base": [], "phosphate": ["pi20"], "ca_precipitation": ["pi20", "ca_precipitation"]}
# the force-velocity grid (units of T0_ref) and frequencies when the spec gives none:
# the pipeline's defaults (config/config.yaml); a target's own TB is added to the grid
DEFAULT_LOADS_TB = (0.08, 0.12, 0.16, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.1)
DEFAULT_FREQUENCIES = (20.0, 40.0, 100.0)
DEFAULT_REEVALUATE = {"candidates": 3, "factor": 4}
# the budget's replicate kinds and the protocols they size
REPLICATE_KINDS = {"isotonic": "isotonic", "isometric": "isometric", "twitch": "series",
                   "twitch_control": "series", "tetanus": "series", "excitation": None,
                   "data_isotonic": "isotonic", "data_protocol": "series"}
# the run of a data target (evaluate.simulate): its table's loads, or its protocol
DATA_KIND = {"force_velocity": "data_isotonic", "force_trace": "data_protocol"}
# deterministic targets of the excitation ODE alone (no validation band):
# excitation_r_active_f<F>, the mean R_active over the last 100 ms of a
# 500 ms train at F Hz (Fig. 2c's saturation)
EXCITATION_PREFIX = "excitation_r_active_f"
EXCITATION_MS, EXCITATION_WINDOW_MS, EXCITATION_SAMPLE_MS = 500.0, 100.0, 0.5


class SpecError(ValueError):
    """A bad fit spec: one line naming the file and the key."""


def schema() -> dict:
    return json.loads(resources.files("myofiber").joinpath("schemas", "fit_spec.schema.json").read_text())


@dataclass
class Parameter:
    name: str                  # the parameter, or the overlay's name
    kind: str                  # "scale" | "range" | "overlay"
    lo: float = 0.0
    hi: float = 1.0
    base: float = math.nan     # the set's value (scale, range)
    unit: str = ""
    sets: tuple = ()           # an overlay: the parameters it sets

    @property
    def key(self) -> str:
        """The optuna parameter name."""
        return f"overlay:{self.name}" if self.kind == "overlay" else self.name


@dataclass
class Target:
    id: str
    spec: dict                 # the validation target (statistic, role, band ...)
    value: float | None = None
    sd: float | None = None
    weight: float = 1.0
    group: str = ""
    data: object = None        # a user's data (fit.data.DataTarget)

    @property
    def rule(self) -> str:
        if self.data is not None:
            return "wls"
        return "z" if self.value is not None else "band"


@dataclass
class FitSpec:
    path: Path
    text: str
    doc: dict
    name: str
    set: str
    overlays: list
    parameters: list
    targets: list
    trials: int
    replicates: dict
    reevaluate: dict
    seed: int
    sampler: str
    frequencies: list
    loads_TB: list
    roles: dict
    targets_file: str
    simulations: list = field(default_factory=list)  # (role, kind, frequency or None)

    def hash(self) -> str:
        """sha256 of the spec's content (not its comments or layout), the seed
        in use and the content of its data files."""
        data = {t.id: t.data.sha256 for t in self.targets if t.data is not None}
        blob = json.dumps({"doc": self.doc, "seed": self.seed, **({"data": data} if data else {})},
                          sort_keys=True, default=str)
        return hashlib.sha256(blob.encode()).hexdigest()

    def replicates_for(self, kind: str, factor: int = 1) -> int:
        return int(self.replicates[REPLICATE_KINDS[kind]]) * factor


def _where(path) -> str:
    out = ""
    for p in path:
        out += f"[{p}]" if isinstance(p, int) else (f".{p}" if out else str(p))
    return out or "top level"


def _nonfinite(node, path=()):
    if isinstance(node, float) and not math.isfinite(node):
        return path
    if isinstance(node, dict):
        items = node.items()
    elif isinstance(node, list):
        items = enumerate(node)
    else:
        return None
    for k, v in items:
        bad = _nonfinite(v, path + (k,))
        if bad is not None:
            return bad
    return None


def default_targets_file() -> Path:
    """config/validation_targets.yaml of the working directory, else of the
    repository this package lives in."""
    here = Path("config/validation_targets.yaml")
    if here.is_file():
        return here
    return Path(__file__).resolve().parents[3] / "config" / "validation_targets.yaml"


def _target_spec(tid: str, by_id: dict) -> dict | None:
    if tid in by_id:
        return by_id[tid]
    if tid.startswith(EXCITATION_PREFIX):
        try:
            f = float(tid[len(EXCITATION_PREFIX):])
        except ValueError:
            return None
        if math.isfinite(f) and f > 0:
            return {"id": tid, "statistic": "excitation", "frequency": f, "role": "base", "unit": "1",
                    "label": f"mean R_active over the last {EXCITATION_WINDOW_MS:g} ms, {f:g} Hz"}
        return None
    try:
        return val.spec_from_id(tid)
    except ValueError:
        return None


def target_simulations(t: dict, frequencies, data=None) -> list:
    """The ensembles a target needs (morris.simulations: the same
    derivation as the Morris points'), the excitation targets' own run; a
    data target: its normalisers' and its own run (DATA_KIND, keyed by its id)."""
    from ..morris import simulations

    if data is not None:
        from .data import simulations as data_simulations

        return data_simulations(data) + [(t.get("role", "base"), DATA_KIND[data.kind], t["id"])]
    if t["statistic"] == "excitation":
        return [(t.get("role", "base"), "excitation", float(t["frequency"]))]
    return simulations(t, frequencies)


def load(path, seed: int | None = None) -> FitSpec:
    """Read and check a fit spec; `seed` overrides its seed."""
    import jsonschema

    from ..yamlio import YAMLInputError, loads_strict

    path = Path(path)
    try:
        text = path.read_text()
    except (OSError, UnicodeDecodeError) as exc:
        raise SpecError(f"fit spec {path}: cannot read it ({getattr(exc, 'strerror', None) or exc})") from None
    try:
        doc = loads_strict(text, str(path))
    except YAMLInputError as exc:
        raise SpecError(str(exc)) from None

    def fail(where, msg):
        raise SpecError(f"fit spec {path}: {where}: {msg}")

    if not isinstance(doc, dict):
        fail("top level", "must be a mapping")
    bad = _nonfinite(doc)
    if bad is not None:
        fail(_where(bad), "not a finite number")
    try:
        jsonschema.validate(doc, schema())
    except jsonschema.ValidationError as exc:
        fail(_where(exc.absolute_path), exc.message)

    try:
        base = resolve(doc["set"], doc.get("overlays", []))
    except ParameterError as exc:
        fail("set/overlays", exc)
    specs = load_spec()
    fixed = {}  # parameter -> the fixed overlay that sets it
    for ov in doc.get("overlays", []):
        for p in overlay_info(ov)["resolved"]:
            fixed.setdefault(p, ov)

    params, names = [], []
    for i, e in enumerate(doc["parameters"]):
        where = f"parameters[{i}]"
        kinds = [k for k in ("scale", "range") if k in e]
        if ("param" in e) == ("overlay" in e):
            fail(where, "needs exactly one of 'param' (with 'scale' or 'range') or 'overlay'")
        if "overlay" in e:
            if kinds:
                fail(f"{where}.{kinds[0]}", "an overlay is switched off / on: it takes no range")
            try:
                info = overlay_info(e["overlay"])
            except ParameterError as exc:
                fail(f"{where}.overlay", exc)
            params.append(Parameter(e["overlay"], "overlay", 0, 1, sets=tuple(info["resolved"])))
        else:
            p = e["param"]
            if p not in specs:
                fail(f"{where}.param", f"unknown parameter {p!r}")
            if specs[p].kind != "float":
                fail(f"{where}.param", f"{p!r} is not a real-valued parameter")
            if len(kinds) != 1:
                fail(where, f"parameter {p!r} needs exactly one of 'scale' or 'range'")
            lo, hi = (float(x) for x in e[kinds[0]])
            if lo > hi:
                fail(f"{where}.{kinds[0]}", f"inverted range [{lo:g}, {hi:g}]")
            if lo == hi:
                fail(f"{where}.{kinds[0]}", f"empty range [{lo:g}, {hi:g}]")
            if kinds[0] == "scale" and lo <= 0:
                fail(f"{where}.scale", f"a scale must be > 0, got [{lo:g}, {hi:g}]")
            if p in fixed:
                fail(f"{where}.param", f"{p!r} is also set by the overlay {fixed[p]!r} of 'overlays'")
            for x in (lo, hi):  # the corners must be valid parameter values
                try:
                    base.with_overrides(f"{p}*={x:.12g}" if kinds[0] == "scale" else f"{p}={x:.12g}")
                except ParameterError as exc:
                    fail(f"{where}.{kinds[0]}", exc)
            params.append(Parameter(p, kinds[0], lo, hi, float(base[p]), specs[p].unit))
        names.append(params[-1].key)
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        fail("parameters", f"{', '.join(dup)} listed twice")
    for p in params:
        if p.kind == "overlay":
            clash = sorted(set(p.sets) & set(fixed))
            if clash:
                fail("parameters", f"the overlay {p.name!r} sets {', '.join(clash)}, which 'overlays' also set")

    tfile = Path(doc.get("targets_file") or default_targets_file())
    if not tfile.is_absolute() and doc.get("targets_file") and not tfile.is_file():
        tfile = path.parent / tfile
    try:
        tdoc = val.load_targets(tfile)
    except ValueError as exc:
        fail("targets_file", exc)
    by_id = {t["id"]: t for t in tdoc["targets"]}
    roles = {**DEFAULT_ROLES, **doc.get("roles", {})}
    for r, ovs in doc.get("roles", {}).items():
        for ov in ovs:
            try:
                overlay_info(ov)
            except ParameterError as exc:
                fail(f"roles.{r}", exc)
    freqs = sorted({float(f) for f in doc.get("frequencies", DEFAULT_FREQUENCIES)})
    targets, tids = [], []
    for i, e in enumerate(doc["targets"]):
        where = f"targets[{i}]"
        if "data" in e:
            from . import data

            try:
                dt = data.load_target(e, path, where, base)
            except data.DataError as exc:
                # a key of the spec, or the data file's line and column
                if str(exc).startswith(where):
                    raise SpecError(f"fit spec {path}: {exc}") from None
                fail(f"{where}.file", exc)
            tids.append(e["id"])
            targets.append(Target(e["id"], {"id": e["id"], "statistic": dt.kind, "role": "base", "unit": "1",
                                            "label": dt.label()}, weight=float(e.get("weight", 1.0)),
                                  group=e.get("group", ""), data=dt))
            continue
        t = _target_spec(e["id"], by_id)
        if t is None:
            fail(f"{where}.id", f"unknown target {e['id']!r} (not in {tfile}, nor an id such as clamp_force_f40)")
        if "value" not in e and val.band_limits(t.get("band")) is None:
            fail(f"{where}", f"target {e['id']!r} has no band in {tfile}: give it a 'value' and an 'sd'")
        role = t.get("role", "base")
        if role not in roles or t.get("t1", {}).get("role", role) not in roles:
            fail(f"{where}.id", f"target {e['id']!r} reads the role {role!r}, which 'roles' does not map")
        tids.append(e["id"])
        targets.append(Target(e["id"], t, e.get("value"), e.get("sd"), float(e.get("weight", 1.0)),
                              e.get("group", "")))
    dup = sorted({n for n in tids if tids.count(n) > 1})
    if dup:
        fail("targets", f"{', '.join(dup)} listed twice")

    sims = []
    for t in targets:
        for s in target_simulations(t.spec, freqs, t.data):
            if s not in sims:
                sims.append(s)
    reps = doc["budget"]["replicates"]
    for i, t in enumerate(targets):
        for _, kind, _ in target_simulations(t.spec, freqs, t.data):
            need = REPLICATE_KINDS[kind]
            if need is not None and need not in reps:
                fail("budget.replicates", f"target {t.id!r} runs {kind} ensembles: give budget.replicates.{need}")
    loads = sorted({float(x) for x in doc.get("loads_TB", DEFAULT_LOADS_TB)}
                   | {float(t.spec["tb"]) for t in targets if "tb" in t.spec})
    return FitSpec(path=path, text=text, doc=doc, name=doc["name"], set=doc["set"],
                   overlays=list(doc.get("overlays", [])), parameters=params, targets=targets,
                   trials=int(doc["budget"]["trials"]), replicates=dict(reps),
                   reevaluate={**DEFAULT_REEVALUATE, **doc["budget"].get("reevaluate", {})},
                   seed=int(doc["seed"] if seed is None else seed), sampler=doc.get("sampler", "tpe"),
                   frequencies=freqs, loads_TB=loads, roles=roles, targets_file=str(tfile), simulations=sims)
