"""Ensembles: seeds, order/process independence, NetCDF round trip, CLI errors."""

import json

import numpy as np
import pytest

from myofiber import cli, ensemble, io
from myofiber import params as P
from myofiber.protocols import paper as pp, schedule


def test_seeds_depend_on_condition_and_replicate_only():
    a = ensemble.replicate_seed(7, "isotonic/f=40/T=100", 3)
    b = ensemble.replicate_seed(7, "isotonic/f=40/T=100", 3)
    assert a.generate_state(4).tolist() == b.generate_state(4).tolist()
    assert a.generate_state(4).tolist() != ensemble.replicate_seed(7, "isotonic/f=40/T=100", 4).generate_state(4).tolist()
    assert a.generate_state(4).tolist() != ensemble.replicate_seed(7, "isotonic/f=40/T=50", 3).generate_state(4).tolist()
    assert a.generate_state(4).tolist() != ensemble.replicate_seed(8, "isotonic/f=40/T=100", 3).generate_state(4).tolist()


def test_runner_independent_of_order_and_process(paper):
    ps = P.resolve(overrides=["loading_duration=0.15"])
    c = pp.builtin("isotonic", ps, frequency_hz=40.0, load_pN=60.0)
    y0 = schedule.prefix_state(c, ps)
    items = [(c, 60.0, ensemble.replicate_seed(1, "x", r)) for r in range(3)]
    fwd = ensemble._map(lambda it: pp._isotonic_one(it, ps, y0), items, 1, "")
    rev = ensemble._map(lambda it: pp._isotonic_one(it, ps, y0), items[::-1], 1, "")[::-1]
    from functools import partial
    par = ensemble._map(partial(pp._isotonic_one, ps=ps, y0=y0), items, 2, "")
    for a, b, c in zip(fwd, rev, par):
        assert a == b == c or all(
            (np.isnan(a[k]) and np.isnan(b[k]) and np.isnan(c[k])) or a[k] == b[k] == c[k] for k in a)
    assert fwd[0]["velocity"] != fwd[1]["velocity"]


def test_isotonic_netcdf_roundtrip_with_units_and_provenance(tmp_path):
    out = tmp_path / "iso.nc"
    rc = cli.main(["isotonic", "--frequency", "40", "--load-pN", "80", "120", "--replicates", "2",
                   "--seed", "5", "--param", "loading_duration=0.2", "--out", str(out)])
    assert rc == 0
    ds = io.read_netcdf(out)
    assert ds["velocity"].dims == ("load", "replicate") and ds["velocity"].attrs["units"] == "nm/s"
    assert ds["replicate"].attrs["standard_name"] == "realization"
    assert "mean" in ds["efficiency_mean"].attrs["cell_methods"]
    assert ds["velocity_n"].values.tolist() == [2 - s for s in ds["n_slipped"].values.tolist()]
    seeds = json.loads(ds.attrs["seeds"])
    assert seeds["base_seed"] == 5 and len(seeds["conditions"]) == 2
    assert json.loads(ds.attrs["protocol"])["loads_pN"] == [80.0, 120.0]
    assert ds.attrs["parameters_hash"] == P.resolve(overrides=["loading_duration=0.2"]).hash()
    np.testing.assert_allclose(ds["velocity_mean"], ds["velocity"].mean("replicate"))


@pytest.mark.parametrize("argv, needle", [
    (["isotonic", "--frequency", "40", "--load-pN", "0"], "--load-pN"),
    (["isotonic", "--frequency", "40", "--load-pN", "-20"], "--load-pN"),
    (["isotonic", "--frequency", "0", "--load-pN", "50"], "--frequency"),
    (["isometric", "--frequency", "-1"], "--frequency"),
    (["excitation", "--frequency", "-40", "--duration-ms", "10"], "--frequency"),
    (["twitch", "--replicates", "0"], "--replicates"),
    (["tetanus", "--replicates", "-3"], "--replicates"),
])
def test_cli_rejects_bad_protocol_input(tmp_path, capsys, argv, needle):
    out = tmp_path / "x.nc"
    assert cli.main(argv + ["--out", str(out)]) == 2
    assert needle in capsys.readouterr().err
    assert not out.exists()


def test_no_stimulus_control_same_seeds_no_spike():
    ps = P.resolve(overrides=["t_pre=0.06", "twitch_after=0.03"])
    tw = pp.series_ensemble("twitch", ps, 2, base_seed=4)
    ctl = pp.series_ensemble("twitch", ps, 2, base_seed=4, stimulate=False)
    p_tw, p_ctl = json.loads(tw.attrs["protocol"]), json.loads(ctl.attrs["protocol"])
    assert p_tw["stimulated"] is True and p_ctl["stimulated"] is False
    assert p_tw["kind"] == "twitch" and p_ctl["kind"] == "twitch_control"  # the control is its own kind on disk
    assert p_ctl["stimulus_spikes_ms"] == [] and p_tw["stimulus_spikes_ms"] == [0.0]
    assert tw.attrs["seeds"] == ctl.attrs["seeds"]
    pre = tw["time"].values < 0
    np.testing.assert_array_equal(tw["force"].values[:, pre], ctl["force"].values[:, pre])
    # no spike: regulatory units stay at rest after t = 0, while the twitch activates them
    post = ~pre
    assert ctl["R_active"].values[:, post].max() < tw["R_active"].values[:, post].max()


def test_isotonic_light_load_diagnostic_summarised(tmp_path):
    ps = P.resolve(overrides=["activation_duration=0.1", "loading_duration=0.2"])
    ds = pp.isotonic_ensemble(ps, 40.0, [30.0], 2, base_seed=1)
    for name in ("velocity_first_half", "velocity_second_half", "overlap_end"):
        assert ds[name].dims == ("load", "replicate")
        np.testing.assert_allclose(ds[f"{name}_mean"], ds[name].mean("replicate"))
        assert ds[f"{name}_n"].dtype.kind == "i"
    # the window's least-squares velocity lies between its two halves' (a monotone slide)
    v, v1, v2 = (ds[n].values for n in ("velocity", "velocity_first_half", "velocity_second_half"))
    assert np.all((np.minimum(v1, v2) <= v * 1.05) & (v <= np.maximum(v1, v2) * 1.05))
    assert "TB" in ds.coords and ds["TB"].values.tolist() == pytest.approx([30.0 / 250.0])
    assert float(ds["frequency"]) == 40.0 and "frequency" in ds.coords
