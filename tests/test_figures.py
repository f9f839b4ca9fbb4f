"""Figure data builders and plotters (src/myofiber/figures/), on small
synthetic files that follow the CLI's file contract: no engine runs."""

from __future__ import annotations

import hashlib
import json
import warnings

import numpy as np
import pytest
import xarray as xr

from myofiber import cli, figures, io, validation
from myofiber import observables as obs
from myofiber.figures import axes, style

BASE_PARAMS = {"T0_ref": 250.0, "V_ref": 1000.0, "Ls": 6.0, "gamma": 0.175, "kmR": 900.0, "ka": 60.0,
               "Pi": 0.0, "c_avail": 1.0}
OBS = ("velocity", "VB", "TB", "P_out", "P_in", "efficiency", "R_f", "d_mean", "f_mean")
UNITS = {"velocity": "nm/s", "P_out": "aW", "P_in": "aW", "d_mean": "nm", "f_mean": "pN"}
TINY = {"dpi": 40, "width_in": 6.0, "height_in": 4.5, "font_size": 6}
# the options the workflow passes: the builders know no condition, frequency or parameter
F3 = {"condition": "baseline"}
F4 = {"condition": "baseline", "frequencies": [40, 100], "sizes": [50, 100, 200, 400], "reference_frequency": 100}
F6 = {"condition": "pi20", "reference_condition": "baseline", "frequencies": [40, 100],
      "sizes": [50, 100, 200, 400], "reference_frequency": 100}
FS2 = {"condition": "baseline", "frequencies": [40, 100]}
FS6 = {"frequency": 100, "parameter": "c_avail"}
FA = {"conditions": ["baseline", "reference"], "frequencies": [40, 100]}


def _attrs(kind, condition, recipe, parameters, **protocol):
    pj = json.dumps(parameters, sort_keys=True)
    return {"protocol": json.dumps(dict(kind=kind, **protocol)), "condition": condition,
            "parameter_recipe": json.dumps(recipe), "parameters": pj,
            "parameters_hash": hashlib.sha256(pj.encode()).hexdigest()[:16]}


def _recipe(set_="paper", overlays=(), overrides=()):
    return {"set": set_, "overlays": list(overlays), "overrides": list(overrides)}


def write_fv(path, frequency, loads, velocity, condition="baseline", recipe=None, parameters=None,
             replicates=3, p_in=None, slipped_at=(), decel=None):
    """An F-V file: per-replicate observables = the given mean curve +
    symmetric noise (so the mean is exact), with the ensemble summaries.
    decel (per load, fraction): the second half-window velocity is
    (1 - decel) x the first, their mean the window's velocity."""
    loads = np.asarray(loads, float)
    v = np.asarray(velocity, float)
    p_in = np.full_like(v, 150.0) if p_in is None else np.asarray(p_in, float)
    ps = dict(BASE_PARAMS, **(parameters or {}))
    noise = np.linspace(-1.0, 1.0, replicates)
    base = {"velocity": v, "VB": v / ps["V_ref"], "TB": loads / ps["T0_ref"], "P_out": loads * v / 1000.0,
            "P_in": p_in, "R_f": np.clip(v / 1000.0, 0, 1), "d_mean": 4.0 + v / 1000.0, "f_mean": 6.0 - v / 500.0}
    base["efficiency"] = base["P_out"] / base["P_in"]
    dec = np.zeros_like(v) if decel is None else np.asarray(decel, float)
    base["velocity_first_half"] = v / (1 - dec / 2)
    base["velocity_second_half"] = base["velocity_first_half"] * (1 - dec)
    base["overlap_end"] = np.full_like(v, 900.0)
    data = {}
    for name in OBS + ("velocity_first_half", "velocity_second_half", "overlap_end"):
        arr = base[name][:, None] * (1.0 + 0.01 * noise[None, :])
        for i in slipped_at:
            arr[i, :] = np.nan
        u = UNITS.get(name, "nm/s" if name.startswith("velocity") else "nm" if name == "overlap_end" else "1")
        data[name] = (("load", "replicate"), arr, {"units": u})
        n = np.isfinite(arr).sum(1)
        with warnings.catch_warnings():  # an all-slipped load: NaN summaries, as in the real files
            warnings.simplefilter("ignore", RuntimeWarning)
            sd = np.nanstd(arr, axis=1, ddof=1) if replicates > 1 else np.full(len(loads), np.nan)
            data[f"{name}_mean"] = (("load",), np.nanmean(arr, axis=1), {"units": u})
        data[f"{name}_sd"] = (("load",), sd, {"units": u})
        data[f"{name}_sem"] = (("load",), sd / np.sqrt(np.maximum(n, 1)), {"units": u})
        data[f"{name}_n"] = (("load",), n, {"units": "1"})
    slipped = np.zeros((len(loads), replicates), np.int8)
    for i in slipped_at:
        slipped[i] = 1
    data["slipped"] = (("load", "replicate"), slipped)
    data["n_slipped"] = (("load",), slipped.sum(1))
    ds = xr.Dataset(data, coords={"load": ("load", loads, {"units": "pN"}), "replicate": np.arange(replicates),
                                  "frequency": ((), float(frequency), {"units": "Hz"})})
    ds.attrs.update(_attrs("isotonic", condition, recipe or _recipe(), ps, frequency_hz=float(frequency),
                           loads_pN=loads.tolist(), replicates=replicates))
    io.write_netcdf(ds, path)
    return str(path)


def write_series(path, kind, condition="baseline", parameters=None, t_off=None, replicates=3):
    t = np.arange(-500.0, 400.0 + 1e-9, 1.0)
    shape = 100.0 + 150.0 * np.where(t >= 0, (t / 40.0) * np.exp(1 - t / 40.0), 0.0)
    force = shape[None, :] * (1 + 0.01 * np.linspace(-1, 1, replicates)[:, None])
    ds = xr.Dataset({"force": (("replicate", "time"), force, {"units": "pN"}),
                     "force_mean": (("time",), force.mean(0), {"units": "pN"}),
                     "force_sem": (("time",), force.std(0, ddof=1) / np.sqrt(replicates), {"units": "pN"})},
                    coords={"time": ("time", t, {"units": "ms"}), "replicate": np.arange(replicates)})
    spikes = [0.0] if kind == "twitch" else list(np.arange(0.0, 150.0, 5.0))
    ds.attrs.update(_attrs(kind, condition, _recipe(), dict(BASE_PARAMS, **(parameters or {})),
                           stimulus_spikes_ms=spikes, t_off_ms=t_off if t_off is not None else "inf"))
    io.write_netcdf(ds, path)
    return str(path)


def write_excitation(path, frequency, parameters, level):
    t = np.arange(0.0, 500.0 + 1e-9, 5.0)
    ds = xr.Dataset({"R_active": (("time",), level * (1 - np.exp(-t / 50.0)), {"units": "1"})},
                    coords={"time": ("time", t, {"units": "ms"})})
    ps = dict(BASE_PARAMS, **parameters)
    ds.attrs.update(_attrs("excitation", "", _recipe(), ps, frequency_hz=float(frequency)))
    del ds.attrs["condition"]
    io.write_netcdf(ds, path)
    return str(path)


LOADS = [25.0, 100.0, 200.0, 400.0]


def linear_fv(stall):
    """v = 1000 (1 - T/stall): zero crossing at `stall` when the loads bracket it."""
    return [1000.0 * (1.0 - x / stall) for x in LOADS]


@pytest.fixture()
def baseline_fv(tmp_path):
    stalls = {20: 120.0, 40: 250.0, 100: 300.0}
    return {f: write_fv(tmp_path / f"fv_b{f}.nc", f, LOADS, linear_fv(s), p_in=[100, 180, 200, 150])
            for f, s in stalls.items()}


# ---- builders: the numbers ----------------------------------------------------------
def test_fig3_numbers_and_peak(baseline_fv):
    ds = figures.fig3_data([baseline_fv[100], baseline_fv[20], baseline_fv[40]], **F3)
    assert ds["frequency"].values.tolist() == [20.0, 40.0, 100.0]
    np.testing.assert_allclose(ds["TB"].values, np.array(LOADS) / 250.0)
    src = xr.open_dataset(baseline_fv[40])
    np.testing.assert_allclose(ds["efficiency_mean"].sel(frequency=40).values, src["efficiency_mean"].values)
    np.testing.assert_allclose(ds["VB_sem"].sel(frequency=40).values, src["VB_sem"].values)
    eta = src["efficiency_mean"].values
    i = int(np.nanargmax(eta))
    # η_max: the parabola vertex through the largest point and its neighbours, above the largest point
    peak = float(ds["efficiency_peak"].sel(frequency=40))
    assert peak == obs.efficiency_peak(src["velocity_mean"].values, eta)["eta"] and peak > eta[i]
    assert float(ds["load_at_peak"].sel(frequency=40)) == LOADS[i]
    assert float(ds["VB_at_peak"].sel(frequency=40)) == pytest.approx(src["VB_mean"].values[i])
    assert ds["P_in_mean"].attrs["units"] == "aW"
    assert json.loads(ds.attrs["inputs"]) == [baseline_fv[f] for f in (20, 40, 100)]  # frequency order
    assert ds.attrs["figure"] == "fig3"


def test_fig3_rejects_mixed_inputs(tmp_path, baseline_fv):
    pi = write_fv(tmp_path / "pi.nc", 60, LOADS, linear_fv(200), condition="pi20",
                  recipe=_recipe(overlays=["pi20"]), parameters={"Pi": 20.0})
    with pytest.raises(ValueError, match="pi.nc"):
        figures.fig3_data([baseline_fv[40], pi], **F3)
    with pytest.raises(ValueError, match="missing option.*condition"):  # the workflow must say which
        figures.fig3_data([baseline_fv[40]])
    with pytest.raises(ValueError, match="unknown option.*colour"):
        figures.fig3_data([baseline_fv[40]], colour="red", **F3)
    other = write_fv(tmp_path / "other.nc", 60, LOADS, linear_fv(200), parameters={"gamma": 0.2})
    with pytest.raises(ValueError, match="other.nc"):
        figures.fig3_data([baseline_fv[40], other], **F3)
    dup = write_fv(tmp_path / "dup.nc", 40, LOADS, linear_fv(250))
    with pytest.raises(ValueError, match="dup.nc"):
        figures.fig3_data([baseline_fv[40], dup], **F3)
    with pytest.raises(ValueError, match="60 Hz"):
        figures.fig3_data([baseline_fv[40], baseline_fv[100]], frequencies=[40, 60, 100], **F3)
    tw = write_series(tmp_path / "tw.nc", "twitch")
    with pytest.raises(ValueError, match="tw.nc"):
        figures.fig3_data([baseline_fv[40], tw], **F3)


def test_fig4_T1_and_motor_unit_loads(baseline_fv):
    ds = figures.fig4_data([baseline_fv[40], baseline_fv[100]], **dict(F4, sizes=[50, 100]))
    # 100 Hz: v(200) = 333, v(400) = -333 -> zero at 300 pN; T1 = 100 x 300
    assert float(ds["T1"]) == pytest.approx(30000.0)
    np.testing.assert_allclose(ds["fibre_zero_velocity_load"].values, [250.0, 300.0])
    np.testing.assert_allclose(ds["mu_load"].sel(size=50).values, 50 * np.array(LOADS))
    np.testing.assert_allclose(ds["TD"].sel(size=100).values, 100 * np.array(LOADS) / 30000.0)
    np.testing.assert_allclose(ds["mu_isometric_load_T1"].sel(frequency=40).values,
                               [50 * 250 / 30000.0, 100 * 250 / 30000.0])
    src = xr.open_dataset(baseline_fv[40])
    np.testing.assert_allclose(ds["P_in_mu_mean"].sel(frequency=40, size=50).values,
                               50 * src["P_in_mean"].values / 1000.0)
    assert ds["P_in_mu_mean"].attrs["units"] == "fW"
    # velocity and efficiency are those of the fibre, whatever the size
    np.testing.assert_allclose(ds["efficiency_mean"].sel(frequency=40).values, src["efficiency_mean"].values)
    assert ds["size"].values.tolist() == [50, 100]


def test_fig4_needs_its_T1_file_and_one_condition(tmp_path, baseline_fv):
    with pytest.raises(ValueError, match="T1"):
        figures.fig4_data([baseline_fv[40]], **dict(F4, frequencies=[40]))
    pi = write_fv(tmp_path / "pi40.nc", 40, LOADS, linear_fv(150), condition="pi20",
                  recipe=_recipe(overlays=["pi20"]), parameters={"Pi": 20.0})
    with pytest.raises(ValueError, match="pi40.nc"):
        figures.fig4_data([baseline_fv[40], baseline_fv[100], pi], **F4)
    with pytest.raises(ValueError, match="sizes"):
        figures.fig4_data([baseline_fv[40], baseline_fv[100]], **dict(F4, sizes=[50, 50]))


def test_fig6_uses_the_baseline_T1(tmp_path, baseline_fv):
    kw = dict(condition="pi20", recipe=_recipe(overlays=["pi20"]), parameters={"Pi": 20.0})
    p40 = write_fv(tmp_path / "pi40.nc", 40, LOADS, linear_fv(150), **kw)
    p100 = write_fv(tmp_path / "pi100.nc", 100, LOADS, linear_fv(220), **kw)
    ds = figures.fig6_data([p40, p100, baseline_fv[100]], **F6)
    assert float(ds["T1"]) == pytest.approx(30000.0)  # from the baseline, not pi20's 220 pN
    np.testing.assert_allclose(ds["fibre_zero_velocity_load"].values, [150.0, 220.0])
    assert ds.attrs["condition"] == "pi20"
    assert ds.attrs["T1_reference_hash"] == xr.open_dataset(baseline_fv[100]).attrs["parameters_hash"]
    assert baseline_fv[100] in json.loads(ds.attrs["inputs"])


def test_fig5_and_S2_numbers(baseline_fv):
    ds = figures.fig5_data(list(baseline_fv.values()), **F3)
    src = xr.open_dataset(baseline_fv[100])
    for v in ("R_f", "d_mean", "f_mean", "velocity"):
        np.testing.assert_allclose(ds[f"{v}_mean"].sel(frequency=100).values, src[f"{v}_mean"].values)
    assert ds["d_mean_mean"].attrs["units"] == "nm"
    s2 = figures.figS2_data([baseline_fv[40], baseline_fv[100]], **FS2)
    np.testing.assert_allclose(s2["VB_sd"].sel(frequency=100).values, src["VB_sd"].values)
    assert s2["efficiency_n"].sel(frequency=100).values.tolist() == [3, 3, 3, 3]
    with pytest.raises(ValueError, match="20 Hz|not asked"):
        figures.figS2_data(list(baseline_fv.values()), **FS2)


def test_recipe_scale():
    assert figures.recipe_scale(_recipe(), "gamma")[0] == 1.0
    sc, rest = figures.recipe_scale(_recipe(overrides=["gamma*=0.8", "ka*=2"]), "gamma")
    assert sc == pytest.approx(0.8) and rest["overrides"] == ["ka*=2"]
    assert figures.recipe_scale(_recipe(overrides=["gamma*=0.5", "gamma *= 3"]), "gamma")[0] == pytest.approx(1.5)
    assert figures.recipe_scale(_recipe(overrides=["gammax*=0.5"]), "gamma")[0] == 1.0
    with pytest.raises(ValueError, match="absolutely"):
        figures.recipe_scale(_recipe(overrides=["gamma=0.2"]), "gamma", "f.nc")


def test_sensitivity_recovers_scales_from_recipes(tmp_path, baseline_fv):
    paths = [baseline_fv[40], baseline_fv[100]]
    for sc in (0.8, 1.2):
        for f in (40, 100):
            # file names say nothing about the scale: it comes from the recipe
            paths.append(write_fv(tmp_path / f"run_{len(paths)}.nc", f, LOADS, linear_fv(250 * sc),
                                  condition=f"c{len(paths)}", recipe=_recipe(overrides=[f"gamma*={sc}"]),
                                  parameters={"gamma": 0.175 * sc}))
    ds = figures.figS3_data(paths, parameter="gamma", frequencies=[40, 100])
    assert ds["scale"].values.tolist() == pytest.approx([0.8, 1.0, 1.2])
    np.testing.assert_allclose(ds["gamma_value"].values, 0.175 * np.array([0.8, 1.0, 1.2]))
    src = xr.open_dataset(paths[2])  # 0.8 at 40 Hz
    np.testing.assert_allclose(ds["VB_mean"].sel(frequency=40, scale=0.8).values, src["VB_mean"].values)
    assert ds.attrs["parameter"] == "gamma" and ds.attrs["figure"] == "figS3"
    # kmR and ka figures read the same files as 'unscaled in kmR' -> every file at scale 1: duplicates
    with pytest.raises(ValueError, match="differ in more than kmR"):
        figures.figS4_data(paths, parameter="kmR", frequencies=[40, 100])
    extra = write_fv(tmp_path / "extra.nc", 40, LOADS, linear_fv(250), condition="x",
                     recipe=_recipe(overrides=["gamma*=0.9", "ka*=1.1"]))
    with pytest.raises(ValueError, match="extra.nc"):
        figures.figS3_data(paths + [extra], parameter="gamma", frequencies=[40, 100])
    dup = write_fv(tmp_path / "dup.nc", 40, LOADS, linear_fv(250), condition="y",
                   recipe=_recipe(overrides=["gamma*=0.8"]), parameters={"gamma": 0.175 * 0.8})
    with pytest.raises(ValueError, match="dup.nc"):
        figures.figS3_data(paths + [dup], parameter="gamma", frequencies=[40, 100])


def test_figS1_crops_and_times(tmp_path):
    tw = write_series(tmp_path / "tw.nc", "twitch")
    te = write_series(tmp_path / "te.nc", "tetanus", t_off=150.0)
    ds = figures.figS1_data([te, tw])
    assert ds["twitch_time"].values[0] == -50.0 and ds["tetanus_time"].values[0] == -50.0
    assert float(ds["twitch_time_to_peak"]) == pytest.approx(40.0)
    assert float(ds["tetanus_t_off"]) == 150.0
    assert float(ds["tetanus_train_frequency"]) == pytest.approx(200.0)
    assert int(ds["twitch_n"]) == 3
    with pytest.raises(ValueError, match="twitch"):
        figures.figS1_data([tw, write_series(tmp_path / "tw2.nc", "twitch")])
    other = write_series(tmp_path / "te_other.nc", "tetanus", parameters={"gamma": 0.3}, t_off=150.0)
    with pytest.raises(ValueError, match="te_other.nc"):
        figures.figS1_data([tw, other])


def _s6_inputs(tmp_path):
    kw = dict(recipe=_recipe(overlays=["pi20"]))
    return [write_fv(tmp_path / "a.nc", 100, LOADS, linear_fv(280), condition="pi20", parameters={"Pi": 20.0}, **kw),
            write_fv(tmp_path / "b.nc", 100, LOADS, linear_fv(260), condition="pi20_cavail",
                     parameters={"Pi": 20.0, "c_avail": 0.71}, **kw),
            write_excitation(tmp_path / "ea.nc", 100, {"Pi": 20.0}, 0.7),
            write_excitation(tmp_path / "eb.nc", 100, {"Pi": 20.0, "c_avail": 0.71}, 0.6)]


def test_figS6_pairs_by_c_avail(tmp_path):
    paths = _s6_inputs(tmp_path)
    ds = figures.figS6_data(paths[::-1], **FS6)
    assert ds["c_avail"].values.tolist() == [1.0, 0.71]
    assert float(ds["R_active"].sel(c_avail=0.71).values[-1]) == pytest.approx(0.6, rel=1e-3)
    assert ds["condition"].values.tolist() == ["pi20", "pi20_cavail"]
    wrong = write_fv(tmp_path / "c40.nc", 40, LOADS, linear_fv(280), condition="pi20", parameters={"Pi": 20.0})
    with pytest.raises(ValueError, match="c40.nc"):
        figures.figS6_data(paths + [wrong], **FS6)
    with pytest.raises(ValueError, match="excitation"):
        figures.figS6_data(paths[:3], **FS6)


def _audit_inputs(tmp_path, baseline_fv):
    ref = dict(condition="reference", recipe=_recipe("reference"), parameters={"k10": 500.0})
    return [baseline_fv[40], baseline_fv[100],
            write_fv(tmp_path / "r40.nc", 40, LOADS, linear_fv(230), **ref),
            write_fv(tmp_path / "r100.nc", 100, LOADS, linear_fv(260), **ref),
            write_series(tmp_path / "twb.nc", "twitch"),
            write_series(tmp_path / "twr.nc", "twitch", condition="reference", parameters={"k10": 500.0})]


def test_audit_numbers(tmp_path, baseline_fv):
    ds = figures.audit_data(_audit_inputs(tmp_path, baseline_fv), **FA)
    assert ds["condition"].values.tolist() == ["baseline", "reference"]
    np.testing.assert_allclose(ds["zero_velocity_load"].sel(condition="reference").values, [230.0, 260.0])
    assert ds["zero_velocity_load_bracketed"].values.all()
    with pytest.raises(ValueError, match="twitch"):
        figures.audit_data(_audit_inputs(tmp_path, baseline_fv)[:-1], **FA)


def test_fig3f_audit_and_report_give_one_eta_max(tmp_path, baseline_fv):
    """η_max of the same F-V files: Fig. 3f's data, the audit's and the
    validation report's (observables.efficiency_peak, the parabola vertex)."""
    fig3 = figures.fig3_data([baseline_fv[40], baseline_fv[100]], **F3)
    audit = figures.audit_data(_audit_inputs(tmp_path, baseline_fv), **FA)
    targets = {"targets": [validation.spec_from_id(f"eta_peak_f{f}") | {"label": "", "paper": "", "where": ""}
                           for f in (40, 100)]}
    report = validation.build([baseline_fv[40], baseline_fv[100]], targets, {"b": {"base": "baseline"}})
    rows = {r.id: r for r in report["columns"]["b"]["rows"]}
    for f in (40, 100):
        r = rows[f"eta_peak_f{f}"]
        assert r.status != "not run" and np.isfinite(r.value)
        assert float(fig3["efficiency_peak"].sel(frequency=f)) == r.value
        assert float(audit["efficiency_peak"].sel(condition="baseline", frequency=f)) == r.value
        # an interior peak: the vertex lies above the largest point of the grid
        assert r.value > float(fig3["efficiency_mean"].sel(frequency=f).max())


def test_zero_velocity_bound_flags_follow_observables(tmp_path):
    """1 bracketed, 0 a lower bound (nothing lengthens), -1 an upper bound
    (the lightest load lengthens), as observables.zero_velocity_bound says."""
    paths = [write_fv(tmp_path / "lo.nc", 40, LOADS, linear_fv(1000.0)),      # every load shortens
             write_fv(tmp_path / "up.nc", 100, LOADS, linear_fv(20.0)),       # every load lengthens
             write_series(tmp_path / "tw.nc", "twitch")]
    ds = figures.audit_data(paths, conditions=["baseline"], frequencies=[40, 100])
    assert ds["zero_velocity_load_bracketed"].sel(condition="baseline").values.tolist() == [0, -1]
    for p, want in zip(paths[:2], ("lower", "upper")):
        src = xr.open_dataset(p)
        assert obs.zero_velocity_bound(src["load"].values, src["velocity_mean"].values) == want


# ---- plotters ---------------------------------------------------------------------
def _datasets(tmp_path, baseline_fv):
    pi = dict(condition="pi20", recipe=_recipe(overlays=["pi20"]), parameters={"Pi": 20.0})
    p40 = write_fv(tmp_path / "pi40.nc", 40, LOADS, linear_fv(150), **pi)
    p100 = write_fv(tmp_path / "pi100.nc", 100, LOADS, linear_fv(220), slipped_at=[3], **pi)
    sens = [baseline_fv[40], baseline_fv[100]] + [
        write_fv(tmp_path / f"k{sc}_{f}.nc", f, LOADS, linear_fv(250 * sc), condition=f"kmR_x{sc}",
                 recipe=_recipe(overrides=[f"kmR*={sc}"]), parameters={"kmR": 900.0 * sc})
        for sc in (0.8, 1.2) for f in (40, 100)]
    return {
        "fig3": figures.fig3_data(list(baseline_fv.values()), **F3),
        "fig4": figures.fig4_data([baseline_fv[40], baseline_fv[100]], **F4),
        "fig5": figures.fig5_data(list(baseline_fv.values()), **F3),
        "fig6": figures.fig6_data([p40, p100, baseline_fv[100]], **F6),
        "figS1": figures.figS1_data([write_series(tmp_path / "tw.nc", "twitch"),
                                     write_series(tmp_path / "te.nc", "tetanus", t_off=150.0)]),
        "figS2": figures.figS2_data([baseline_fv[40], baseline_fv[100]], **FS2),
        "figS4": figures.figS4_data(sens, parameter="kmR", frequencies=[40, 100]),
        "figS6": figures.figS6_data(_s6_inputs(tmp_path), **FS6),
        "audit": figures.audit_data(_audit_inputs(tmp_path, baseline_fv), **FA),
    }


def test_every_plotter_writes_a_png(tmp_path, baseline_fv):
    for name, ds in _datasets(tmp_path, baseline_fv).items():
        # through NetCDF, as the CLI does: the plotter needs the dataset alone
        nc = io.write_netcdf(ds, tmp_path / f"{name}.nc")
        out = tmp_path / "png" / f"{name}.png"
        figures.FIGURES[name].draw(io.read_netcdf(nc), [out], style=TINY)
        assert out.stat().st_size > 1000, name
        assert out.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_registry_names():
    assert {"fig2", "fig3", "fig4", "fig5", "fig6", "figS1", "figS2", "figS3", "figS4", "figS5", "figS6",
            "audit"} <= set(figures.FIGURES)


def test_cli_aggregate_options_and_figure(tmp_path, baseline_fv):
    out = tmp_path / "fig4.nc"
    rc = cli.main(["aggregate", "fig4", baseline_fv[40], baseline_fv[100], "--options",
                   json.dumps(dict(F4, sizes=[50, 200])), "--out", str(out)])
    assert rc == 0
    ds = io.read_netcdf(out)
    assert ds["size"].values.tolist() == [50, 200]
    png = tmp_path / "fig4.png"
    assert cli.main(["figure", "fig4", str(out), "--style", json.dumps(TINY), "--out", str(png)]) == 0
    assert png.stat().st_size > 1000
    # a bad input is exit status 2 (the builder's ValueError)
    assert cli.main(["aggregate", "fig4", baseline_fv[40], "--options", json.dumps(dict(F4, frequencies=[40])),
                     "--out", str(tmp_path / "x.nc")]) == 2


# ---- light-load diagnostic, options, metadata, marks --------------------------------
def test_unsteady_points_flagged_from_the_half_window_velocities(tmp_path):
    # halves differ by 30%, 5%, 0%, 12% of the window's velocity -> flagged 1, 0, 0, 1
    p = write_fv(tmp_path / "d40.nc", 40, LOADS, linear_fv(250), decel=[0.3, 0.05, 0.0, 0.12])
    ds = figures.fig3_data([p], **F3)
    assert ds["unsteady"].sel(frequency=40).values.tolist() == [1, 0, 0, 1]
    src = xr.open_dataset(p)
    np.testing.assert_allclose(ds["velocity_first_half_mean"].sel(frequency=40).values,
                               src["velocity_first_half_mean"].values)
    assert ds["unsteady"].attrs["threshold"] == figures.UNSTEADY_FRACTION


def test_missing_option_is_a_clear_cli_error(tmp_path, baseline_fv, capsys):
    out = tmp_path / "f.nc"
    assert cli.main(["aggregate", "fig6", baseline_fv[40], baseline_fv[100], "--options",
                     json.dumps({"condition": "pi20"}), "--out", str(out)]) == 2
    err = capsys.readouterr().err
    assert "missing option" in err and "reference_condition" in err and "Traceback" not in err
    assert not out.exists()
    for name, fig in figures.FIGURES.items():
        if name in ("fig2", "figS1", "protocol"):  # no condition, frequency or parameter to choose
            continue
        assert fig.build.required_options, name  # every builder of roles has required options


def test_figure_files_carry_hashes_and_commit_not_in_the_title(tmp_path, baseline_fv):
    from PIL import Image

    ds = figures.fig3_data(list(baseline_fv.values()), **F3)
    ds.attrs.update(git_commit="0123456789abcdef0123", git_dirty="false")
    png, pdf = tmp_path / "f.png", tmp_path / "f.pdf"
    figures.fig3(ds, [png, pdf], style=TINY)
    text = Image.open(png).text
    h = ds.attrs["parameters_hash"]
    assert text["parameters_hash"] == h and text["git_commit"] == "0123456789abcdef0123"
    assert h not in text["Title"] and "n = 3 replicates" in text["Title"]
    assert h.encode() in pdf.read_bytes() and b"0123456789abcdef0123" in pdf.read_bytes()


def test_lost_points_are_marked_and_nan_is_a_dash():
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots()
    axes.eb(ax, [1.0, 2.0, 3.0], [1.0, np.nan, 2.0], [0.1, 0.1, 0.1], color="k", marker="o")
    crosses = [ln for ln in ax.lines if ln.get_marker() == "x"]
    assert len(crosses) == 1 and crosses[0].get_xdata().tolist() == [2.0]
    plt.close(fig)
    assert axes.num(float("nan"), ".1f") == "—" and axes.num(1.25, ".1f") == "1.2"


def test_palette_gives_distinct_colours():
    cols = style.palette(6, style.resolve(None))
    assert len({tuple(c) for c in cols}) == 6
