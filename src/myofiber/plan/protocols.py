"""Protocol files run for figure sets, and the variables of the two
protocol studies (work loop, length steps) a job passes to `myofiber simulate`."""

from __future__ import annotations

from pathlib import Path

from ..protocols.work_loop import burst_start_ms
from .names import cli_args, fail


def protocol_files(cfg):
    """{stem: path as configured} of the protocol files (a stem names a job)."""
    files = {}
    for f in cfg["protocols"]["files"]:
        stem = Path(f).stem
        if stem in files:
            fail(f"protocols.files: two files named {stem!r}")
        files[stem] = f
    return files


def check_protocol(path, ps):
    """Load the protocol file and compile it for parameter set `ps`: a bad
    file stops the DAG before its jobs run (the protocol package, with the
    engine, is imported here, not when the plan is built)."""
    from ..protocols import schedule

    try:
        schedule.compile_protocol(schedule.load(path), ps)
    except schedule.ProtocolError as exc:
        fail(str(exc))


def work_loop_vars(wl, freq, phase):
    """The work-loop protocol's variables for a (frequency, phase): the
    study's fractions of a cycle turned into times."""
    period = 1000.0 / float(wl["cycle_hz"])
    start = burst_start_ms(phase, period)
    pairs = {
        "frequency_hz": freq,
        "cycle_hz": wl["cycle_hz"],
        "period_ms": period,
        "amplitude_nm": wl["amplitude_nm"],
        "burst_start_ms": start,
        "burst_stop_ms": start + float(wl["duty"]) * period,
        "loops_ms": wl["cycles"] * period,
    }
    return cli_args(*(("--var", f"{k}={v}") for k, v in pairs.items()))
