"""Protocols: experiments as data (docs/protocols.md).

* `schedule` loads, checks and compiles a protocol file into the engine's
  schedule and runs one replicate of it;
* `registry` is the one list of the built-in protocols (`builtin/*.yaml`)
  and of the analyses;
* `simulate` runs any protocol file as an ensemble;
* `paper` runs the paper's protocols (isotonic, isometric, twitch, tetanus)
  through the same entry, with their own observables and file layouts;
* `work_loop` and `length_step` are the analyses of the two new experiments.

Every protocol starts from rest (`excitation.rest_state`: 2 s at V0 in
`paper`, the section-10 state in `reference`).

The functions below (`activation`, `isotonic`, `isometric`,
`prestimulated`) are the direct form of the paper's protocols that predates
the protocol files.  They are kept for the benchmarks that compare engines
across commits (benchmarks/bitcheck.py checks that they and the built-in
files give the same sample paths); the CLI and the pipeline run the files.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

# engine and excitation (Numba) are imported by the functions that run them:
# the CLI (its help), the registry and run_size's callers (the workflow's
# plan) import this package without compiling or loading any kernel


@dataclass(frozen=True)
class Activation:
    """End of the deterministic activation phase of a frequency (§8): the
    excitation state after `t_ms` of the train, ODE only, A from the Na
    motors.  Computed once per frequency, reused by every load and replicate."""

    frequency_hz: float
    t_ms: float
    y: np.ndarray
    spikes: np.ndarray  # the whole train, through the following phase
    t_off_ms: float


def require_frequency(frequency_hz: float) -> float:
    if not (np.isfinite(frequency_hz) and frequency_hz > 0):
        raise ValueError(f"this protocol needs stimulation: frequency must be > 0 Hz, got {frequency_hz!r}")
    return float(frequency_hz)


def activation(ps, frequency_hz: float, following_s: float) -> Activation:
    """Train at `frequency_hz` for `activation_duration`, ODE only; the train
    goes on for `following_s` more (the loading or clamp phase)."""
    from .. import excitation as ex

    f = require_frequency(frequency_hz)
    rec = ps.to_record()
    t_act = ps["activation_duration"] * 1e3
    t_off = t_act + following_s * 1e3
    spikes = ex.spike_train(f, 0.0, t_off)
    y = ex.rest_state(ps, rec)
    ex.advance(y, 0.0, t_act, rec, spikes, t_off, ex.make_workspace(rec))
    y.setflags(write=False)
    return Activation(f, t_act, y, spikes, t_off)


def isotonic(ps, act: Activation, load_pN: float, seed):
    """Loading phase (§8): force control, T(t) = min(load_rate t, T), for
    `loading_duration`, the train going on.  Early-slip retry where the
    parameter set asks for it (§7).  Returns (PhaseResult, n_retries)."""
    from .. import engine

    if not load_pN > 0:
        raise ValueError(f"load must be > 0 pN, got {load_pN!r}")
    return engine.run_phase_retry(ps, act.y, act.t_ms, ps["loading_duration"], act.spikes,
                                  act.t_off_ms, "force", float(load_pN), seed)


def isometric(ps, act: Activation, seed):
    """Isometric steady state (§8): after the activation phase, length
    control with the motors for `isometric_duration`."""
    from .. import engine

    return engine.run_phase(ps, act.y, act.t_ms, ps["isometric_duration"], act.spikes,
                            act.t_off_ms, "length", 0.0, seed)


@dataclass(frozen=True)
class Stimulus:
    """A train applied after the pre-stimulation phase (ms, from its onset)."""

    spikes_ms: np.ndarray
    t_off_ms: float
    after_ms: float  # how long to run after the onset


def twitch_stimulus(ps) -> Stimulus:
    return Stimulus(np.zeros(1), math.inf, ps["twitch_after"] * 1e3)


def tetanus_stimulus(ps) -> Stimulus:
    from .. import excitation as ex

    dur = ps["tetanus_duration"] * 1e3
    return Stimulus(ex.spike_train(ps["tetanus_frequency"], 0.0, dur), dur,
                    dur + ps["tetanus_after"] * 1e3)


def prestimulated(ps, stim: Stimulus, seed):
    """Pre-stimulation phase (length control, V = V0, motors started as in
    §6, for t_pre) followed by the stimulus: two hold segments of one run
    (the spikes are absolute times on its clock).
    Returns (PhaseResult, time_ms from the stimulus onset)."""
    from .. import engine
    from .. import excitation as ex

    rec = ps.to_record()
    t_pre = ps["t_pre"] * 1e3
    y = ex.rest_state(ps, rec)
    rec_ms, rec_s = engine.uniform_records(0.0, (t_pre + stim.after_ms) * 1e-3, ps["record_dt"])
    segments = [engine.Segment(t_pre, "length"), engine.Segment(float(rec_ms[-1]), "length")]
    if not t_pre > 0:  # no pre-stimulation: the stimulus segment alone
        segments = segments[1:]
    res = engine.run_segments(ps, y, 0.0, segments, rec_ms, stim.spikes_ms + t_pre, stim.t_off_ms + t_pre,
                              seed, record_t_s=rec_s)
    return res, res.t * 1e3 - t_pre


def run_size(kind: str, ps, frequency_hz: float = 0.0, duration_ms: float | None = None,
             sample_ms: float | None = None, t_off_ms: float | None = None) -> tuple[float, float]:
    """(excitation steps, records) of one replicate of protocol `kind`, from
    rest through its last phase, estimated before the run (docs/reliability.md; the
    bounds are limits.check_run_size): `excitation` (duration_ms, sample_ms,
    t_off_ms) from its train, every other kind from its built-in protocol
    file (`schedule.run_size`; compiling it checks the bounds too)."""
    from .. import limits, stimulus

    if kind == "excitation":
        t_off = duration_ms if t_off_ms is None else t_off_ms
        n = stimulus.spike_count(frequency_hz, 0.0, min(t_off, duration_ms))
        return limits.estimate_steps(ps, duration_ms, n, 1000.0 / frequency_hz if n else math.inf), \
            duration_ms / sample_ms + 1
    from . import registry, schedule

    if registry.entry(kind) is None:
        raise ValueError(f"unknown protocol {kind!r}")
    variables = {"frequency_hz": frequency_hz} if kind in ("isotonic", "isometric", "length_step", "work_loop") \
        else {}
    return schedule.run_size(schedule.builtin(kind, ps, **variables), ps)
