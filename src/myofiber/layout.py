"""What the compiled engine is given and gives back, in plain numpy: the
half-sarcomere's nodes that carry motors, the control segments of a run,
the layout of its records and their memory bound.

A protocol compiles into these without loading the compiled engine (the
workflow sizes every job while it builds its DAG).  The compiled kernels
read the record layout, so this file is part of the kernels' cache key
(`jit`, the marker below)."""
# kernel layout: the compiled kernels read the constants of this file

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["geometry", "Segment", "RECORD_BYTES_MAX", "record_bytes", "check_record_memory", "uniform_records"]

def geometry(ps_or_rec):
    """(n_thick_nodes, motor_node array) of a parameter set (docs/model/mechanics.md, docs/model/reference-set.md).

    paper: node 0 fixed carries no motor, motors on nodes 1..Nm;
    reference (`motor_on_anchor`): motors on nodes 0..Nm-1."""
    nm = int(round(float(ps_or_rec["Nm"])))
    moa = bool(round(float(ps_or_rec["motor_on_anchor"])))
    off = 0 if moa else 1
    motor_node = np.arange(nm, dtype=np.int64) + off
    return nm + off, motor_node


# rows of the records: recf (float64) and reci (int64), one column per record time
RX, RF, RR, RCA, RFM = range(5)
N_RECF = 5
RNA, RNACT, RATP = range(3)
N_RECI = 3


@dataclass(frozen=True)
class Segment:
    """One control segment of a mechanical run (times in ms of the excitation clock).

    Segments are contiguous: the first starts at the run's t0_ms, each
    next one at the previous one's `t_end_ms`.  ts below is the segment's
    start, t - ts in ms (hence the 1e-3 with rates per second).
    Length mode: the loaded node at
        x(t) = x_start + step_nm + velocity_nm_per_s (t - ts) 1e-3
               + sine_amplitude_nm (sin(2 pi f (t - ts) 1e-3 + ph) - sin(ph)),
    f = sine_frequency_hz, ph = sine_phase_deg in radians; x_start is the
    loaded node's position at ts (where the previous segment left it: 0 for
    a fresh start, motor_state0["x_load"] when chained).  So a segment is
    continuous at its start unless it has a step.
    Force mode: the load T(t) = load_pN (a step) if ramp_pN_per_s == 0,
    else min(ramp_pN_per_s (t - ts) 1e-3, load_pN) (the paper's loading).
    The fields of the other mode must stay 0."""

    t_end_ms: float
    mode: str  # "length" or "force"
    step_nm: float = 0.0
    velocity_nm_per_s: float = 0.0
    sine_amplitude_nm: float = 0.0
    sine_frequency_hz: float = 0.0
    sine_phase_deg: float = 0.0
    load_pN: float = 0.0
    ramp_pN_per_s: float = 0.0


# the records (and their two time arrays) of one run may take at most this
RECORD_BYTES_MAX = 2 * 1024 ** 3


def record_bytes(n_records: int) -> int:
    """Bytes of the records of a run with n_records record times (the float
    and integer rows, the absolute times and the offsets)."""
    return int(n_records) * (N_RECF + N_RECI + 2) * 8


def check_record_memory(n_records: int) -> None:
    """ValueError if the records of n_records times exceed RECORD_BYTES_MAX."""
    need = record_bytes(n_records)
    if need > RECORD_BYTES_MAX:
        raise ValueError(f"the run's {n_records:,} record times need {need / 1024 ** 3:.1f} GiB of records, "
                         f"more than the limit of {RECORD_BYTES_MAX / 1024 ** 3:g} GiB: use a coarser record "
                         f"step or a shorter run")


def uniform_records(t0_ms: float, duration_s: float, record_dt_s: float):
    """Record times every record_dt_s over duration_s from t0_ms:
    (absolute times in ms, offsets from t0 in s).  The same arithmetic as
    the engine's former fixed grid, t0 + k (record_dt 1e3) and k record_dt,
    so the offsets are bit-identical to np.arange(n) * record_dt."""
    if not (np.isfinite(duration_s) and duration_s > 0):
        raise ValueError(f"duration must be > 0 s, got {duration_s!r}")
    if not (np.isfinite(record_dt_s) and record_dt_s > 0):
        raise ValueError(f"record step must be > 0 s, got {record_dt_s!r}")
    if not np.isfinite(t0_ms):
        raise ValueError(f"start time must be finite, got {t0_ms!r}")
    n_rec = int(round(duration_s / record_dt_s)) + 1
    check_record_memory(n_rec)
    k = np.arange(n_rec)
    return t0_ms + k * (record_dt_s * 1e3), k * record_dt_s
