"""The stimulus: the onsets of an action-potential train, in plain numpy
(a protocol compiles its train without loading the compiled excitation).
`excitation` gives the potential each onset starts."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["spike_train", "spike_count"]


def spike_train(frequency_hz: float, t_on_ms: float, t_off_ms: float) -> np.ndarray:
    """Spike onsets (ms) of a train at `frequency_hz` from t_on to t_off.
    A frequency <= 0 means no stimulation."""
    if not np.isfinite(frequency_hz):
        raise ValueError(f"frequency must be finite, got {frequency_hz!r}")
    n = spike_count(frequency_hz, t_on_ms, t_off_ms)
    return t_on_ms + 1000.0 / frequency_hz * np.arange(n, dtype=float) if n else np.empty(0)


def spike_count(frequency_hz: float, t_on_ms: float, t_off_ms: float) -> int:
    """Number of onsets of `spike_train` (without building it)."""
    if frequency_hz <= 0 or t_off_ms <= t_on_ms:
        return 0
    return int(math.floor((t_off_ms - t_on_ms) / (1000.0 / frequency_hz) - 1e-9)) + 1
