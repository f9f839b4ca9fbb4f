"""CI validation of the twitch timing (issue 4): 100 replicates of the
`paper` twitch, metrics on the mean trace, bootstrap uncertainty.

A metric inside its band (MODEL.md §12 bands of the validation report) must
stay inside it.  A metric the faithful model misses is not forced to pass:
the test guards the model's own recorded value (docs/validation-report.json,
made by the pipeline with its own seed) within 3 combined standard errors,
so a change of the model's twitch is caught either way.  The miss itself is
stated in the validation report.
"""

import json
import math
from pathlib import Path

import numpy as np
import pytest

from myofiber import ensemble, observables
from myofiber import params as P

ROOT = Path(__file__).resolve().parents[1]
REPORT = ROOT / "docs" / "validation-report.json"
BANDS = {"time_to_peak": (42 * 0.8, 42 * 1.2), "t50": (18 * 0.7, 18 * 1.3), "return_time": (250 * 0.7, 250 * 1.3)}
ROWS = {"time_to_peak": "twitch time to peak (ms)", "t50": "twitch half-relaxation t50 (ms)",
        "return_time": "twitch return near baseline (ms)"}
SEED = 1  # not the pipeline's seed: the comparison with the recorded value is a real statistical check


@pytest.fixture(scope="module")
def twitch():
    ds = ensemble.series_ensemble("twitch", P.resolve("paper"), replicates=100, base_seed=SEED)
    t, f = ds["time"].values, ds["force"].values
    value = observables.twitch_metrics(t, np.nanmean(f, axis=0))
    rng = np.random.default_rng(0)
    boot = {k: [] for k in BANDS}
    for _ in range(200):
        m = observables.twitch_metrics(t, np.nanmean(f[rng.integers(0, 100, 100)], axis=0))
        for k in BANDS:
            boot[k].append(m[k])
    sem = {k: float(np.nanstd(v, ddof=1)) for k, v in boot.items()}
    return value, sem


def _recorded():
    report = json.loads(REPORT.read_text())
    rows = {r["target"]: r for r in report["paper"]["rows"]}
    return {k: rows[name] for k, name in ROWS.items()}


@pytest.mark.parametrize("metric", list(BANDS))
def test_twitch_timing(twitch, metric):
    value, sem = twitch
    rec = _recorded()[metric]
    v = value[metric]
    if not math.isfinite(v):
        # allowed only where the recorded bootstrap already shows the metric
        # undefined in a fair share of resamples (a slowly drifting baseline
        # the mean trace need not come back to within 5% of the span)
        assert rec["extra"].get("undefined_fraction", 0.0) >= 0.05, f"{metric} undefined on the mean trace"
        return
    if rec["status"] == "pass":
        lo, hi = BANDS[metric]
        assert lo <= v <= hi, f"{metric} = {v:.1f} ms left its band [{lo:.1f}, {hi:.1f}]"
    else:
        tol = 3.0 * math.hypot(rec["sem"], sem[metric])
        assert abs(v - rec["value"]) <= tol, (
            f"{metric} = {v:.1f} ms, recorded {rec['value']:.1f} ± {rec['sem']:.1f} ms (band missed): "
            f"moved by more than 3 sem ({tol:.1f} ms)")
