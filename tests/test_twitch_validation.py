"""CI validation of the twitch timing (issue 9 acceptance), both parameter
sets, with the validation code itself (targets of
config/validation_targets.yaml, bootstrap over replicates).

Per set and metric, the recorded run (tests/data/twitch_recorded.json, made
by `python tests/test_twitch_validation.py --record`, pipeline seed) says
what the model gives:
* recorded "pass" (its 95% interval wholly inside the paper's band): the CI
  run (another seed) must not leave the band: point inside, interval not
  wholly outside;
* otherwise (a miss, or not decided at this n): the CI value is guarded at
  the recorded value ± 3 combined sem; a recorded miss must be a known miss
  of the targets file (pointer to the study that explains it).

Replicates: the recorded run uses RECORD_N (offline, `--record`); the CI
run N (~1.3 min per set today, ~3x less once the engine issue lands;
MYOFIBER_CI_TWITCH_N overrides it).  The guard combines both runs' sems,
so the two counts need not match."""

import json
import math
import os
import sys
import tempfile
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
RECORDED = ROOT / "tests" / "data" / "twitch_recorded.json"
TARGETS = ROOT / "config" / "validation_targets.yaml"
SETS = ("paper", "reference")
N = int(os.environ.get("MYOFIBER_CI_TWITCH_N", "400"))
RECORD_N = 1000
CI_SEED = 1
RECORD_SEED = 20260101          # the pipeline's seed: the CI seed differs, a real statistical check
METRICS = ("twitch_time_to_peak", "twitch_t50", "twitch_return")


def _twitch_files(setname, n, seed, tmp, control=False):
    """The set's twitch ensemble (condition = the set name) and, if asked,
    its unstimulated control with the same replicate seeds."""
    import xarray as xr

    from myofiber import io
    from myofiber import params as P
    from myofiber.protocols import paper

    ps = P.resolve(setname)
    jobs = min(2, os.cpu_count() or 1)  # the replicates are independent: the same file from a pool
    ds = paper.series_ensemble("twitch", ps, replicates=n, base_seed=seed, jobs=jobs)
    ds.attrs["condition"] = setname
    files = [str(io.write_netcdf(ds, Path(tmp) / f"{setname}_twitch.nc"))]
    if control:
        # no spike, same pre-stimulation and seeds (the built-in twitch_control)
        c = paper.series_ensemble("twitch", ps, replicates=n, base_seed=seed, stimulate=False, jobs=jobs)
        c.attrs["condition"] = setname
        files.append(str(io.write_netcdf(c, Path(tmp) / f"{setname}_twitch_control.nc")))
    return files


def _evaluate(files, setname, seed, paired=False):
    from myofiber import validation

    doc = validation.load_targets(TARGETS)
    ids = set(METRICS) | ({f"{m}_paired" for m in METRICS} if paired else set())
    doc["targets"] = [t for t in doc["targets"] if t["id"] in ids]
    rep = validation.build(files, doc, {setname: {"base": setname}}, seed=seed)
    return {r.id: r for r in rep["columns"][setname]["rows"]}, doc


def record(sets=SETS, n=RECORD_N):
    """Write tests/data/twitch_recorded.json (plain and paired-control metrics)."""
    out = json.loads(RECORDED.read_text()) if RECORDED.exists() else {}
    if out.get("n") != n or out.get("seed") != RECORD_SEED:
        out = {"n": n, "seed": RECORD_SEED, "sets": {}}
    for s in sets:
        with tempfile.TemporaryDirectory() as tmp:
            rows, _ = _evaluate(_twitch_files(s, n, RECORD_SEED, tmp, control=True), s, 0, paired=True)
        out["sets"][s] = {k: {"value": r.value, "sem": r.sem, "interval": list(r.interval), "status": r.status,
                              "undefined_fraction": r.extra.get("undefined", 0.0)} for k, r in rows.items()}
        RECORDED.parent.mkdir(parents=True, exist_ok=True)
        RECORDED.write_text(json.dumps(out, indent=2, allow_nan=True) + "\n")
        print(s, json.dumps(out["sets"][s], indent=1))


@pytest.fixture(scope="module", params=SETS)
def ci_run(request, tmp_path_factory):
    s = request.param
    rows, doc = _evaluate(_twitch_files(s, N, CI_SEED, tmp_path_factory.mktemp(s)), s, 0)
    return s, rows, {t["id"]: t for t in doc["targets"]}


@pytest.mark.parametrize("metric", METRICS)
def test_twitch_timing(ci_run, metric):
    from myofiber import validation

    s, rows, targets = ci_run
    rec = json.loads(RECORDED.read_text())["sets"][s][metric]
    row, target = rows[metric], targets[metric]
    v = row.value
    if not math.isfinite(v):
        # the mean trace never returns within 5% of the span before the run
        # ends: allowed only where the recorded bootstrap shows it as a real
        # outcome (in at least 1% of its resamples; paper return: 4%)
        assert rec["undefined_fraction"] >= 0.01 or not math.isfinite(rec["value"]), \
            f"{s} {metric} undefined on the mean trace (recorded: in {rec['undefined_fraction']:.1%} of resamples)"
        return
    if rec["status"] == "pass":
        lo, hi = validation.band_limits(target["band"])
        assert lo <= v <= hi, f"{s} {metric} = {v:.1f} ms left its band [{lo:.1f}, {hi:.1f}]"
        assert not row.status.startswith("miss"), f"{s} {metric}: interval {row.interval} wholly outside the band"
        return
    if rec["status"].startswith("miss"):
        assert target.get("known_miss"), f"{s} {metric} is a recorded miss without a known_miss pointer"
    if not math.isfinite(rec["value"]):
        return
    tol = 3.0 * math.hypot(rec["sem"], row.sem)
    assert abs(v - rec["value"]) <= tol, (
        f"{s} {metric} = {v:.1f} ms, recorded {rec['value']:.1f} ± {rec['sem']:.1f} ms ({rec['status']}): "
        f"moved by more than 3 sem ({tol:.1f} ms)")


if __name__ == "__main__":
    if "--record" in sys.argv:
        n = int(sys.argv[sys.argv.index("--n") + 1]) if "--n" in sys.argv else RECORD_N
        record([a for a in sys.argv[1:] if a in SETS] or SETS, n)
