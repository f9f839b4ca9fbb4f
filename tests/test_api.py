"""The Python API (issue 19): the same Datasets as the CLI, provenance
included; figure builders take Datasets and return the Figure; the first
compilation is announced once."""

import json

import numpy as np
import pytest
import xarray as xr

import myofiber as mf
from myofiber import cli, figures
from myofiber.params import ParameterError, resolve


def test_load_params_is_resolve_with_keywords():
    ps = mf.load_params("reference", ["pi20"], k10=400, thick_feedback=False, scale={"gamma": 0.9})
    want = resolve("reference", ["pi20"], ["k10=400", "thick_feedback=false", "gamma*=0.9"])
    assert ps.hash() == want.hash() and ps["k10"] == 400.0 and ps["thick_feedback"] is False
    assert ps["gamma"] == pytest.approx(0.9 * resolve()["gamma"])
    with pytest.raises(ParameterError, match="unknown parameter 'k99'"):
        mf.load_params(k99=1)


def test_twitch_is_the_cli_dataset(tmp_path):
    ps = mf.load_params()
    ds = mf.twitch(ps, replicates=2, seed=3)
    assert cli.main(["twitch", "--replicates", "2", "--seed", "3", "--out", str(tmp_path / "t.nc")]) == 0
    with xr.open_dataset(tmp_path / "t.nc") as ref:
        np.testing.assert_array_equal(ds["force"].values, ref["force"].values)
        assert set(ref.data_vars) <= set(ds.data_vars)
        for key in ("parameters_hash", "protocol", "seeds"):
            assert ds.attrs[key] == ref.attrs[key], key
    assert ds.attrs["parameters_hash"] == ps.hash()
    assert ds.attrs["command"].startswith("myofiber.twitch(")


def test_bad_values_raise_naming_them(tmp_path):
    with pytest.raises(ValueError, match="frequency"):
        mf.force_velocity(frequency=-1)
    with pytest.raises(ValueError, match="loads"):
        mf.force_velocity(loads=[100, 100])
    with pytest.raises(ValueError, match="replicates"):
        mf.twitch(replicates=0)


def test_figure_builders_take_datasets_and_return_the_figure(tmp_path):
    ps = mf.load_params()
    runs = [mf.excitation_trace(ps, f, duration_ms=30.0, sample_ms=0.5, out=tmp_path / f"e{f}.nc") for f in (20, 40)]
    from_ds = figures.fig2_data(runs, window_ms=10.0)
    from_files = figures.fig2_data([tmp_path / "e20.nc", tmp_path / "e40.nc"], window_ms=10.0)
    np.testing.assert_array_equal(from_ds["R_active"].values, from_files["R_active"].values)
    assert list(from_ds["frequency"].values) == [20, 40]
    fig = figures.fig2(from_ds)
    from matplotlib.figure import Figure
    assert isinstance(fig, Figure) and fig.axes
    written = figures.fig2(from_ds, [tmp_path / "f.png"])
    assert written == [tmp_path / "f.png"] and written[0].stat().st_size > 0
    assert json.loads(runs[0].attrs["protocol"])["frequency_hz"] == 20


def test_first_compilation_is_announced_once(tmp_path, monkeypatch, capsys):
    from numba.core import config

    from myofiber import jit

    monkeypatch.delenv("MYOFIBER_COMPILE_NOTICE", raising=False)
    monkeypatch.setattr(config, "CACHE_DIR", str(tmp_path / "empty"))
    jit.compile_notice()
    jit.compile_notice()
    err = capsys.readouterr().err
    assert err.count("compiling the engine, about a minute, once per version") == 1
    # with a compiled engine in the cache: silent
    monkeypatch.delenv("MYOFIBER_COMPILE_NOTICE")
    (tmp_path / "full" / "x").mkdir(parents=True)
    (tmp_path / "full" / "x" / "engine.run_kernel-525.py311.nbi").write_bytes(b"")
    monkeypatch.setattr(config, "CACHE_DIR", str(tmp_path / "full"))
    jit.compile_notice()
    assert capsys.readouterr().err == ""
