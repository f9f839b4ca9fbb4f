"""Protocol files: load, check and compile a schedule of phases (docs/protocols.md).

A protocol is data: a YAML file of phases run in order, each with a
control (length, force, or the excitation ODE alone) and an optional
stimulus.  `load` reads and checks a file against the shipped schema
(`schemas/protocol.schema.yaml`) with the project's strict YAML loader;
`compile` resolves its `$name` references (the file's variables, or
parameters of the resolved set, converted to each key's unit) and turns the
phases into what the engine reads: control segments (`layout.Segment`),
spike onsets, the train's end t_off and the record times, all on the
excitation clock (ms from the start of the first phase).  Like Myokit's
pacing system, the engine then asks the schedule only for the next
breakpoint and the control value now; it never knows what a twitch is.

Time conventions (decided here, documented in docs/protocols.md):
  * stimulus times count from their phase's start;
  * a train `{frequency_hz, start_ms, stop_ms}` fires at start, start + 1/F,
    ... before stop (default: the phase end); `repeat_every_ms: P` repeats
    that burst every P ms through the phase; `continue: true` in the next
    phase extends the previous phase's train on the same spike grid;
  * the membrane potential is cut to V0 at t_off, the stop of the
    protocol's last train when no spike follows it (the paper's tetanus and
    loading trains); otherwise every AP decays by its own law (§1);
  * excitation phases (ODE only, A from the constitutively active motors)
    may only come before the first mechanical phase: they are deterministic
    and are computed once per ensemble;
  * records: every `record_ms` from each mechanical phase's start, and at
    the run's end; a record at a phase boundary shows the state after the
    new phase's step.
"""

from __future__ import annotations

import functools
import hashlib
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from .. import layout, limits, stimulus
from ..params import ParameterError
from ..yamlio import YAMLInputError, loads_strict, read_regular

__all__ = ["ProtocolError", "ProtocolSpec", "Compiled", "Phase", "load", "load_text", "compile_protocol",
           "builtin", "builtin_path", "BUILTIN_DIR", "unit_of_key", "run_size"]

UNIT_SUFFIXES = {"_pN_per_s": "pN/s", "_nm_per_s": "nm/s", "_ms": "ms", "_hz": "Hz", "_nm": "nm",
                 "_pN": "pN", "_deg": "degree"}


class ProtocolError(ValueError):
    """A protocol file that cannot be run; the message names the file, the
    phase and the key."""


def unit_of_key(key: str) -> str:
    """The unit of a protocol key or variable, from its suffix."""
    for suf, unit in UNIT_SUFFIXES.items():  # longest suffixes first
        if key.endswith(suf):
            return unit
    raise KeyError(key)


BUILTIN_DIR = "builtin"


def builtin_path(name: str):
    """The shipped definition of a built-in protocol (a Traversable)."""
    return resources.files("myofiber.protocols").joinpath(BUILTIN_DIR, f"{name}.yaml")


@dataclass(frozen=True)
class ProtocolSpec:
    """A checked protocol file: its parsed document and exact text."""

    doc: dict
    text: str
    origin: str

    @property
    def name(self) -> str:
        return self.doc["name"]

    @property
    def sha256(self) -> str:
        return hashlib.sha256(self.text.encode()).hexdigest()


@functools.lru_cache(maxsize=1)
def _validator():
    """The shipped schema's validator, built once per process (the workflow
    compiles a built-in file for every job it sizes)."""
    import jsonschema

    from ..yamlio import schema

    return jsonschema.Draft202012Validator(schema("protocol.schema.yaml"))


def _where(doc, path) -> str:
    """'phase 2 (name), control.load_pN' from a schema error's path."""
    path = list(path)
    if len(path) >= 2 and path[0] == "phases" and isinstance(path[1], int):
        k = path[1]
        ph = doc["phases"][k] if isinstance(doc.get("phases"), list) and k < len(doc["phases"]) else {}
        label = f" ({ph['name']})" if isinstance(ph, dict) and isinstance(ph.get("name"), str) else ""
        rest = ".".join(str(p) for p in path[2:])
        return f"phase {k + 1}{label}" + (f", {rest}" if rest else "")
    return ".".join(str(p) for p in path) or "top level"


def schema_error(doc, origin: str) -> str | None:
    """The first error of `doc` against the protocol schema, as one line
    naming `origin`, or None."""
    import jsonschema

    validator = _validator()
    err = jsonschema.exceptions.best_match(validator.iter_errors(doc))
    if err is not None:
        # an unknown key's error is clearer than the oneOf/if-then noise around it
        errs = sorted(validator.iter_errors(doc), key=lambda e: (e.validator != "additionalProperties",
                                                                   -len(list(e.absolute_path))))
        if errs and errs[0].validator == "additionalProperties":
            err = errs[0]
        return f"protocol {origin}: {_where(doc, err.absolute_path)}: {err.message}"
    return None


def load_text(text: str, origin: str, schema: bool = True) -> ProtocolSpec:
    """Parse and check a protocol's text (ProtocolError naming `origin`).
    schema=False leaves out the check against the schema (the shipped
    files, which the test suite checks: jsonschema's import alone is about
    0.04 s of a job), not the checks below it."""
    try:
        doc = loads_strict(text, origin)
    except YAMLInputError as exc:
        raise ProtocolError(f"protocol {exc}") from None
    if not isinstance(doc, dict):
        raise ProtocolError(f"protocol {origin}: expected a mapping at the top level, got {type(doc).__name__}")
    err = schema_error(doc, origin) if schema else None
    if err is not None:
        raise ProtocolError(err)
    names = [p.get("name") for p in doc["phases"] if p.get("name")]
    dup = sorted({n for n in names if names.count(n) > 1})
    if dup:
        raise ProtocolError(f"protocol {origin}: phase name(s) {dup} used twice")
    origin_phase = doc.get("time_origin")
    if origin_phase is not None and origin_phase not in names:
        raise ProtocolError(f"protocol {origin}: time_origin names phase {origin_phase!r}, which is not a "
                            f"phase name; names: {names}")
    return ProtocolSpec(doc, text, origin)


def load(source) -> ProtocolSpec:
    """A protocol from a file path, or a built-in's name (registry)."""
    p = Path(source)
    if p.suffix in (".yaml", ".yml") or (p.exists() and not p.is_dir()):
        try:
            text = read_regular(p)  # a FIFO or a device would block here
        except (OSError, UnicodeDecodeError, ValueError) as exc:
            raise ProtocolError(f"protocol {p}: cannot read it ({exc.__class__.__name__}: {exc})") from None
        return load_text(text, str(p))
    return _builtin(str(source))


@functools.lru_cache(maxsize=None)
def _builtin(name: str) -> ProtocolSpec:
    """A shipped file, read and checked once per process (never modified;
    the test suite checks each against the schema)."""
    bp = builtin_path(name)
    if not bp.is_file():
        raise ProtocolError(f"protocol {name!r}: no such file, and not a built-in protocol")
    return load_text(bp.read_text(), f"built-in {name}", schema=False)


# ---- compiling -------------------------------------------------------------------
@dataclass(frozen=True)
class Phase:
    """A phase with every value resolved (ms, pN, nm, Hz; absolute times on
    the excitation clock)."""

    index: int
    name: str
    mode: str
    t_start_ms: float
    t_end_ms: float
    control: dict
    record_ms: float


@dataclass(frozen=True)
class Compiled:
    """A protocol ready to run: the excitation-only prefix [0, t0_ms), the
    control segments from t0_ms, records, spikes and t_off."""

    spec: ProtocolSpec
    variables: dict
    phases: tuple
    t0_ms: float
    segments: tuple
    record_ms: np.ndarray = field(repr=False)  # absolute record times
    record_s: np.ndarray = field(repr=False)   # record times in s from t0_ms
    spikes_ms: np.ndarray = field(repr=False)
    t_off_ms: float
    origin_ms: float

    @property
    def name(self) -> str:
        return self.spec.name

    @property
    def seed_label(self) -> str:
        return self.spec.doc.get("seed_label", self.spec.name)

    @property
    def duration_ms(self) -> float:
        return self.phases[-1].t_end_ms

    @property
    def time_ms(self) -> np.ndarray:
        """Record times in ms from the time origin (the output's time axis)."""
        return self.record_s * 1e3 - (self.origin_ms - self.t0_ms)

    def phase(self, name: str) -> Phase:
        for ph in self.phases:
            if ph.name == name:
                return ph
        raise KeyError(name)


def _is_angle(u) -> bool:
    # UDUNITS treats an angle as dimensionless; its definition is in radians
    return "rad" in u.definition.split()


@functools.lru_cache(maxsize=None)
def _factor(src_unit: str, unit: str) -> float:
    """The factor from src_unit to unit: one multiplication, as the former
    code's `* 1e3`.  Only a linear conversion between units of one dimension
    is one: cf-units also converts reciprocals (ms -> Hz), offsets
    (degC -> K) and a pure number to an angle, and each is refused with a
    ValueError saying why."""
    import cf_units

    a, b = cf_units.Unit(src_unit), cf_units.Unit(unit)
    if not (a.is_convertible(b) and (a / b).is_dimensionless()):
        raise ValueError("a different dimension")
    if _is_angle(a) != _is_angle(b):
        raise ValueError("an angle needs an angle unit" if _is_angle(b) else "an angle is not a number")
    if a.convert(0.0, b) != 0.0:
        raise ValueError("not a linear conversion (an offset)")
    return a.convert(1.0, b)


class _Resolver:
    """$name -> value in a key's unit: the file's variables, then parameters."""

    def __init__(self, spec, ps, variables):
        self.spec, self.ps = spec, ps
        self.vars = dict(spec.doc.get("variables", {}))
        for k, v in variables.items():
            if k not in self.vars:
                known = ", ".join(sorted(self.vars)) or "none"
                raise ProtocolError(f"protocol {spec.origin}: --var {k}: no such variable (variables: {known})")
            if not (isinstance(v, (int, float)) and math.isfinite(v)):
                raise ProtocolError(f"protocol {spec.origin}: --var {k}: must be a finite number, got {v!r}")
            self.vars[k] = float(v)

    def __call__(self, value, key, where):
        if isinstance(value, bool):
            raise ProtocolError(f"protocol {self.spec.origin}: {where}: {key} must be a number, got {value!r}")
        unit = unit_of_key(key)
        if isinstance(value, str):
            name = value[1:]
            if name in self.vars:
                v, src_unit, src = float(self.vars[name]), unit_of_key(name), "variable"
            else:
                try:
                    v, src_unit, src = float(self.ps[name]), self.ps.unit(name), "parameter"
                except ParameterError:
                    raise ProtocolError(f"protocol {self.spec.origin}: {where}: {key}: {value} is neither a "
                                        "variable of the file nor a parameter") from None
            if src_unit != unit:
                try:
                    v = v * _factor(src_unit, unit)
                except ValueError as exc:
                    raise ProtocolError(f"protocol {self.spec.origin}: {where}: {key}: {src} {name} is in "
                                        f"{src_unit}, not convertible to {unit} ({exc})") from None
        else:
            v = float(value)
        if not math.isfinite(v):
            raise ProtocolError(f"protocol {self.spec.origin}: {where}: {key} must be finite, got {v!r}")
        return v


def _err(spec, where, msg):
    return ProtocolError(f"protocol {spec.origin}: {where}: {msg}")


def _positive(spec, where, key, v):
    if not v > 0:
        raise _err(spec, where, f"{key} must be > 0, got {v:g}")
    return v


def _frequency(spec, where, key, f, ps):
    _positive(spec, where, key, f)
    f_max = limits.max_frequency(ps["h_ap"])  # the CLI's --frequency bound
    if f > f_max:
        raise _err(spec, where, f"{key} {f:g} Hz is above {f_max:g} Hz: a period must span at least "
                                f"{limits.STEPS_PER_PERIOD} fine excitation steps (h_ap = {ps['h_ap']:g} ms)")
    return f


def _trains(spec, ps, res, phases_doc, starts, ends, labels):
    """Spike onsets and t_off from the phases' stimuli (module docstring)."""
    runs = []  # [anchor, stop, frequency, repeat or None, phase end]: trains in time order
    singles = []
    prev_train = None
    for k, ph in enumerate(phases_doc):
        st = ph.get("stimulus")
        where = labels[k] + ", stimulus"
        ts, te = starts[k], ends[k]
        dur = te - ts
        if st is None:
            prev_train = None
            continue
        if "continue" in st:
            if prev_train is None or runs[prev_train][3] is not None or runs[prev_train][1] != starts[k]:
                raise _err(spec, where, "continue: the previous phase has no train running to its end "
                                        "(a non-repeating train without an earlier stop_ms)")
            runs[prev_train][1] = te
            continue
        prev_train = None
        if "spikes_ms" in st:
            vals = [res(v, "spikes_ms", where) for v in st["spikes_ms"]]
            for i, v in enumerate(vals):
                if not 0 <= v < dur:
                    raise _err(spec, where, f"spikes_ms[{i}] = {v:g} ms is outside the phase [0, {dur:g})")
                if i and not v > vals[i - 1]:
                    raise _err(spec, where, f"spikes_ms must be strictly increasing: {vals[i - 1]:g} then {v:g}")
            singles.extend(ts + v for v in vals)
            continue
        tr = st["train"]
        w = where + ".train"
        f = _frequency(spec, w, "frequency_hz", res(tr["frequency_hz"], "frequency_hz", w), ps)
        a = res(tr.get("start_ms", 0.0), "start_ms", w)
        b = res(tr["stop_ms"], "stop_ms", w) if "stop_ms" in tr else dur
        if not 0 <= a < dur:
            raise _err(spec, w, f"start_ms = {a:g} is outside the phase [0, {dur:g})")
        if not a < b <= dur:
            raise _err(spec, w, f"stop_ms = {b:g} must be after start_ms ({a:g}) and within the phase ({dur:g})")
        rep = None
        if "repeat_every_ms" in tr:
            rep = res(tr["repeat_every_ms"], "repeat_every_ms", w)
            if not rep >= b - a:
                raise _err(spec, w, f"repeat_every_ms = {rep:g} is shorter than the burst ({b - a:g} ms)")
        runs.append([ts + a, te if b == dur else ts + b, f, rep, te])
        prev_train = len(runs) - 1 if (rep is None and b == dur) else None
    parts = [np.asarray(singles, float)]
    last_train_stop = -math.inf
    for anchor, stop, f, rep, te in runs:
        if rep is None:
            parts.append(stimulus.spike_train(f, anchor, stop))
            last_train_stop = max(last_train_stop, stop)
        else:
            m = 0
            while anchor + m * rep < te:
                s0 = anchor + m * rep
                s1 = min(stop + m * rep, te)
                parts.append(stimulus.spike_train(f, s0, s1))
                last_train_stop = max(last_train_stop, s1)
                m += 1
    spikes = np.sort(np.concatenate(parts)) if parts else np.empty(0)
    if spikes.size > 1 and not np.all(np.diff(spikes) > 0):
        i = int(np.argmin(np.diff(spikes) > 0))
        raise ProtocolError(f"protocol {spec.origin}: two spikes at {spikes[i]:g} ms (stimuli overlap)")
    t_off = math.inf
    if runs and not (spikes.size and spikes[-1] >= last_train_stop):
        t_off = last_train_stop
    return spikes, t_off


def _records(spec, mech, t0, record_dt_s):
    """Absolute record times and their offsets (s) from t0: one uniform grid
    (t0 + k r, the engine's historical arithmetic; offsets k record_dt when
    r is record_dt) when every mechanical phase has the same step r and the
    boundaries lie on it; else each phase's own grid, plus the run's end."""
    steps = {ph.record_ms for ph in mech}
    end = mech[-1].t_end_ms
    if len(steps) == 1:
        r = steps.pop()
        n = int(round((end - t0) / r))
        on_grid = all(abs((ph.t_end_ms - t0) / r - round((ph.t_end_ms - t0) / r)) < 1e-9 for ph in mech)
        if on_grid and n >= 1:
            _check_records(spec, n + 1)
            k = np.arange(n + 1)
            rec = t0 + k * r
            return rec, k * (record_dt_s if r == record_dt_s * 1e3 else r * 1e-3)
    times = []
    for ph in mech:
        n = int(math.ceil((ph.t_end_ms - ph.t_start_ms) / ph.record_ms - 1e-9))
        _check_records(spec, len(times) + n + 1)
        tt = ph.t_start_ms + np.arange(n) * ph.record_ms
        times.append(tt[tt < ph.t_end_ms - 1e-9])
    times.append(np.array([end]))
    rec = np.concatenate(times)
    return rec, (rec - t0) * 1e-3


def _check_records(spec, n):
    try:
        layout.check_record_memory(n)
    except ValueError as exc:
        raise ProtocolError(f"protocol {spec.origin}: {exc}") from None


def _segment(spec, ph_doc, res, where, t_end, ps):
    c = ph_doc["control"]
    w = where + ", control"
    if c["mode"] == "force":
        load = _positive(spec, w, "load_pN", res(c["load_pN"], "load_pN", w))
        ramp = 0.0  # no ramp: a force step (the engine's ramp 0)
        if "ramp_pN_per_s" in c:
            # T = min(R t, T) with R = 0 would be no load at all, not the step the engine makes of it
            ramp = res(c["ramp_pN_per_s"], "ramp_pN_per_s", w)
            if not ramp > 0:
                raise _err(spec, w, f"ramp_pN_per_s must be > 0, got {ramp:g} (omit it for a force step)")
        return layout.Segment(t_end_ms=t_end, mode="force", load_pN=load, ramp_pN_per_s=ramp), \
            {"mode": "force", "load_pN": load, "ramp_pN_per_s": ramp}
    kw = {"step_nm": res(c.get("step_nm", 0.0), "step_nm", w),
          "velocity_nm_per_s": res(c.get("velocity_nm_per_s", 0.0), "velocity_nm_per_s", w)}
    if "sine" in c:
        s = c["sine"]
        ws = w + ".sine"
        kw["sine_amplitude_nm"] = res(s["amplitude_nm"], "amplitude_nm", ws)
        f = _positive(spec, ws, "frequency_hz", res(s["frequency_hz"], "frequency_hz", ws))
        f_max = limits.max_sine_frequency(ps["h_max"])
        if f > f_max:
            raise _err(spec, ws, f"frequency_hz {f:g} Hz is above {f_max:g} Hz: a period must span at least "
                                 f"{limits.SINE_STEPS_PER_PERIOD} excitation grid steps (h_max = {ps['h_max']:g} ms)")
        kw["sine_frequency_hz"] = f
        kw["sine_phase_deg"] = res(s.get("phase_deg", 0.0), "phase_deg", ws)
    speed = abs(kw["velocity_nm_per_s"]) + 2 * math.pi * kw.get("sine_frequency_hz", 0.0) * abs(
        kw.get("sine_amplitude_nm", 0.0))
    v_max = limits.max_speed(ps["h_max"], ps["la"])
    if speed > v_max:
        keys = " + ".join(k for k, on in (("velocity_nm_per_s", kw["velocity_nm_per_s"]),
                                          ("sine (2 pi f A)", "sine" in c)) if on)
        raise _err(spec, w, f"{keys}: the loaded end would move at {speed:.4g} nm/s, above {v_max:.4g} nm/s "
                            f"(one site spacing la = {ps['la']:g} nm per grid step h_max = {ps['h_max']:g} ms)")
    return layout.Segment(t_end_ms=t_end, mode="length", **kw), dict(mode="length", **kw)


def excursion_bounds(ps) -> tuple[float, float]:
    """The loaded end's displacements (nm) beyond which the thin filament's
    binding sites no longer face any motor (docs/model/mechanics.md): the
    sites span (N_sites - 1) la from the rest position, the motors their
    nodes' positions on the thick filament."""
    _, nodes = layout.geometry(ps)
    return float(nodes.min() * ps["lm"] - (ps["N_sites"] - 1) * ps["la"]), float(nodes.max() * ps["lm"])


def _check_excursion(spec, phases, labels, ps) -> None:
    """Every length phase keeps the loaded end inside excursion_bounds,
    measured from the position where the run of length phases it belongs
    to starts (the rest position for the first one; after force control the
    end is wherever the load left it)."""
    lo_b, hi_b = excursion_bounds(ps)
    x = 0.0
    for ph in phases:
        if ph.mode != "length":
            x = 0.0
            continue
        c = ph.control
        d = (ph.t_end_ms - ph.t_start_ms) * 1e-3
        amp, ph0 = c.get("sine_amplitude_nm", 0.0), math.radians(c.get("sine_phase_deg", 0.0))
        a = x + c["step_nm"]
        ramp = c["velocity_nm_per_s"] * d
        lo = a + min(0.0, ramp) - abs(amp) - amp * math.sin(ph0)
        hi = a + max(0.0, ramp) + abs(amp) - amp * math.sin(ph0)
        if lo < lo_b or hi > hi_b:
            used = ", ".join(f"{k} {c[k]:g}" for k in ("step_nm", "velocity_nm_per_s", "sine_amplitude_nm")
                             if c.get(k))
            raise _err(spec, labels[ph.index] + ", control",
                       f"{used}: the loaded end would reach {lo if lo < lo_b else hi:.4g} nm, outside "
                       f"[{lo_b:.4g}, {hi_b:.4g}] nm, beyond which no motor faces a binding site "
                       "(the filaments' overlap)")
        x = a + ramp + amp * (math.sin(2 * math.pi * c.get("sine_frequency_hz", 0.0) * d + ph0) - math.sin(ph0))


def compile_protocol(spec: ProtocolSpec, ps, variables: dict | None = None) -> Compiled:
    """Resolve and check every value, and build the engine's schedule."""
    res = _Resolver(spec, ps, variables or {})
    doc = spec.doc
    phases_doc = doc["phases"]
    labels = [f"phase {k + 1}" + (f" ({p['name']})" if p.get("name") else "") for k, p in enumerate(phases_doc)]
    if "record_ms" in doc:
        rec_default = _positive(spec, "record_ms", "record_ms", res(doc["record_ms"], "record_ms", "record_ms"))
    else:
        rec_default = res("$record_dt", "record_ms", "record_ms")
    starts, ends = [], []
    t = 0.0
    for k, p in enumerate(phases_doc):
        d = _positive(spec, labels[k], "duration_ms", res(p["duration_ms"], "duration_ms", labels[k]))
        starts.append(t)
        t = t + d
        ends.append(t)
    modes = [p["control"]["mode"] for p in phases_doc]
    if all(m == "excitation" for m in modes):
        raise ProtocolError(f"protocol {spec.origin}: phases: no mechanical phase (length or force); "
                            "for the excitation alone use `myofiber excitation`")
    first_mech = next(k for k, m in enumerate(modes) if m != "excitation")
    for k in range(first_mech, len(modes)):
        if modes[k] == "excitation":
            raise _err(spec, labels[k], "control.mode excitation must come before the first mechanical phase")
    phases, segments = [], []
    for k, p in enumerate(phases_doc):
        rec = rec_default
        if "record_ms" in p:
            rec = _positive(spec, labels[k], "record_ms", res(p["record_ms"], "record_ms", labels[k]))
        ctl = {"mode": "excitation"}
        if modes[k] != "excitation":
            seg, ctl = _segment(spec, p, res, labels[k], ends[k], ps)
            segments.append(seg)
        phases.append(Phase(k, p.get("name", f"phase{k + 1}"), modes[k], starts[k], ends[k], ctl, rec))
    _check_excursion(spec, phases, labels, ps)
    spikes, t_off = _trains(spec, ps, res, phases_doc, starts, ends, labels)
    t0 = starts[first_mech]
    record_ms, record_s = _records(spec, phases[first_mech:], t0, float(ps["record_dt"]))
    origin = starts[0]
    if doc.get("time_origin"):
        origin = next(ph.t_start_ms for ph in phases if ph.name == doc["time_origin"])
    c = Compiled(spec, dict(res.vars), tuple(phases), t0, tuple(segments), record_ms, record_s, spikes,
                 t_off, origin)
    _check_steps(c, ps)
    return c


def builtin(name: str, ps, **variables) -> Compiled:
    """A built-in protocol compiled for `ps` with the given variables."""
    return compile_protocol(load(name), ps, variables)


def run_size(c: Compiled, ps) -> tuple[float, float]:
    """(excitation steps, records) of one replicate, estimated before it runs
    (limits.estimate_steps_of; the bounds are limits.check_run_size)."""
    return limits.estimate_steps_of(ps, c.duration_ms, c.spikes_ms, c.t_off_ms), float(c.record_ms.size)


def _check_steps(c: Compiled, ps) -> None:
    try:
        limits.check_run_size(*run_size(c, ps))
    except ValueError as exc:
        raise ProtocolError(f"protocol {c.spec.origin}: {exc}") from None


# ---- running one replicate -----------------------------------------------------
def prefix_state(c: Compiled, ps) -> np.ndarray:
    """The excitation state at t0_ms: rest (excitation.rest_state), then the
    excitation-only phases (deterministic: once per ensemble).  Read-only."""
    from .. import excitation as ex  # here: compiling a protocol loads no compiled code

    rec = ps.to_record()
    y = ex.rest_state(ps, rec)
    if c.t0_ms > 0:
        ex.advance(y, 0.0, c.t0_ms, rec, c.spikes_ms, c.t_off_ms, ex.make_workspace(rec))
    y.setflags(write=False)
    return y


def has_force_control(c: Compiled) -> bool:
    return any(s.mode == "force" for s in c.segments)


def run_replicate(c: Compiled, ps, seed, y0=None, **kw):
    """One replicate of the mechanical part from the excitation state y0 at
    t0_ms (default: prefix_state).  The early-slip retry of §7 applies to
    protocols with force control, where the set asks for it.  Returns
    (PhaseResult, retries)."""
    from .. import engine

    y = prefix_state(c, ps) if y0 is None else y0
    if has_force_control(c):
        return engine.run_segments_retry(ps, y, c.t0_ms, c.segments, c.record_ms, c.spikes_ms, c.t_off_ms,
                                         seed, record_t_s=c.record_s, **kw)
    res = engine.run_segments(ps, y, c.t0_ms, c.segments, c.record_ms, c.spikes_ms, c.t_off_ms, seed,
                              record_t_s=c.record_s, **kw)
    return res, 0
