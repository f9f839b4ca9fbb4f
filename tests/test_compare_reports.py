"""benchmarks/compare_reports.py: the acceptance checks of a changed engine
on two validation reports (z of the values, ratio of the sems) and two
attributions, on small hand-made documents whose answers are known."""

import json
import math
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import compare_reports as cr  # noqa: E402


def _report(col, rows):
    return {"columns": {col: {"rows": [dict(id=i, value=v, sem=s, status=st) for i, v, s, st in rows]}}}


OLD = _report("baseline", [("a", 10.0, 1.0, "pass"), ("b", 5.0, 0.5, "miss"), ("c", None, None, "miss"),
                           ("d", 1.0, 0.1, "pass"), ("g", 3.0 / 11.0, 5.6e-17, "miss")])


def test_z_and_sem_ratio_per_row_with_the_columns_paired():
    new = _report("paper-text", [("a", 14.0, 1.0, "pass"), ("b", 5.0, 0.7, "pass"), ("c", 3.0, 0.1, "miss"),
                                 ("e", 1.0, 1.0, "pass"), ("g", 3.0 / 11.0, 0.009, "miss")])
    rows, changes = cr.report_rows(OLD, new, {"paper-text": "baseline"})
    by = {r["id"]: r for r in rows}
    # c has no value on the old side, e no old row and g only a round-off sem there: all left out
    assert set(by) == {"a", "b"}
    assert by["a"]["z"] == pytest.approx(4.0 / math.sqrt(2.0))
    assert by["b"]["ratio"] == pytest.approx(1.4)
    assert changes == [("paper-text", "b", "miss", "pass")]
    v = cr.report_verdict(rows)
    # a moved by 2.83 combined sem, within 3; b's sem is 40% wider
    assert v["beyond"] == 0 and v["values_ok"]
    assert v["wide"] == 1 and v["wider"] == 1 and not v["sems_ok"]
    # the geometric mean of the ratios 1 and 1.4, and a bound above it
    assert v["geomean_ratio"] == pytest.approx(math.sqrt(1.4))
    assert v["geomean_ratio_upper95"] > v["geomean_ratio"]


def test_the_criteria_count_rows_beyond_their_limits():
    rows = [dict(z=z, ratio=r) for z, r in [(3.5, 1.0), (0.1, 1.2), (0.1, 1.2), (0.1, 0.8)]]
    v = cr.report_verdict(rows)
    assert v["beyond"] == 1 and v["values_ok"]  # one row beyond 3 sem is allowed
    assert v["wide"] == 2 and v["wider"] == 0 and v["sems_ok"]
    assert v["narrow"] == 1 and v["median_ratio"] == pytest.approx(1.1)
    v = cr.report_verdict(rows + [dict(z=-3.1, ratio=1.0)])
    assert v["beyond"] == 2 and not v["values_ok"]


def test_attribution_entries_matched_by_target_and_variant():
    def doc(shift):
        return {"rows": [{"target": "t", "paper": {"value": 1.0, "sem": 0.1},
                          "reference": {"value": 2.0 + shift, "sem": 0.1},
                          "one_in": {"f": {"value": 1.5, "sem": 0.1}}, "one_out": {"f": {"value": None, "sem": None}}}]}
    zs = cr.attribution_z(doc(0.0), doc(0.3))
    assert [k for _, k, _, _ in zs] == [("t", "reference"), ("t", "paper"), ("t", "one_in", "f")]
    assert zs[0][0] == pytest.approx(0.3 / math.hypot(0.1, 0.1))


def test_cli_exit_codes(tmp_path, capsys):
    old, new = tmp_path / "old.json", tmp_path / "new.json"
    old.write_text(json.dumps(OLD))
    new.write_text(json.dumps(_report("paper-text", [("a", 10.5, 1.0, "pass"), ("b", 5.1, 0.5, "miss")])))
    assert cr.main(["report", str(old), str(new), "--pair", "paper-text=baseline"]) == 0
    assert "PASS" in capsys.readouterr().out
    with pytest.raises(SystemExit) as e:  # a column the old report lacks: one line naming it
        cr.main(["report", str(old), str(new), "--pair", "paper-text=reference"])
    assert "'reference'" in str(e.value.code)
    with pytest.raises(SystemExit) as e:
        cr.main(["report", str(old), str(new), "--pair", "paper-text"])
    assert e.value.code == 2


# ---- benchmarks/compare_results.py: two results trees, file by file --------------
def test_results_trees_differ_only_where_a_value_or_attribute_does(tmp_path, capsys):
    import compare_results as cres
    import numpy as np
    import xarray as xr

    def tree(name, value, created, units="pN"):
        d = tmp_path / name / "fv"
        d.mkdir(parents=True)
        ds = xr.Dataset({"force": (("t",), np.array([1.0, value, np.nan]), {"units": units})},
                        attrs={"created": created, "protocol": "{}"})
        ds.to_netcdf(d / "a.nc")
        (d / "a.md").write_text(created)
        return tmp_path / name

    old = tree("old", 2.0, "2026-01-01")
    # another run of the same numbers: only the provenance differs
    assert cres.main([str(old), str(tree("same", 2.0, "2026-02-02"))]) == 0
    assert "1 NetCDF files in both, 0 differ" in capsys.readouterr().out
    assert cres.main([str(old), str(tree("value", 2.0 + 1e-15, "2026-01-01"))]) == 1
    assert "fv/a.nc: force: data" in capsys.readouterr().out
    assert cres.main([str(old), str(tree("unit", 2.0, "2026-01-01", units="nN"))]) == 1
    assert "force: attributes" in capsys.readouterr().out


# ---- benchmarks/sem_criterion.py: the sem criterion's pass rate --------------------
def test_sem_spread_ignores_a_uniform_change_and_finds_the_noisy_row():
    import numpy as np
    import sem_criterion as sc

    rng = np.random.default_rng(5)
    sigma = np.full(200, 0.05)
    sigma[7] = 0.8
    base = rng.normal(0.0, 1.0, (200, 1))
    logs = base + sigma[:, None] * rng.standard_normal((200, 6)) + np.array([0.0, 0.3, 0.3, 0.3, 0.3, 0.3])
    est = sc.spread(logs)
    # the 0.3 shift of five reports (a precision change) is not noise
    assert np.median(est) == pytest.approx(0.05, rel=0.2)
    assert est.argmax() == 7 and est[7] > 0.4
    # shrinking pulls the noisy row towards the median, never past it
    shr = sc.spread(logs, prior_dof=20.0)
    assert np.median(est) < shr[7] < est[7]


def test_sem_pass_rate_against_its_limits():
    import numpy as np
    import sem_criterion as sc

    rng = np.random.default_rng(3)
    logs = np.zeros((40, 3))
    # no noise: unchanged precision passes, and so do more replicates
    assert sc.simulate(logs, np.zeros(40), 1.0, 200, rng) == (1.0, 1.0)
    # a 40% wider sem in one row fails every draw given OLD; 4x the replicates halve it
    logs[0, 1:] = np.log(1.4)
    assert sc.simulate(logs, np.zeros(40), 1.0, 200, rng)[1] == 0.0
    assert sc.simulate(logs, np.zeros(40), 4.0, 200, rng)[1] == 1.0
    # one noisy row (sigma 0.5): P(log ratio > log 1.3) for N(0, 2 sigma^2) at c = 1
    from scipy import stats
    p_fail = stats.norm.sf(np.log(1.3) / (0.5 * np.sqrt(2)))
    sig = np.zeros(40)
    sig[0] = 0.5
    u, _ = sc.simulate(np.zeros((40, 3)), sig, 1.0, 40000, rng)
    assert u == pytest.approx(1 - p_fail, abs=0.01)
    # the rate rises with the replicate scale
    assert sc.simulate(np.zeros((40, 3)), sig, 4.0, 40000, rng)[0] > u
