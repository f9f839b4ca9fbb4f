"""Parameter sets, overlays, overrides and their errors (issue 2, point 2)."""

import json
import math

import pytest
import yaml

from myofiber import params as P
from myofiber.params import ParameterError


def test_paper_set_has_every_value_and_derivations(paper):
    assert paper.gamma == 0.175 and paper.kmR == 900.0 and paper.Nm == 76
    # derived parameters follow their rules (docs/model/mechanics.md, docs/model/excitation.md#initial-state)
    assert paper.k_thin == pytest.approx(23000 / 5.5)
    assert paper.k_thick == pytest.approx(46000 / 14.3)
    assert paper.init_A == pytest.approx(140 * 5 / 223)
    assert paper.q_bind == paper.q
    for name, spec in paper.specs.items():
        assert spec.unit and spec.source and spec.group in P.GROUPS, name


def test_reference_overlay_changes_what_section_11_lists(paper, reference):
    changed = {k for k in paper.values if paper.values[k] != reference.values[k]}
    assert {"k_thin", "k_thick", "k10", "Nm", "q_bind", "km", "rest_duration", "init_A",
            "ap_decay_only", "early_slip_retry", "Vol_TMP"} <= changed
    assert reference.k_thin == 22725.0 and reference.init_A == 5.0 and reference.Nm == 77
    # 'reference' as a set name is the paper set plus the overlay
    assert P.resolve("paper", ["reference"]).hash() == reference.hash()


def test_hash_is_of_values_not_recipe(paper):
    same = P.resolve("paper", overrides=["gamma=0.175"])
    assert same.hash() == paper.hash()
    other = P.resolve("paper", overrides=["gamma*=0.8"])
    assert other.gamma == pytest.approx(0.14)
    assert other.hash() != paper.hash()
    assert json.loads(other.canonical_json())["gamma"] == pytest.approx(0.14)


def test_group_hash_isolates_excitation_from_motors(paper):
    motors = P.resolve(overrides=["kh=151"])
    assert motors.hash(["excitation"]) == paper.hash(["excitation"])
    assert motors.hash(["motors"]) != paper.hash(["motors"])
    # a mechanics change that feeds a derived excitation value shows up there
    na = P.resolve(overrides=["Na=6"])
    assert na.hash(["excitation"]) != paper.hash(["excitation"])


def test_scaling_a_base_value_moves_its_derived_dependants():
    ps = P.resolve(overrides=["q*=1.5"])
    assert ps.q == 3.0 and ps.q_bind == 3.0
    ps = P.resolve(overrides=["k_thin*=2"])
    assert ps.k_thin == pytest.approx(2 * 23000 / 5.5)


def test_unit_suffix_checked():
    assert P.resolve(overrides=["kR=0.003[1/ms]"]).kR == 0.003
    with pytest.raises(ParameterError, match=r"'kR' is in 1/ms, not 1/s"):
        P.resolve(overrides=["kR=3[1/s]"])


@pytest.mark.parametrize("override, culprit", [
    ("gamma_typo=0.2", "gamma_typo"),
    ("kR=-0.1", "kR"),
    ("Vol_TSR=0", "Vol_TSR"),
    ("Vol_BMP=-1", "Vol_BMP"),
    ("Nm=7.5", "Nm"),
    ("ap_decay_only=maybe", "ap_decay_only"),
    ("kh=fast", "kh"),
    ("Nm*=2", "Nm"),
    ("nonsense", "nonsense"),
])
def test_bad_overrides_name_the_culprit(override, culprit):
    with pytest.raises(ParameterError, match=culprit):
        P.resolve(overrides=[override])


def test_unknown_overlay_lists_available():
    with pytest.raises(ParameterError, match=r"unknown overlay 'refrence'.*reference"):
        P.resolve("paper", ["refrence"])
    with pytest.raises(ParameterError, match="unknown overlay 'papr'"):
        P.resolve("papr")



def test_malformed_overlay_and_unknown_name_in_overlay(params_copy):
    d = params_copy
    (d / "overlays" / "broken.yaml").write_text("set: [unclosed\n")
    with pytest.raises(ParameterError, match=r"overlay 'broken': malformed YAML in .*broken\.yaml: line 2"):
        P.resolve("paper", ["broken"], base_dir=d)
    (d / "overlays" / "typo.yaml").write_text(yaml.safe_dump({"set": {"kmr": 1.0}}))
    with pytest.raises(ParameterError, match="overlay 'typo': unknown parameter 'kmr'"):
        P.resolve("paper", ["typo"], base_dir=d)
    (d / "overlays" / "neg.yaml").write_text(yaml.safe_dump({"set": {"ka": -60.0}}))
    with pytest.raises(ParameterError, match="'ka' must be >= 0"):
        P.resolve("paper", ["neg"], base_dir=d)


def test_record_carries_every_parameter(paper):
    rec = paper.to_record()
    assert set(rec.dtype.names) == set(paper.values)
    assert rec["Nm"] == 76.0 and math.isinf(rec["k_anchor"]) and rec["ap_decay_only"] == 0.0


def test_paramset_is_immutable(paper):
    with pytest.raises(TypeError):
        paper.values["gamma"] = 1.0


def test_duplicate_key_in_a_parameter_file_is_an_error(params_copy):
    # issue 12, finding 5: the last duplicate used to win silently
    d = params_copy
    (d / "overlays" / "dup.yaml").write_text("set:\n  k10: 1.0\n  kh: 2.0\n  k10: 3.0\n")
    with pytest.raises(ParameterError, match=r"overlay 'dup': .*dup\.yaml: line 4.*duplicate key 'k10' \(first on line 2\)"):
        P.resolve("paper", ["dup"], base_dir=d)
    base = d / "paper.yaml"
    base.write_text(base.read_text().replace(
        "parameters:\n", "parameters:\n  gamma: {value: 0.3, unit: '1', group: excitation, constraint: positive, source: x}\n"))
    with pytest.raises(ParameterError, match=r"paper\.yaml: line \d+.*duplicate key 'gamma'"):
        P.resolve("paper", base_dir=d)


@pytest.mark.parametrize("override, culprit", [
    ("gamma=1e400", "'gamma' must be finite"),
    ("gamma=inf", "'gamma' must be finite"),
    ("gamma=-inf", "'gamma' must be finite"),
    ("V0=inf", "'V0' must be finite"),
    ("gamma*=inf", "scale factor 'inf' must be finite"),
    ("gamma*=1e400", "scale factor '1e400' must be finite"),
    ("kmR*=1e308", "'kmR' must be finite"),        # finite factor, infinite product
    ("la=1e-310", "'k_thin' must be finite"),       # finite value, infinite derived EA_thin / la
    ("Nm=1e400", "'Nm'"),
    ("k_anchor*=0", "'k_anchor' is NaN"),          # inf * 0
])
def test_non_finite_values_are_rejected(override, culprit):
    # issue 12, finding 2: inf used to resolve, and the run gave NaN with exit 0
    with pytest.raises(ParameterError, match=culprit):
        P.resolve(overrides=[override])


def test_inf_stays_allowed_where_declared(paper):
    # `positive_or_inf`: rigid anchor, constant kPi, AP window of the whole period
    assert {n for n, s in paper.specs.items() if s.constraint == "positive_or_inf"} == {
        "k_anchor", "kPi_Pi_scale", "ap_window"}
    assert math.isinf(paper.ap_window) and math.isinf(paper.k_anchor)
    ps = P.resolve(overrides=["ap_window=4", "ap_window=inf", "k_anchor*=2"])
    assert math.isinf(ps.ap_window) and math.isinf(ps.k_anchor)
    with pytest.raises(ParameterError, match="'ap_window' must be finite"):
        P.resolve(overrides=["ap_window=-inf"])


def test_config_dir_is_the_repository_config_and_base_dir_is_carried(params_copy):
    assert (P.config_dir() / "params" / "paper.yaml").is_file()
    d = params_copy
    (d / "overlays" / "mine.yaml").write_text("set: {k10: 123.0}\n")
    ps = P.resolve("paper", ["mine"], base_dir=d)
    assert ps.with_overrides("kh=151").k10 == 123.0  # re-resolved from the same config


def test_relations_between_parameters_are_checked(paper):
    # issue 12, finding 3: h_max=10 h_ap=10 used to end in a ZeroDivisionError
    # inside the excitation solver
    rules = [r for r, _ in P.load_relations()]
    assert "h_ap <= h_max" in rules
    with pytest.raises(ParameterError, match=r"h_max \* ap_decay_rate <= 1 fails .*h_max = 10.0"):
        P.resolve(overrides=["h_max=10", "h_ap=10"])
    with pytest.raises(ParameterError, match=r"h_ap <= h_max fails"):
        P.resolve(overrides=["h_ap=0.1"])


def test_the_parameter_set_names_are_defined_once():
    """limits.PARAMETER_SETS: the CLI's --set choices and the workflow
    schema's enum are those names (a YAML schema cannot import them, so the
    test pins it), and each resolves."""
    from pathlib import Path

    from myofiber import cli, limits

    root = Path(__file__).resolve().parents[1]
    schema = yaml.safe_load((root / "workflow" / "schemas" / "config.schema.yaml").read_text())
    assert schema["$defs"]["condition"]["properties"]["set"]["enum"] == list(limits.PARAMETER_SETS)
    commands = cli.build_parser()._subparsers._group_actions[0].choices
    for name in ("excitation", "isotonic", "bench", "export-sbml"):
        (opt,) = [a for a in commands[name]._actions if "--set" in a.option_strings]
        assert tuple(opt.choices) == limits.PARAMETER_SETS, name
    for s in limits.PARAMETER_SETS:
        assert P.resolve(s).set_name == s
