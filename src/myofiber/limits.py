"""The documented bounds of a run (docs/reliability.md), in one place: the
CLI checks them before computing, and the workflow checks every job's
values against the same functions at DAG time (myofiber.plan.jobs;
tests/test_workflow.py pins the schema's numbers to these constants).
Each check raises ValueError with a one-line message naming the value."""

from __future__ import annotations

import math

# the parameter sets a run starts from: the paper's text and the authors'
# program (docs/model/reference-set.md); the CLI's --set and the workflow's
# recipes (its schema's enum, pinned by a test) take these names
PARAMETER_SETS = ("paper", "reference")
# 10x the largest study count (the ~1,000-replicate twitch of docs/validation.md);
# memory grows linearly with it
MAX_REPLICATES = 10_000
# records of one run (excitation samples, engine record points): above this
# the state array of an excitation run passes about 0.3 GB
MAX_SAMPLES = 1_000_000
# the excitation grid needs h_ap << 1/f: a stimulation period must span at
# least this many fine steps h_ap (docs/model/engine.md), so f <= 1000 / (100 h_ap[ms]) Hz
STEPS_PER_PERIOD = 100
# excitation steps of one run (rest equilibration included): about 700x a
# default isotonic or clamp run (2.7e4 steps); at about 1 us a step, some
# 20 s of excitation per replicate
MAX_EXCITATION_STEPS = 20_000_000


def max_frequency(h_ap_ms: float) -> float:
    """The highest stimulation frequency (Hz) the fine step h_ap resolves."""
    return 1000.0 / (STEPS_PER_PERIOD * h_ap_ms)


def check_frequency(frequency_hz: float, h_ap_ms: float) -> float:
    f_max = max_frequency(h_ap_ms)
    if frequency_hz > f_max:
        raise ValueError(f"--frequency {frequency_hz:g} Hz is above {f_max:g} Hz: a period must span at least "
                         f"{STEPS_PER_PERIOD} fine excitation steps (h_ap = {h_ap_ms:g} ms)")
    return frequency_hz


def check_replicates(n: int) -> int:
    if not 1 <= n <= MAX_REPLICATES:
        raise ValueError(f"--replicates must be in [1, {MAX_REPLICATES}], got {n}")
    return n


def check_records(duration_ms: float, sample_ms: float) -> None:
    """An excitation run's sampling: sample <= duration, at most MAX_SAMPLES records."""
    if sample_ms > duration_ms:
        raise ValueError(f"--sample-ms {sample_ms:g} exceeds --duration-ms {duration_ms:g}")
    if duration_ms / sample_ms > MAX_SAMPLES:
        raise ValueError(f"--duration-ms / --sample-ms = {duration_ms / sample_ms:.3g} records, "
                         f"above {MAX_SAMPLES}")


def check_run_size(steps: float, records: float) -> None:
    """A run's estimated excitation steps and records (protocols.run_size)."""
    if records > MAX_SAMPLES:
        raise ValueError(f"the run records {records:.3g} points, above {MAX_SAMPLES} (check record_dt "
                         "and the durations)")
    if steps > MAX_EXCITATION_STEPS:
        raise ValueError(f"the run needs about {steps:.3g} excitation steps, above {MAX_EXCITATION_STEPS:.3g} "
                         "(check h_max, h_ap, h_rest, ap_fine_window and the durations)")


def estimate_steps(ps, t_end_ms: float, n_spikes: int, period_ms: float = math.inf, t_on_ms: float = 0.0,
                   rest: bool = True) -> float:
    """Steps of `excitation.advance` from 0 to t_end_ms along the schedule of
    `excitation.next_step_end` for `n_spikes` onsets t_on + k period (all before t_off):
    h_max, but h_ap within ap_fine_window of each onset, and a few
    breakpoints per spike; plus the rest equilibration (rest_duration /
    h_rest) if `rest`.  Plain Python and O(1), for the run-size check
    before a run (check_run_size)."""
    steps = t_end_ms / ps["h_max"]
    if n_spikes > 0 and t_end_ms > t_on_ms:
        win = ps["ap_fine_window"]
        last = t_on_ms + (n_spikes - 1) * period_ms if n_spikes > 1 else t_on_ms
        fine = (n_spikes - 1) * min(win, period_ms) + min(win, max(t_end_ms - last, 0.0))
        steps += fine * (1.0 / ps["h_ap"] - 1.0 / ps["h_max"]) + 4 * n_spikes
    if rest:
        steps += ps["rest_duration"] / ps["h_rest"]
    return float(steps)


def estimate_steps_of(ps, t_end_ms: float, spikes_ms, t_off_ms: float, rest: bool = True) -> float:
    """`estimate_steps` for explicit spike onsets (any train: a doublet, a
    protocol file's bursts); the onsets from t_off on start no fine window."""
    import numpy as np  # here: the CLI imports this module before it needs numpy

    on = np.asarray(spikes_ms, float)
    on = on[(on >= 0.0) & (on < min(t_off_ms, t_end_ms))]
    steps = t_end_ms / ps["h_max"]
    if on.size:
        gaps = np.minimum(np.append(np.diff(on), np.inf), t_end_ms - on)
        fine = np.minimum(ps["ap_fine_window"], gaps).sum()
        steps += fine * (1.0 / ps["h_ap"] - 1.0 / ps["h_max"]) + 4 * on.size
    if rest:
        steps += ps["rest_duration"] / ps["h_rest"]
    return float(steps)


# the free-space estimate of a NetCDF output: 8 bytes a value (float64; zlib
# usually makes it less) plus the header and provenance attributes (a
# one-replicate isotonic file is ~0.3 MB)
VARIABLE_BYTES = 8
NETCDF_OVERHEAD = 1 << 19


def ensemble_bytes(kind: str, records: float, work_items: int) -> float:
    """Estimated bytes of an ensemble's file: an isotonic run keeps ~40
    numbers a load and replicate, a clamp or protocol run 5 traces a record."""
    per_run = 40 if kind == "isotonic" else 5 * records
    return NETCDF_OVERHEAD + work_items * per_run * VARIABLE_BYTES


# a length ramp or sine is applied piecewise constant over the excitation
# grid's steps of at most h_max (docs/protocols.md): within one step the
# loaded end may move at most one binding-site spacing la, and a sine
# period must span this many steps
SINE_STEPS_PER_PERIOD = 20


def max_speed(h_max_ms: float, la_nm: float) -> float:
    """The fastest the loaded end may be driven (nm/s): la per step h_max."""
    return la_nm / (h_max_ms * 1e-3)


def max_sine_frequency(h_max_ms: float) -> float:
    """The highest sine frequency (Hz) the grid h_max resolves."""
    return 1000.0 / (SINE_STEPS_PER_PERIOD * h_max_ms)
