"""The validation report on tiny synthetic ensembles with known answers:
Hill fit, parabola refinement of the efficiency peak, lower-bound marking,
"n/a" sem with one replicate, ignored inputs, roles renamed through
--columns, the targets schema, the interval rule of the twitch rows and the
paired twitch control."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from myofiber import cli, io, validation

ROOT = Path(__file__).resolve().parents[1]
TARGETS = ROOT / "config" / "validation_targets.yaml"
T0, A, B = 250.0, 60.0, 300.0            # Hill: v = B (T0 - T) / (T + A); Vmax = B T0 / A = 1250 nm/s
LOADS = np.array([20.0, 50, 75, 100, 150, 200, 240, 260])


# ---- synthetic ensembles ----------------------------------------------------------------
def _attrs(kind, condition, seed=7, **proto):
    return {"protocol": json.dumps(dict(kind=kind, **proto)), "condition": condition,
            "seeds": json.dumps({"base_seed": seed}), "parameters_hash": f"h-{condition}"}


def fv_ds(condition, f, loads=LOADS, n=8, noise=5.0, eta=None, seed=0, v=None):
    """An F-V aggregate: Hill velocities + noise; efficiency by default
    P_out / P_in with P_in = 2 T0 V / 3 + T v (a peak in the middle)."""
    rng = np.random.default_rng(seed)
    loads = np.asarray(loads, float)
    vt = B * (T0 - loads) / (loads + A) if v is None else np.asarray(v, float)
    vel = vt[:, None] + noise * rng.standard_normal((loads.size, n))
    if eta is None:
        eff = loads[:, None] * vel / (0.2 * T0 * 1250 + loads[:, None] * vel + 400 * np.abs(vel))
    else:
        eff = np.asarray(eta, float)[:, None] + 0.0 * vel
    dims = ("load", "replicate")
    ds = xr.Dataset({"velocity": (dims, vel), "VB": (dims, vel / 1000.0),
                     "TB": (dims, np.broadcast_to(loads[:, None] / T0, vel.shape).copy()),
                     "efficiency": (dims, eff), "P_out": (dims, loads[:, None] * vel / 1000),
                     "P_in": (dims, loads[:, None] * vel / 1000 / np.where(eff > 0, eff, np.nan)),
                     "R_f": (dims, np.full(vel.shape, 0.97)), "slipped": (dims, np.zeros(vel.shape, np.int8))},
                    coords={"load": loads, "replicate": np.arange(n)})
    ds.attrs.update(_attrs("isotonic", condition, frequency_hz=f, loads_pN=loads.tolist()))
    return ds


def clamp_ds(condition, f, n=8, mean=240.0, seed=0):
    rng = np.random.default_rng(seed)
    ds = xr.Dataset({"isometric_force": (("replicate",), mean + rng.standard_normal(n))},
                    coords={"replicate": np.arange(n)})
    ds.attrs.update(_attrs("isometric", condition, frequency_hz=f))
    return ds


def twitch_ds(condition, n=8, t_peak=40.0, amp=20.0, drift=0.0, seed=0, stimulated=True, base=150.0):
    """Force = base + per-replicate slow drift + (a twitch bump peaking at
    t_peak if stimulated); the control shares the drift (same seeds)."""
    rng = np.random.default_rng(seed)
    t = np.arange(-50.0, 400.0, 1.0)
    slow = drift * rng.standard_normal((n, 1)) * np.sin(np.pi * (t + 50) / 450.0)[None, :]
    bump = np.where(t >= 0, amp * (t / t_peak) * np.exp(1 - t / t_peak), 0.0) if stimulated else 0 * t
    force = base + slow + bump[None, :]
    ds = xr.Dataset({"force": (("replicate", "time"), force)}, coords={"time": t, "replicate": np.arange(n)})
    ds.attrs.update(_attrs("twitch", condition, stimulated=stimulated))
    return ds


def write(tmp_path, name, ds):
    p = tmp_path / name
    io.write_netcdf(ds, p)
    return str(p)


def targets_doc(*targets, resamples=100):
    return {"bootstrap": {"resamples": resamples, "interval": 0.95}, "targets": list(targets)}


def _row(report, col, tid):
    return next(r for r in report["columns"][col]["rows"] if r.id == tid)


# ---- generic statistics ---------------------------------------------------------------------
def test_hill_fit_recovers_a_and_b():
    loads = np.linspace(10, 240, 12)
    v = B * (T0 - loads) / (loads + A)
    h = validation.hill_fit(loads, v)
    assert h["a"] == pytest.approx(A, rel=1e-4) and h["b"] == pytest.approx(B, rel=1e-4)
    assert h["T0"] == pytest.approx(T0, rel=1e-4) and h["Vmax"] == pytest.approx(B * T0 / A, rel=1e-4)
    assert h["a_over_T0"] == pytest.approx(A / T0, rel=1e-4)


def test_hill_fit_with_noise_within_its_scatter():
    rng = np.random.default_rng(3)
    loads = np.linspace(10, 240, 12)
    v = B * (T0 - loads) / (loads + A) + 3 * rng.standard_normal(loads.size)
    h = validation.hill_fit(loads, v)
    assert h["Vmax"] == pytest.approx(B * T0 / A, rel=0.05)
    # the same least-squares minimum as a general nonlinear solver
    from scipy.optimize import curve_fit
    (t0, a, b), _ = curve_fit(lambda T, t0, a, b: b * (t0 - T) / (T + a), loads, v, p0=(200, 40, 200))
    assert (h["T0"], h["a"], h["b"]) == pytest.approx((t0, a, b), rel=1e-5)


def test_paired_bootstrap_shares_indices():
    rng = np.random.default_rng(0)
    x = rng.standard_normal(50)
    # x - x resampled with shared indices is exactly 0; independent indices are not
    _, d = validation.boot_draws(lambda a, b: a.mean() - b.mean(), [x, x], rng, 50)
    assert np.all(d == 0)
    _, d = validation.boot_draws(lambda a, b: a.mean() - b.mean(), [x, x], rng, 50, tags=["a", "b"])
    assert np.std(d) > 0.05


def test_draws_without_spread_have_a_zero_sem():
    # a statistic on a grid (3/11 in every draw): std would leave ~1e-17
    draws = np.full(400, 3.0 / 11.0)
    assert np.std(draws, ddof=1) > 0.0  # the round-off this guards against
    sem, (lo, hi), undefined = validation.summarize_draws(3.0 / 11.0, draws, 64)
    assert sem == 0.0 and lo == hi == 3.0 / 11.0 and undefined == 0.0
    # with a spread (and a NaN draw left out) the sem is the draws' sd
    draws[:2] = (0.25, np.nan)
    sem, _, undefined = validation.summarize_draws(3.0 / 11.0, draws, 64)
    assert sem == float(np.std(draws[np.isfinite(draws)], ddof=1)) > 0.0
    assert undefined == pytest.approx(1 / 400)


def test_targets_file_passes_its_schema_and_bad_entries_fail():
    doc = validation.load_targets(TARGETS)
    ids = {t["id"] for t in doc["targets"]}
    for need in ("vb_peak_f20", "eta_peak_f40", "vvmax_peak_f100", "zero_velocity_load_f20", "clamp_force_f40",
                 "twitch_time_to_peak", "twitch_t50", "twitch_return", "resting_force"):
        assert need in ids


def test_targets_schema_rejects_a_bad_band(tmp_path):
    p = tmp_path / "t.yaml"
    p.write_text("targets:\n  - {id: x, label: x, statistic: clamp_force, unit: pN, paper: '1', where: w,"
                 " frequency: 40, band: {center: 1}}\n")
    with pytest.raises(ValueError, match=r"t.yaml: targets/0/band"):
        validation.load_targets(p)


def test_the_schema_statistic_enum_is_the_registry(tmp_path):
    """The targets schema's `statistic` names are the registered statistics:
    an unknown one fails, a newly registered one needs no schema edit."""
    assert validation.schema()["$defs"]["target"]["properties"]["statistic"]["enum"] == list(validation.STATISTICS)
    p = tmp_path / "t.yaml"
    p.write_text("targets:\n  - {id: x, label: x, statistic: clamp_twice, unit: pN, paper: '1', where: w,"
                 " frequency: 40}\n")
    with pytest.raises(ValueError, match=r"t.yaml: targets/0/statistic: 'clamp_twice' is not one of"):
        validation.load_targets(p)

    @validation.statistic("clamp_twice", point=True)
    def clamp_twice(t, roles):  # pragma: no cover (never evaluated)
        raise AssertionError

    try:
        assert validation.load_targets(p)["targets"][0]["statistic"] == "clamp_twice"
        assert "clamp_twice" in validation.POINT_STATISTICS
        with pytest.raises(ValueError, match="registered twice"):
            validation.statistic("clamp_twice")(clamp_twice)
    finally:
        del validation.STATISTICS["clamp_twice"]
        validation.POINT_STATISTICS.remove("clamp_twice")


def test_the_interval_rule_uses_the_coverage_it_is_given():
    """`decide: interval` leaves a row undecided when more draws are
    undefined than the interval's tails hold: (1 - coverage) / 2 of the
    targets file's coverage, not a module constant."""
    target = {"id": "x", "band": {"lo": 0.5, "hi": 1.5}, "decide": "interval"}
    est = {"value": 1.0, "interval": (0.9, 1.1), "undefined": 0.04, "n": 10}
    assert validation.score(target, est, coverage=0.95) == "not decided at n = 10"
    assert validation.score(target, est, coverage=0.9) == "pass"


def test_spec_from_id():
    assert validation.spec_from_id("vb_peak_f40")["frequency"] == 40.0
    assert validation.spec_from_id("twitch_t50")["metric"] == "t50"
    with pytest.raises(ValueError, match="unknown target id"):
        validation.spec_from_id("vb_peak_fx")


# ---- the report on synthetic files ----------------------------------------------------------
@pytest.fixture
def fv_files(tmp_path):
    out = []
    for cond, shift in (("setA", 0.0), ("setB", 20.0)):
        for f in (40.0, 100.0):
            out.append(write(tmp_path, f"fv_{cond}_{f:g}.nc", fv_ds(cond, f, v=B * (T0 + shift - LOADS) / (LOADS + A))))
        out.append(write(tmp_path, f"iso_{cond}.nc", clamp_ds(cond, 40.0)))
    return out


ZVL = {"id": "zero_velocity_load_f40", "label": "zvl 40", "statistic": "zero_velocity_load", "frequency": 40,
       "role": "base", "unit": "pN", "paper": "≈ 255", "where": "Fig. 3a", "band": {"center": 255, "rel": 0.15}}


def test_renamed_conditions_give_the_same_report(tmp_path, fv_files):
    doc = targets_doc(ZVL, validation.spec_from_id("vvmax_peak_f40") | {"label": "vv", "paper": "", "where": ""})
    r1 = validation.build(fv_files, doc, {"paper": {"base": "setA"}, "reference": {"base": "setB"}}, seed=3)
    # the same files under other condition names
    renamed = []
    for p in fv_files:
        ds = io.read_netcdf(p)
        ds.attrs["condition"] = {"setA": "alpha", "setB": "beta"}[ds.attrs["condition"]]
        renamed.append(write(tmp_path, "r_" + Path(p).name, ds))
    r2 = validation.build(renamed, doc, {"paper": {"base": "alpha"}, "reference": {"base": "beta"}}, seed=3)
    for col in ("paper", "reference"):
        for a, b in zip(r1["columns"][col]["rows"], r2["columns"][col]["rows"]):
            assert (a.value, a.sem, a.status) == (b.value, b.sem, b.status)
    z = _row(r1, "paper", "zero_velocity_load_f40")
    assert z.value == pytest.approx(T0, abs=3) and z.bound == ""   # bracketed by the 240 and 260 pN loads
    assert "length-clamp force" in z.note
    z = _row(r1, "reference", "zero_velocity_load_f40")          # stall at 270 pN, beyond the grid
    assert (z.value, z.bound) == (260.0, "lower")
    md = validation.to_markdown(r1)
    assert "| paper | paper status | reference | reference status |" in md


def test_unbracketed_zero_velocity_load_is_marked_lower_bound(tmp_path):
    # every load still shortens: the zero-velocity load is only >= the largest load
    p = write(tmp_path, "fv.nc", fv_ds("c", 40.0, loads=[20, 50, 100, 150], noise=1.0))
    rep = validation.build([p], targets_doc(ZVL | {"band": {"center": 160, "rel": 0.15}}), {"paper": {"base": "c"}})
    row = _row(rep, "paper", "zero_velocity_load_f40")
    assert row.bound == "lower" and row.value == 150.0
    assert row.status == "not decided (lower bound)"
    assert "≥ 150.0 pN, not bracketed" in validation.to_markdown(rep)
    # a lower bound above the band's top is a decided miss
    rep = validation.build([p], targets_doc(ZVL | {"band": {"center": 100, "rel": 0.15}}), {"paper": {"base": "c"}})
    assert _row(rep, "paper", "zero_velocity_load_f40").status == "miss"


def test_one_replicate_gives_na_sem(tmp_path):
    p = write(tmp_path, "iso.nc", clamp_ds("c", 40.0, n=1))
    t = {"id": "clamp_force_f40", "label": "clamp", "statistic": "clamp_force", "frequency": 40, "role": "base",
         "unit": "pN", "paper": "", "where": ""}
    rep = validation.build([p], targets_doc(t), {"paper": {"base": "c"}})
    row = _row(rep, "paper", "clamp_force_f40")
    assert math.isnan(row.sem) and row.n == 1
    assert "240.0 ± n/a" in validation.to_markdown(rep) or " ± n/a |" in validation.to_markdown(rep)
    assert json.loads(validation.to_json(rep))["columns"]["paper"]["rows"][0]["sem"] is None


def test_ignored_inputs_are_listed(tmp_path, fv_files):
    stray = write(tmp_path, "stray.nc", clamp_ds("unused_condition", 40.0))
    other = xr.Dataset({"V": (("time",), np.zeros(3))}, coords={"time": np.arange(3.0)})
    other.attrs["protocol"] = json.dumps({"kind": "excitation", "frequency_hz": 40})
    exc = write(tmp_path, "exc.nc", other)
    rep = validation.build(fv_files + [stray, exc], targets_doc(ZVL), {"paper": {"base": "setA"}})
    ignored = {Path(x["file"]).name: x["reason"] for x in rep["ignored"]}
    assert "stray.nc" in ignored and "unused_condition" in ignored["stray.nc"]
    assert "'excitation' is not read" in ignored["exc.nc"]
    assert any(Path(k).name.startswith("fv_setB") for k in ignored)
    md = validation.to_markdown(rep)
    assert "## Ignored inputs" in md and "stray.nc" in md


def test_missing_role_is_not_run(tmp_path, fv_files):
    t = ZVL | {"id": "x", "role": "phosphate"}
    rep = validation.build(fv_files, targets_doc(t), {"paper": {"base": "setA"}})
    row = _row(rep, "paper", "x")
    assert row.status == "not run" and "phosphate" in row.note


def test_vb_and_vvmax_readings(tmp_path):
    p = write(tmp_path, "fv.nc", fv_ds("c", 40.0, loads=np.linspace(20, 240, 10), noise=0.5))
    doc = targets_doc(*(validation.spec_from_id(i) | {"label": i, "paper": "", "where": "",
                                                     "band": {"center": 0.25, "abs": 0.1}}
                        for i in ("vb_peak_f40", "vvmax_peak_f40", "eta_peak_f40")))
    rep = validation.build([p], doc, {"paper": {"base": "c"}})
    vb, vv = _row(rep, "paper", "vb_peak_f40"), _row(rep, "paper", "vvmax_peak_f40")
    # same peak velocity, two normalisations: VB = v/1000, v/Vmax with Vmax = 1250 (Hill)
    assert vv.value == pytest.approx(vb.value * 1000.0 / 1250.0, rel=0.02)
    assert "Hill fit" in vv.note and "both readings" in validation.to_markdown(rep)


# ---- twitch: the interval rule and the paired control --------------------------------------
TWITCH = {"id": "twitch_time_to_peak", "label": "ttp", "statistic": "twitch", "metric": "time_to_peak",
          "role": "base", "unit": "ms", "paper": "≈ 42", "where": "Fig. S1a", "band": {"center": 42, "rel": 0.2},
          "decide": "interval", "known_miss": "docs/twitch-study.md"}


def test_twitch_interval_rule(tmp_path):
    cols = {"paper": {"base": "c"}}
    clean = write(tmp_path, "tw.nc", twitch_ds("c", n=20, t_peak=40.0, drift=0.0))
    assert _row(validation.build([clean], targets_doc(TWITCH), cols), "paper", "twitch_time_to_peak").status == "pass"
    far = write(tmp_path, "tw2.nc", twitch_ds("c", n=20, t_peak=80.0, drift=0.0))
    row = _row(validation.build([far], targets_doc(TWITCH), cols), "paper", "twitch_time_to_peak")
    assert row.status == "miss (known)" and "docs/twitch-study.md" in row.note
    # slow replicate-level drift as large as the bump: the interval straddles the band
    noisy = write(tmp_path, "tw3.nc", twitch_ds("c", n=6, t_peak=42.0, amp=5.0, drift=30.0, seed=2))
    row = _row(validation.build([noisy], targets_doc(TWITCH), cols), "paper", "twitch_time_to_peak")
    assert row.status == "not decided at n = 6"


def test_paired_control_removes_shared_drift(tmp_path):
    stim = write(tmp_path, "tw.nc", twitch_ds("c", n=30, t_peak=42.0, amp=5.0, drift=30.0, seed=2))
    ctrl = write(tmp_path, "tw0.nc", twitch_ds("c", n=30, t_peak=42.0, amp=5.0, drift=30.0, seed=2,
                                               stimulated=False))
    paired = TWITCH | {"id": "p", "paired_control": True}
    rep = validation.build([stim, ctrl], targets_doc(TWITCH, paired, resamples=200), {"paper": {"base": "c"}})
    plain, pr = _row(rep, "paper", "twitch_time_to_peak"), _row(rep, "paper", "p")
    assert pr.value == 42.0 and pr.sem == 0.0 and pr.status == "pass"
    assert plain.sem > 0


@pytest.mark.parametrize("kind", ["twitch_control", "twitch"])
def test_a_control_file_of_either_form_reads_as_the_control(tmp_path, kind):
    """The control is its own kind on disk (twitch_control); files written
    before say kind twitch with stimulated false, and read the same."""
    stim = write(tmp_path, "tw.nc", twitch_ds("c", n=30, t_peak=42.0, amp=5.0, drift=30.0, seed=2))
    c = twitch_ds("c", n=30, t_peak=42.0, amp=5.0, drift=30.0, seed=2, stimulated=False)
    c.attrs["protocol"] = json.dumps(json.loads(c.attrs["protocol"]) | {"kind": kind})
    ctrl = write(tmp_path, "tw0.nc", c)
    paired = TWITCH | {"id": "p", "paired_control": True}
    rep = validation.build([stim, ctrl], targets_doc(paired, resamples=50), {"paper": {"base": "c"}})
    row = _row(rep, "paper", "p")
    assert row.value == 42.0 and row.sem == 0.0 and ctrl in row.extra["inputs"]
    with xr.open_dataset(ctrl) as ds:
        assert ds.attrs["title"] == "myofiber twitch ensemble, no-stimulus control, condition c"


def test_paired_control_with_other_seeds_is_an_error(tmp_path):
    stim = write(tmp_path, "tw.nc", twitch_ds("c", n=5))
    c = twitch_ds("c", n=5, stimulated=False)
    c.attrs["seeds"] = json.dumps({"base_seed": 99})
    ctrl = write(tmp_path, "tw0.nc", c)
    with pytest.raises(ValueError, match="not the same seeds"):
        validation.build([stim, ctrl], targets_doc(TWITCH | {"paired_control": True}), {"paper": {"base": "c"}})


# ---- the CLI ---------------------------------------------------------------------------------
def test_cli_validate_writes_both_and_lists_columns(tmp_path, fv_files, capsys):
    md, js = tmp_path / "r.md", tmp_path / "r.json"
    cols = json.dumps({"paper": {"base": "setA"}, "reference": {"base": "setB"}})
    assert cli.main(["validate", *fv_files, "--targets", str(TARGETS), "--columns", cols, "--seed", "1",
                     "--out-md", str(md), "--out-json", str(js)]) == 0
    doc = json.loads(js.read_text())
    assert set(doc["columns"]) == {"paper", "reference"} and "provenance" in doc
    assert "| zero_velocity_load_f40 |" not in md.read_text()  # rows are labelled, ids in the JSON
    row = next(r for r in doc["columns"]["paper"]["rows"] if r["id"] == "twitch_t50")
    assert row["status"] == "not run"


@pytest.mark.parametrize("cols, msg", [("{", "--columns is not valid JSON"),
                                       ('{"paper": "baseline"}', "column 'paper' must map roles")])
def test_cli_validate_bad_columns(tmp_path, fv_files, capsys, cols, msg):
    out = tmp_path / "r.md"
    assert cli.main(["validate", *fv_files, "--targets", str(TARGETS), "--columns", cols,
                     "--out-md", str(out)]) == 2
    err = capsys.readouterr().err
    assert msg in err and "Traceback" not in err and not out.exists()


def test_cli_validate_file_from_the_wrong_step(tmp_path, capsys):
    ds = fv_ds("c", 40.0).drop_vars("velocity")
    p = write(tmp_path, "bad.nc", ds)
    assert cli.main(["validate", p, "--targets", str(TARGETS), "--columns", '{"paper": {"base": "c"}}']) == 2
    assert "bad.nc: a isotonic file without velocity" in capsys.readouterr().err


def test_paired_control_under_its_own_role(tmp_path):
    # the control written under a condition of its own, mapped by the role twitch_control
    stim = write(tmp_path, "tw.nc", twitch_ds("c", n=10, t_peak=42.0, amp=5.0, drift=30.0, seed=4))
    ctrl = write(tmp_path, "tw0.nc", twitch_ds("c_nostim", n=10, t_peak=42.0, amp=5.0, drift=30.0, seed=4,
                                               stimulated=False))
    paired = TWITCH | {"id": "p", "paired_control": True}
    rep = validation.build([stim, ctrl], targets_doc(paired, resamples=50),
                           {"paper": {"base": "c", "twitch_control": "c_nostim"}})
    row = _row(rep, "paper", "p")
    assert row.value == 42.0 and row.status == "pass" and str(ctrl) in row.extra["inputs"]


@pytest.mark.parametrize("content", [None, b"not a netcdf file"])
def test_cli_validate_missing_or_broken_file(tmp_path, capsys, content):
    p = tmp_path / "x.nc"
    if content is not None:
        p.write_bytes(content)
    out = tmp_path / "r.json"
    assert cli.main(["validate", str(p), "--targets", str(TARGETS), "--columns", '{"paper": {"base": "c"}}',
                     "--out-json", str(out)]) == 2
    err = capsys.readouterr().err
    assert "x.nc: cannot read it as NetCDF" in err and "Traceback" not in err and not out.exists()


def _spec(tid, **kw):
    return {"id": tid, "label": tid, "unit": "1", "paper": "", "where": "", "role": "base"} | kw


def test_motor_unit_ratio_and_its_bound(tmp_path):
    loads = np.array([50.0, 100, 150, 200, 240, 260])
    f40 = write(tmp_path, "a.nc", fv_ds("c", 40.0, loads=loads, v=B * (200 - loads) / (loads + A), noise=0.0))
    # 100 Hz: still shortening at the largest load -> T1 is a lower bound, the ratio an upper bound
    f100 = write(tmp_path, "b.nc", fv_ds("c", 100.0, loads=loads, v=B * (300 - loads) / (loads + A), noise=0.0))
    t = _spec("mu", statistic="motor_unit", fibres=50, frequency=40, t1={"frequency": 100, "scale": 100},
              band={"center": 0.45, "rel": 0.2})
    rep = validation.build([f40, f100], targets_doc(t), {"paper": {"base": "c"}})
    row = _row(rep, "paper", "mu")
    assert row.value == pytest.approx(50 * 200 / (100 * 260)) and row.bound == "upper"
    assert row.status == "not decided (upper bound)"          # 0.385 <= the band's top: undecided
    assert "≤ 0.385, not bracketed" in validation.to_markdown(rep)


def test_power_ratio_reads_the_load_at_tb(tmp_path):
    loads = np.array([50.0, 100, 150])                        # TB 0.2, 0.4, 0.6
    a = write(tmp_path, "a.nc", fv_ds("c", 80.0, loads=loads, v=[600, 400, 200], noise=0.0))
    b = write(tmp_path, "b.nc", fv_ds("c", 40.0, loads=loads, v=[500, 200, 100], noise=0.0))
    doc = targets_doc(_spec("r", statistic="power_ratio", frequencies=[80, 40], tb=0.4, band={"center": 1.74, "rel": 0.15}),
                      _spec("r2", statistic="power_ratio", frequencies=[80, 40], tb=0.08))
    rep = validation.build([a, b], doc, {"paper": {"base": "c"}})
    assert _row(rep, "paper", "r").value == pytest.approx(2.0) and _row(rep, "paper", "r").status == "pass"
    r2 = _row(rep, "paper", "r2")
    assert r2.status == "not run" and "not on the load grid" in r2.note


def test_efficiency_gap_and_check_rows(tmp_path):
    v = B * (T0 - LOADS) / (LOADS + A)
    fs = {20.0: 0.20, 60.0: 0.30, 100.0: 0.31}
    files = [write(tmp_path, f"f{f:g}.nc", fv_ds("c", f, v=v, noise=0.0, eta=peak * (1 - ((v - 600) / 800) ** 2)))
             for f, peak in fs.items()]
    doc = targets_doc(_spec("gap", statistic="efficiency_gap", frequencies=[100, 60], band={"hi": 0.05}),
                      _spec("evf", statistic="efficiency_vs_frequency", plateau_from=60, tolerance=0.03, check="x"),
                      _spec("fenn", statistic="fenn", check="x"))
    rep = validation.build(files, doc, {"paper": {"base": "c"}})
    gap = _row(rep, "paper", "gap")
    assert gap.value == pytest.approx(0.01, abs=2e-3) and gap.status == "pass"
    evf = _row(rep, "paper", "evf")
    assert evf.status == "pass" and evf.value == pytest.approx(0.11, abs=3e-3)
    # one frequency only: the check cannot be made
    rep = validation.build(files[:1], doc, {"paper": {"base": "c"}})
    assert _row(rep, "paper", "fenn").status == "not run"


def test_cli_validate_output_is_a_directory(tmp_path, fv_files, capsys):
    assert cli.main(["validate", *fv_files, "--targets", str(TARGETS), "--columns", '{"paper": {"base": "setA"}}',
                     "--out-md", str(tmp_path)]) == 2
    assert f"--out-md {tmp_path}: is a directory" in capsys.readouterr().err


def test_known_miss_pointers_exist():
    for t in validation.load_targets(TARGETS)["targets"]:
        if "known_miss" in t:
            assert (ROOT / t["known_miss"]).is_file(), (t["id"], t["known_miss"])


def test_validation_code_names_no_condition():
    """Roles come through --columns: no configured condition name is a
    string literal of the validation package."""
    import ast

    import yaml

    conditions = set(yaml.safe_load((ROOT / "config" / "config.yaml").read_text())["conditions"])
    files = sorted((ROOT / "src" / "myofiber" / "validation").glob("*.py"))
    assert len(files) >= 5
    for f in files:
        tree = ast.parse(f.read_text())
        # keys read from another module's records (e.g. the twitch metric "baseline") are not names it gives
        keys = {id(n.slice) for n in ast.walk(tree) if isinstance(n, ast.Subscript)}
        literals = {n.value for n in ast.walk(tree)
                    if isinstance(n, ast.Constant) and isinstance(n.value, str) and id(n) not in keys}
        assert not conditions & literals, f.name


def test_power_ratio_on_files_the_cli_writes(tmp_path):
    """Regression: TB is a coordinate on `load` in the files the CLI writes
    (CF), not a per-replicate variable; the power-ratio target must read it
    (it raised IndexError on the full run's files)."""
    import json

    from myofiber import cli

    files = []
    for f in (40, 80):
        out = tmp_path / f"f{f}.nc"
        assert cli.main(["isotonic", "--frequency", str(f), "--load-pN", "20", "50", "--replicates", "2",
                         "--seed", "3", "--condition", "setA", "--out", str(out)]) == 0
        files.append(str(out))
    js = tmp_path / "r.json"
    assert cli.main(["validate", *files, "--targets", str(TARGETS), "--columns", '{"paper": {"base": "setA"}}',
                     "--out-json", str(js)]) == 0
    rows = {r["id"]: r for r in json.loads(js.read_text())["columns"]["paper"]["rows"]}
    row = rows["power_ratio_tb0.2"]
    assert row["status"] != "not run" and math.isfinite(row["value"]) and row["value"] > 0


def test_the_bootstraps_nanmean_gives_numpys_numbers_bit_for_bit_and_nan_without_a_warning():
    import warnings

    from myofiber.validation.bootstrap import _nanmean

    rng = np.random.default_rng(3)
    for shape in [(7,), (3, 12), (2, 4, 33)]:
        a = rng.normal(100.0, 30.0, shape)
        b = a.copy()
        b.flat[::5] = np.nan
        for x in (a, b, a[..., rng.integers(0, shape[-1], shape[-1])], a.T, a[..., ::2], b.T):
            assert np.array_equal(_nanmean(x), np.nanmean(x, axis=-1), equal_nan=True)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert np.isnan(_nanmean(np.full(4, np.nan)))
        assert _nanmean(np.arange(4)) == 1.5  # integers take numpy's own path
