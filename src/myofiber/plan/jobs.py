"""The checks a simulation job's command makes before it runs, made on the
plan instead: a job that would refuse its values stops the DAG.

The CLI's own pre-run checks (myofiber.checks: the frequency, replicates,
records and the size of a run; the size loads the engine on the first
check, not when the plan is built), so a job refused here is one its
command would refuse."""

from __future__ import annotations

from .. import checks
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
        checks.frequency(f, ps, allow_zero=True)
        if kind == "excitation":
            checks.records(excitation["duration_ms"], excitation["sample_ms"])
        else:
            checks.replicates(conditions.replicates(name, kind if clamp else "series"))
        checks.run_size(run, ps, frequency_hz=f, duration_ms=excitation["duration_ms"],
                        sample_ms=excitation["sample_ms"])
    except ValueError as exc:
        at = f" at {f:g} Hz" if f else ""
        fail(f"condition {name!r}, {kind}{at}: {exc}")
