"""The checks a simulation job's command makes before it runs, made on the
plan instead: a job that would refuse its values stops the DAG.

The same functions as the CLI's pre-run checks (myofiber.limits for the
frequency, replicates and records; protocols.run_size for the size of a
run; it loads the engine on the first check, not when the plan is built)."""

from __future__ import annotations

from .. import limits, protocols
from .names import fail

CLAMPS = ("excitation", "isotonic", "isometric")  # the other kinds are series protocols


def check_job(conditions, excitation, kind, name, frequency_hz=0.0):
    """Raise PlanError naming the condition, the kind and the frequency if
    the job `kind` (excitation, isotonic, isometric or a series protocol) of
    condition `name` would refuse its values.  `excitation`: the config's
    excitation section (duration_ms, sample_ms)."""
    ps = conditions.resolved(name)
    f = float(frequency_hz)
    clamp = kind in CLAMPS
    run = kind if clamp else kind.removesuffix("_control")
    try:
        if f > 0:
            limits.check_frequency(f, ps["h_ap"])
        if kind == "excitation":
            limits.check_records(excitation["duration_ms"], excitation["sample_ms"])
        else:
            limits.check_replicates(conditions.replicates(name, kind if clamp else "series"))
        limits.check_run_size(*protocols.run_size(run, ps, frequency_hz=f, duration_ms=excitation["duration_ms"],
                                                  sample_ms=excitation["sample_ms"]))
    except ValueError as exc:
        at = f" at {f:g} Hz" if f else ""
        fail(f"condition {name!r}, {kind}{at}: {exc}")
