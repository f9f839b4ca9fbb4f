"""benchmarks/check_bootstrap.py: the between-seed spread of a statistic
against its bootstrap sem, on synthetic force-velocity files whose answers
are known."""

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
import check_bootstrap as cb  # noqa: E402

LOADS = np.array([20.0, 50.0, 100.0, 150.0, 200.0, 250.0])
T0, A, B = 300.0, 60.0, 300.0  # Hill: v = b (T0 - T) / (T + a), Vmax = b T0 / a = 1500


def _fv(path, noise, seed, reps=16):
    import netCDF4

    v = B * (T0 - LOADS) / (LOADS + A)
    v = v[:, None] + noise * np.random.default_rng(seed).standard_normal((LOADS.size, reps))
    with netCDF4.Dataset(path, "w") as ds:
        ds.createDimension("load", LOADS.size)
        ds.createDimension("replicate", reps)
        ds.createVariable("load", "f8", ("load",))[:] = LOADS
        ds.createVariable("velocity", "f8", ("load", "replicate"))[:] = v
        ds.protocol = '{"kind": "isotonic", "frequency_hz": 40.0}'
    return str(path)


def test_a_noiseless_curve_gives_hills_parameters_and_no_spread(tmp_path):
    stats = cb.statistics_of(cb._read(_fv(tmp_path / "a.nc", 0.0, 1)), [100.0], 20, 0)
    assert stats["Vmax"][0] == pytest.approx(B * T0 / A, rel=1e-6)
    assert stats["a_over_T0"][0] == pytest.approx(A / T0, rel=1e-6)
    assert all(sem == 0.0 for _, sem in stats.values())  # every draw the same
    assert stats["mean velocity at 100 pN"][0] == pytest.approx(B * (T0 - 100) / (100 + A))


def test_calibration_and_welch_against_known_answers():
    rng = np.random.default_rng(4)
    x = rng.normal(5.0, 2.0, 400)
    c = cb.calibration(x, np.full(400, 2.0))  # the right sem
    assert c["ratio_lo"] < 1.0 < c["ratio_hi"] and c["ratio"] == pytest.approx(1.0, abs=0.1)
    c = cb.calibration(x, np.full(400, 1.0))  # a sem half the spread
    assert c["ratio_lo"] > 1.5
    assert abs(cb.welch_z(x[:200], x[200:])) < 4.0
    assert cb.welch_z(x[:200], x[200:] + 2.0) > 8.0  # a shift of one sd in samples of 200


def test_noisy_seeds_the_bootstrap_sem_matches_their_spread(tmp_path, capsys):
    files = [_fv(tmp_path / f"s{s}.nc", 30.0, s) for s in range(12)]
    table = cb._table(files, [100.0], 60, 0)
    c = cb.calibration(table["mean velocity at 100 pN"][:, 0], table["mean velocity at 100 pN"][:, 1])
    assert c["ratio_lo"] < 1.0 < c["ratio_hi"]
    assert c["rms_sem"] == pytest.approx(30.0 / 4.0, rel=0.25)  # noise / sqrt(16 replicates)
    assert cb.main(files[:3] + ["--n-boot", "5", "--load", "100"]) == 0
    assert "Vmax" in capsys.readouterr().out


def test_bad_input_is_one_line(tmp_path):
    good = [_fv(tmp_path / f"s{s}.nc", 30.0, s) for s in range(3)]
    with pytest.raises(SystemExit) as e:
        cb.main(good[:2])
    assert e.value.code == 2  # too few seeds to have a spread
    import netCDF4

    with netCDF4.Dataset(tmp_path / "x.nc", "w") as ds:
        ds.createDimension("t", 2)
        ds.createVariable("force", "f8", ("t",))[:] = [1.0, 2.0]
    with pytest.raises(SystemExit) as e:
        cb.main(good[:2] + [str(tmp_path / "x.nc"), "--n-boot", "5"])
    assert "x.nc: expected a file of kind isotonic" in str(e.value.code)
    with pytest.raises(SystemExit) as e:
        cb.main(good + ["--load", "999", "--n-boot", "5"])
    assert "no load 999 pN" in str(e.value.code)
