"""The global sensitivity study (morris.py): the schema's
outputs, SALib's units, the noise floor, `significant`, the claim's
robustness, the factor recipes and bad input.  The analysis is tested on
synthetic outputs (a real Morris run of the stochastic model takes many
minutes; the quick profile runs one in CI)."""

import json
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from myofiber import morris as S
from myofiber import validation as V

ROOT = Path(__file__).resolve().parents[1]
FACTORS = [{"param": "a", "scale": [0.5, 1.5]}, {"param": "b", "scale": [0.8, 1.2]},
           {"overlay": "rule"}, {"param": "dummy", "scale": [0.7, 1.3]}]


def test_schema_output_enum_is_derived_from_the_validation_targets(tmp_path):
    targets = V.load_targets(ROOT / "config" / "validation_targets.yaml")
    enum = S.schema(targets)["properties"]["outputs"]["propertyNames"]["enum"]
    assert {"vvmax_peak_f20", "eta_peak_f40", "clamp_force_f40", "vvmax_spread", "claim_holds"} <= set(enum)
    # a target of another role (the 20 mM Pi condition) is not a point's output
    assert "peak_efficiency_pi20" not in enum and "twitch_t50" not in enum
    # a new target is one entry of the targets file: it becomes an output the schema accepts
    doc = yaml.safe_load((ROOT / "config" / "validation_targets.yaml").read_text())
    doc["targets"].append({"id": "clamp_force_f60", "label": "clamp at 60 Hz", "statistic": "clamp_force",
                           "unit": "pN", "paper": "-", "where": "-", "frequency": 60})
    (tmp_path / "t.yaml").write_text(yaml.safe_dump(doc))
    more = V.load_targets(tmp_path / "t.yaml")
    assert S.output_ids(more) == S.output_ids(targets)[:-2] + ["clamp_force_f60"] + list(S.DERIVED)
    names = S.schema(more)["properties"]["outputs"]["propertyNames"]["enum"]
    assert "clamp_force_f60" in names and "clamp_force_f60" not in enum


def _synthetic(X, rng, noise):
    """Outputs of a fake model on the unit levels: v/Vmax at three
    frequencies moved by `a` and by the overlay `rule`, the peak efficiency
    by `b`; `dummy` moves nothing.  Each point gets independent noise."""
    a, b, rule = X[:, 0], X[:, 1], (X[:, 2] >= S.THRESHOLD).astype(float)
    n = len(X)
    vv = [0.22 + 0.10 * a + 0.25 * rule + df + noise * rng.standard_normal(n) for df in (0.0, 0.02, 0.04)]
    out = {f"vvmax_peak_f{f}": v for f, v in zip((20, 40, 100), vv)}
    out["eta_peak_f40"] = 0.3 + 0.15 * b + noise * rng.standard_normal(n)
    claims = [S.claim([v[i] for v in vv]) for i in range(n)]
    out["vvmax_spread"] = np.array([c[0] for c in claims])
    out["claim_holds"] = np.array([c[1] for c in claims])
    return out, [c[2] for c in claims]


def test_a_factor_no_output_reads_is_not_significant_and_a_real_one_is():
    X = S.design(FACTORS, 12, 4, seed=3)
    rng = np.random.default_rng(7)
    Y, _ = _synthetic(X, rng, noise=0.02)
    base_u = np.full((10, len(FACTORS)), 0.5)
    base_u[:, 2] = 0.0  # the set's own point: the overlay off
    B, _ = _synthetic(base_u, rng, noise=0.02)
    # stand-ins for each point's bootstrap over replicates: its value plus noise of the same size
    D = {k: v[:, None] + 0.02 * rng.standard_normal((len(v), 100)) for k, v in Y.items()}
    D["claim_holds"] = np.repeat(Y["claim_holds"][:, None], 100, axis=1)
    res = S.analyze(FACTORS, X, {k: list(v) for k, v in Y.items()}, {k: list(v) for k, v in B.items()}, 4,
                    n_boot=500, seed=1, draws=D)
    for oid, e in res["outputs"].items():
        assert e["factors"]["dummy"]["significant"] is False, oid
        assert e["factors"]["dummy"]["mu_star"] > 0  # noise alone gives effects: the floor is what hides them
    assert res["outputs"]["vvmax_peak_f40"]["factors"]["rule"]["significant"]
    assert res["outputs"]["vvmax_peak_f40"]["factors"]["a"]["significant"]
    assert res["outputs"]["eta_peak_f40"]["factors"]["b"]["significant"]
    assert not res["outputs"]["eta_peak_f40"]["factors"]["a"]["significant"]


def test_noise_that_grows_over_the_region_is_caught_by_the_floors_of_each_factors_steps():
    # no factor has an effect; the noise grows with `a` and the set's own point sits where it is smallest
    X = S.design(FACTORS, 10, 4, seed=11)
    rng = np.random.default_rng(2)
    sd = 0.005 + 0.08 * X[:, 0]
    y = 0.3 + sd * rng.standard_normal(len(X))
    Y = {"eta_peak_f40": list(y)}
    B = {"eta_peak_f40": list(0.3 + 0.005 * rng.standard_normal(10))}
    D = {"eta_peak_f40": y[:, None] + sd[:, None] * rng.standard_normal((len(X), 200))}
    only_repeats = S.analyze(FACTORS, X, Y, B, 4, n_boot=300, seed=1)["outputs"]["eta_peak_f40"]["factors"]
    both = S.analyze(FACTORS, X, Y, B, 4, n_boot=300, seed=1, draws=D)["outputs"]["eta_peak_f40"]["factors"]
    assert any(f["significant"] for f in only_repeats.values())  # the repeats' floor alone is fooled
    assert not any(f["significant"] for f in both.values())
    assert both["a"]["step_floor"] > 5 * S.noise_floor(B["eta_peak_f40"], 10, 2 / 3, rng, 300, 0.95)[0]


def test_mu_star_is_the_effect_per_unit_range_so_the_floor_shares_its_units():
    X = S.design(FACTORS, 4, 4, seed=0)
    Y = {"eta_peak_f40": list(0.3 * X[:, 0] - 0.1 * X[:, 1])}
    zero = {"eta_peak_f40": [0.0, 0.0]}
    res = S.analyze(FACTORS, X, Y, zero, 4, n_boot=50)
    f = res["outputs"]["eta_peak_f40"]["factors"]
    assert f["a"]["mu_star"] == pytest.approx(0.3) and f["b"]["mu_star"] == pytest.approx(0.1)
    assert f["dummy"]["mu_star"] == pytest.approx(0.0, abs=1e-12)
    assert res["outputs"]["eta_peak_f40"]["noise"]["floor"] == 0.0
    assert f["a"]["significant"] and not f["dummy"]["significant"]


def test_noise_floor_median_matches_the_analytic_null():
    # |difference of two N(0, s^2)| has mean 2 s / sqrt(pi); mu* averages n of them
    s, delta = 0.05, 2 / 3
    base = np.random.default_rng(0).normal(1.0, s, 4000)
    draws = []
    for seed in range(3):
        floor_50, sd = S.noise_floor(base, 400, delta, np.random.default_rng(seed), 200, 0.5)
        draws.append(floor_50)
    assert np.mean(draws) == pytest.approx(2 * s / math.sqrt(math.pi) / delta, rel=0.03)
    assert sd == pytest.approx(s, rel=0.05)
    assert math.isnan(S.noise_floor([1.0], 5, delta, np.random.default_rng(0), 10, 0.95)[0])


def test_robustness_counts_flips_per_factor_and_gives_the_wilson_interval():
    X = S.design(FACTORS, 6, 4, seed=5)
    holds = list((X[:, 2] >= S.THRESHOLD).astype(float))
    rob = S.robustness(FACTORS, X, holds, [{} for _ in holds])
    assert rob["flips"]["rule"]["flips"] == rob["flips"]["rule"]["steps"] == 6  # every step of 2/3 flips it
    assert all(rob["flips"][n]["flips"] == 0 for n in ("a", "b", "dummy"))
    k, n = int(sum(holds)), len(holds)
    p, z = k / n, 1.959963984540054
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    assert rob["fraction"] == pytest.approx(p)
    assert rob["ci"] == pytest.approx([centre - half, centre + half], rel=1e-6)


def test_claim_band_and_spread():
    assert S.claim([0.25, 0.3, 0.32])[1] == 1.0
    assert S.claim([0.27, 0.3, 0.36])[2] == {"band": True, "spread": False, "at_bound": False}
    assert S.claim([0.16, 0.30, 0.34])[2] == {"band": False, "spread": True, "at_bound": False}
    assert math.isnan(S.claim([0.25, math.nan])[1])
    # every reason claim() gives is counted per set, and the schema requires each count
    assert tuple(S.claim([0.1, 0.3, 0.5])[2]) == S.FAIL_REASONS
    schema = json.loads((ROOT / "src" / "myofiber" / "schemas" / "morris.schema.json").read_text())
    assert schema["properties"]["claim"]["properties"]["fails"]["required"] == list(S.FAIL_REASONS)


def test_a_failure_resting_on_a_peak_at_the_end_of_the_load_grid_is_marked_and_counted():
    assert S.claim([0.05, 0.3, 0.32], ["lower", "", ""])[2]["at_bound"]
    assert not S.claim([0.25, 0.3, 0.32], ["lower", "", ""])[2]["at_bound"]  # holds: nothing to mark
    assert not S.claim([0.05, 0.3, 0.32], ["", "", ""])[2]["at_bound"]
    X = S.design(FACTORS, 2, 4, seed=5)
    fails = [S.claim([0.05, 0.3, 0.3], ["lower" if i % 3 == 0 else "", "", ""])[2] for i in range(len(X))]
    rob = S.robustness(FACTORS, X, [0.0] * len(X), fails)
    assert rob["fails"] == {"band": len(X), "spread": len(X), "at_bound": len(range(0, len(X), 3))}


def test_overlay_off_means_its_paper_values_around_the_reference_set():
    from myofiber.params import resolve

    off = {"ref_full_stroke": S.off_settings("ref_full_stroke")}
    assert off["ref_full_stroke"] == {"full_stroke_pi_rupture_only": "false"}
    factors = [{"param": "kPi", "scale": [0.7, 1.3]}, {"overlay": "ref_full_stroke"}]
    lo = S.point_recipe(factors, [1 / 3, 1 / 3], off)
    hi = S.point_recipe(factors, [1.0, 2 / 3], off)
    assert lo == {"overlays": [], "overrides": ["kPi*=0.9", "full_stroke_pi_rupture_only=false"]}
    assert hi == {"overlays": ["ref_full_stroke"], "overrides": ["kPi*=1.3"]}
    ref = resolve("reference")
    ps = resolve("reference", lo["overlays"], lo["overrides"])
    assert ps["full_stroke_pi_rupture_only"] is False and ref["full_stroke_pi_rupture_only"] is True
    assert ps["kPi"] == pytest.approx(0.9 * ref["kPi"])


def test_point_seeds_are_distinct_and_reproducible():
    seeds = [S.point_seed(20260101, i) for i in range(200)]
    assert len(set(seeds)) == 200 and seeds == [S.point_seed(20260101, i) for i in range(200)]


@pytest.mark.parametrize("factors, needle", [
    ([{"param": "q", "scale": [1.2, 0.8]}, {"overlay": "ref_k10"}], "0 < lo < hi"),
    ([{"param": "q", "scale": [0.8, 1.2], "overlay": "ref_k10"}, {"overlay": "ref_k10"}], "exactly one"),
    ([{"param": "q", "scale": [0.8, 1.2]}, {"param": "q", "scale": [0.9, 1.1]}], "twice"),
    ([{"param": "q", "scale": [0.8, 1.2]}, {"overlay": "ref_k10", "range": 1}], "unknown key"),
])
def test_bad_factors_are_named(factors, needle):
    with pytest.raises(ValueError, match=needle):
        S.check_factors(factors)


def test_config_schema_checks_the_study(tmp_path):
    from snakemake.utils import validate

    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    schema = str(ROOT / "workflow" / "schemas" / "config.schema.yaml")
    validate(json.loads(json.dumps(cfg)), schema)
    g = cfg["studies"]["global_sensitivity"]
    targets = V.load_targets(ROOT / "config" / "validation_targets.yaml")
    S.check_factors(g["factors"])
    assert S.required_files(g["outputs"], targets, g["frequencies"])[1] == [40.0]  # clamp_force_f40
    for bad in ({"levels": 3}, {"trajectories": 1}, {"factors": [{"overlay": "nosuch"}, {"overlay": "ref_k10"}]}):
        c = json.loads(json.dumps(cfg))
        c["studies"]["global_sensitivity"].update(bad)
        with pytest.raises(Exception):
            validate(c, schema)
    with pytest.raises(ValueError, match="needs F-V curves at"):
        S.required_files(["vvmax_peak_f20"], targets, [40])
    with pytest.raises(ValueError, match="not a target a sample point can give"):
        S.required_files(["twitch_t50"], targets, [40])


def test_cli_rejects_bad_factors_with_one_line(tmp_path, capsys):
    from myofiber.cli import main

    out = tmp_path / "m.json"
    rc = main(["morris", str(tmp_path / "x.nc"), "--set-name", "baseline", "--factors", '[{"param": "q"}]',
               "--trajectories", "2", "--seed", "1", "--repeats", "2", "--outputs", "eta_peak_f40",
               "--frequencies", "40", "--targets", str(ROOT / "config" / "validation_targets.yaml"),
               "--out-json", str(out), "--out-md", str(tmp_path / "m.md")])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and "factors" in err and len(err.splitlines()) == 1 and not out.exists()


def test_unknown_factor_parameter_stops_the_dag(tmp_path):
    from test_workflow import _edit, _fails_naming, _project_copy

    proj = _project_copy(tmp_path)
    _edit(proj, lambda c: c["studies"]["global_sensitivity"]["factors"].append({"param": "nosuch", "scale": [0.5, 2]}))
    _fails_naming(proj, "studies.global_sensitivity.factors", "nosuch")


def _fv_file(path, cond, seed, freq, vmax, rng, n=6):
    """A stand-in F-V file: Hill curve (a/T0 = 0.25) and an efficiency
    peaked at v/Vmax = 0.3, with replicate noise."""
    import xarray as xr

    loads = np.array([10.0, 20, 30, 50, 75, 110, 150, 200, 240])
    x = (250 - loads) / (loads + 62.5) * 0.25  # v / Vmax of Hill's equation
    v = vmax * x[:, None] * (1 + 0.02 * rng.standard_normal((loads.size, n)))
    eta = 0.3 * np.exp(-((v / vmax - 0.3) / 0.25) ** 2)
    ds = xr.Dataset({"velocity": (("load", "replicate"), v), "VB": (("load", "replicate"), v / 1000),
                     "efficiency": (("load", "replicate"), eta), "P_out": (("load", "replicate"), v * loads[:, None]),
                     "P_in": (("load", "replicate"), v * loads[:, None] / eta), "R_f": (("load", "replicate"), 0 * v),
                     "slipped": (("load", "replicate"), np.zeros_like(v, dtype="i1"))},
                    coords={"load": loads, "TB": ("load", loads / 250)})
    ds.attrs.update(protocol=json.dumps({"kind": "isotonic", "frequency_hz": freq}), condition=cond,
                    seeds=json.dumps({"base_seed": seed}))
    ds.to_netcdf(path, engine="netcdf4")


def test_build_from_files_gives_a_document_that_passes_its_schema(tmp_path):
    """The whole analysis from (stand-in) point files: the peak through the
    statistics of myofiber.validation, SALib, both floors, the claim, the schema."""
    targets = V.load_targets(ROOT / "config" / "validation_targets.yaml")
    factors = [{"param": "kPi", "scale": [0.7, 1.3]}, {"param": "tetanus_frequency", "scale": [0.7, 1.3]}]
    X = S.design(factors, 3, 4, seed=9)
    names = S.point_names(len(X), 3)
    rng = np.random.default_rng(4)
    paths = []
    for i, p in enumerate(names):
        u = X[i, 0] if i < len(X) else 0.5
        for f in (40, 100):
            paths.append(tmp_path / f"{p}_f{f}.nc")
            _fv_file(paths[-1], S.condition_name("s", p), S.point_seed(9, i), f, 1500 + 1000 * u, rng)
    outputs = ["vvmax_peak_f40", "eta_peak_f40", "hill_vmax_f100"]
    doc = S.build(paths, "s", factors, 3, 4, 9, 3, outputs, [40, 100], targets, n_boot=200, point_boot=30)
    S.validate_document(json.loads(S.to_json(doc, targets)), targets)
    # an output the targets file does not give fails the schema
    bad = json.loads(S.to_json(doc))
    bad["outputs"]["no_such_target"] = bad["outputs"]["vvmax_peak_f40"]
    with pytest.raises(ValueError, match="no_such_target"):
        S.validate_document(bad, targets)
    assert set(doc["outputs"]) == set(outputs) | {"vvmax_spread", "claim_holds"}
    for e in doc["outputs"].values():
        assert set(e["factors"]) == {"kPi", "tetanus_frequency"}
        assert {"mu_star", "mu_star_conf", "sigma", "significant"} <= set(e["factors"]["kPi"])
    vmax = doc["outputs"]["hill_vmax_f100"]["factors"]
    assert vmax["kPi"]["significant"] and vmax["kPi"]["mu_star"] == pytest.approx(1000, rel=0.1)
    assert not any(e["factors"]["tetanus_frequency"]["significant"] for e in doc["outputs"].values())
    assert doc["points"][0]["outputs"]["vvmax_peak_f40"]["value"] == pytest.approx(0.3, abs=0.05)
    assert doc["claim"]["holds"] == doc["claim"]["points"] == len(X) and doc["claim"]["ci"][1] == 1.0
    md = S.to_markdown(doc)
    assert "## `hill_vmax_f100` (nm/s)" in md
    assert f"holds in {doc['claim']['base_repeats_holding'][0]} of 3 repeats" in md and "{" not in md.split("Factors:")[1]
    from myofiber.figures import morris

    written = morris.draw(doc, tmp_path / "fig", ["png"])
    assert [p.stem for p in written] == S.figure_names(list(doc["outputs"]))
    assert all(p.stat().st_size > 10_000 for p in written)
    # a stale file (another seed) is named
    _fv_file(paths[0], S.condition_name("s", "p0"), 1, 40, 1500, rng)
    with pytest.raises(ValueError, match="base seed 1"):
        S.build(paths, "s", factors, 3, 4, 9, 3, outputs, [40, 100], targets, n_boot=20, point_boot=10)


def test_the_old_module_name_warns_and_gives_the_same_functions():
    import myofiber.sensitivity as old

    with pytest.warns(DeprecationWarning, match="myofiber.morris"):
        assert old.claim is S.claim and old.output_ids is S.output_ids

