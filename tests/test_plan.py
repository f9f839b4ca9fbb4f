"""The study plan (myofiber.plan) without Snakemake's DAG: the config's
checks, the conditions and their generated variants, the validation inputs
derived from the targets, the job checks and the Morris points."""

import copy
import json
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from snakemake.utils import update_config, validate

from myofiber import plan
from myofiber.plan import inputs
from myofiber.plan.names import Files

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = str(ROOT / "workflow" / "schemas" / "config.schema.yaml")


def _config(quick=False):
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    if quick:
        update_config(cfg, yaml.safe_load((ROOT / "config" / "quick.yaml").read_text()))
    return cfg


def _plan(cfg):
    cfg = copy.deepcopy(cfg)
    validate(cfg, SCHEMA)  # as the Snakefile does: the schema fills its defaults
    return plan.Plan(cfg, ROOT)


@pytest.fixture(scope="module")
def default_plan():
    return _plan(_config())


def _fails(cfg, *needles):
    with pytest.raises(plan.PlanError) as err:
        _plan(cfg)
    msg = str(err.value)
    assert len(msg.splitlines()) == 1 and msg.startswith("config: "), msg
    for n in needles:
        assert n in msg, (n, msg)


# ---- bad config entries: one line naming the key ----------------------------------
@pytest.mark.parametrize("edit, needles", [
    (lambda c: c["conditions"].update({"paper-text-gamma_x0.8": {"set": "paper"}}),
     ["'paper-text-gamma_x0.8'", "studies.sensitivity", "collides"]),
    (lambda c: c["studies"]["sensitivity"].update(sets=["nosuch"]), ["studies.sensitivity.sets", "'nosuch'"]),
    (lambda c: c["studies"]["audit"].update(sets=["nosuch"]), ["studies.audit.sets", "'nosuch'"]),
    (lambda c: c["studies"]["work_loop"].update(loop_phase=0.5), ["studies.work_loop.loop_phase", "0.5"]),
    (lambda c: c["protocols"].update(sets=["paper-text_pi20"]), ["protocols.sets", "'paper-text_pi20'"]),
    (lambda c: c["studies"].update(nosuch={"sets": []}), ["studies.nosuch", "not a study", "length_step"]),
    (lambda c: c["studies"].update(steps={"protocol": "nosuch", "sets": []}), ["studies.steps", "not a study"]),
    (lambda c: c["studies"].update(fv=dict(c["studies"]["length_steps"], protocol="length_step")),
     ["studies.fv", "names its folder"]),
    (lambda c: c["studies"]["work_loop"].update(phases=[-0.1, 0.6]), ["studies.work_loop.phases.1", "0.6"]),
    (lambda c: c["studies"]["length_steps"].update(steps_nm=[-4, 0]), ["studies.length_steps.steps_nm.1"]),
    (lambda c: c["studies"]["length_steps"].update(stride=2), ["studies.length_steps", "'stride'"]),
    (lambda c: c["studies"]["length_steps"].update(sets=["nosuch"]), ["studies.length_steps.sets", "'nosuch'"]),
    (lambda c: c["figure_sets"]["paper-text"].update(phosphate="nosuch"),
     ["figure_sets.paper-text.phosphate", "'nosuch'"]),
    (lambda c: c["studies"]["attribution"].update(reference="nosuch"), ["studies.attribution.reference"]),
    (lambda c: c["studies"]["attribution"]["factors"].remove("ref_k10"), ["do not compose", "k10"]),
    (lambda c: c["conditions"]["paper-text"].update(overrides=["nosuch=1"]), ["condition 'paper-text'", "nosuch"]),
    (lambda c: c["studies"]["global_sensitivity"]["factors"].append({"param": "nosuch", "scale": [0.5, 2]}),
     ["studies.global_sensitivity.factors", "'nosuch'"]),
    (lambda c: c["studies"]["global_sensitivity"].update(outputs=["vvmax_peak_f20"], frequencies=[40]),
     ["studies.global_sensitivity", "vvmax_peak_f20"]),
    (lambda c: c["protocols"].update(files=["config/protocols/doublet.yaml", "elsewhere/doublet.yaml"]),
     ["protocols.files", "'doublet'"]),
])
def test_bad_config_entry_is_one_line_naming_the_key(edit, needles):
    cfg = _config()
    edit(cfg)
    _fails(cfg, *needles)


def test_duplicate_key_in_a_config_file_is_named(tmp_path):
    path = tmp_path / "config.yaml"
    path.write_text((ROOT / "config" / "config.yaml").read_text() + "\nseed: 7\n")
    with pytest.raises(plan.PlanError, match="duplicate key 'seed'"):
        plan.Plan(_config(), ROOT, configfiles=[path])


# ---- conditions and their variants -------------------------------------------------
def test_conditions_hold_the_configured_ones_and_every_generated_variant(default_plan):
    cfg = _config()
    table = default_plan.conditions.table
    sens, att = cfg["studies"]["sensitivity"], cfg["studies"]["attribution"]
    scans = [(s, p, x) for s in sens["sets"] for p in sens["parameters"] for x in sens["scales"] if x != 1.0]
    calibrated = 1 + len(cfg["figure_sets"][cfg["calibrate"]["figure_set"]["like"]])  # its base and roles
    assert len(table) == len(cfg["conditions"]) + len(scans) + 2 + 2 * len(att["factors"]) + calibrated
    for s, par, x in scans:
        c = table[f"{s}-{par}_x{x:g}"]
        assert c["overrides"] == [f"{par}*={x:g}"] and c["replicates"]["isotonic"] == sens["replicates"]
        assert default_plan.conditions.resolved(f"{s}-{par}_x{x:g}")[par] == pytest.approx(
            x * default_plan.conditions.resolved(s)[par])
    paper = table[att["paper"]]
    assert table["attr-reference"]["overlays"] == paper["overlays"] + att["factors"]
    for f in att["factors"]:
        assert table[f"attr-in-{f}"]["overlays"] == paper["overlays"] + [f]
        assert set(table[f"attr-out-{f}"]["overlays"]) == set(att["factors"]) - {f}
        assert table[f"attr-in-{f}"]["loads_TB"] == att["loads_TB"]
    # the composed variant is the reference condition's parameter set
    C = default_plan.conditions
    assert C.resolved("attr-reference").canonical_json() == C.resolved(att["reference"]).canonical_json()


def test_global_overrides_come_first_and_reach_every_variant():
    cfg = _config()
    cfg["overrides"] = ["kh*=1.01"]
    cfg["conditions"]["paper-text"]["overrides"] = ["gamma*=0.9"]
    C = _plan(cfg).conditions
    assert C["paper-text"]["overrides"] == ["kh*=1.01", "gamma*=0.9"]
    assert C["paper-text-ka_x1.2"]["overrides"] == ["kh*=1.01", "gamma*=0.9", "ka*=1.2"]
    assert C["attr-in-ref_k10"]["overrides"] == ["kh*=1.01", "gamma*=0.9"]
    # a job reads only the overrides that change a parameter of its groups
    assert C.relevant_overrides("paper-text", plan.EXCITATION_GROUPS) == ["gamma*=0.9"]
    assert "--param 'kh*=1.01'" in C.param_args("paper-text")
    assert "kh" not in C.param_args("paper-text", plan.EXCITATION_GROUPS)


def test_loads_are_the_grid_times_t0(default_plan):
    C = default_plan.conditions
    T0 = C.resolved("paper-text")["T0_ref"]
    assert [float(x) for x in C.loads_pN("paper-text")] == pytest.approx([tb * T0 for tb in _config()["loads_TB"]])


# ---- validation inputs derived from the targets ----------------------------------------
def _targets():
    return yaml.safe_load((ROOT / "config" / "validation_targets.yaml").read_text())


def test_every_simulation_a_target_names_is_a_validation_input():
    for quick in (False, True):
        cfg = _config(quick)
        p = _plan(cfg)
        have = set(p.validation_inputs)
        assert len(have) == len(p.validation_inputs)
        for s, roles in cfg["figure_sets"].items():
            by_role = {"base": s, **roles}
            for t in _targets()["targets"]:
                for role, kind, f in inputs.target_needs(t):
                    if kind == "isotonic" and f is not None:
                        assert p.files.fv(by_role[role], f) in have, (t["id"], s)
                    elif kind == "isometric":
                        assert p.files.isometric(by_role[role], f) in have, (t["id"], s)
                    elif kind != "isotonic":
                        assert p.files.series(by_role[role], kind) in have, (t["id"], s)


def test_a_target_no_study_simulates_gets_its_simulation():
    cfg = _config(quick=True)
    files = Files(cfg["output_root"])
    base = inputs.validation_inputs(cfg, _targets(), files)
    # the quick profile's studies simulate neither 80 Hz (power_ratio) nor a 20 Hz clamp (clamp_force_f20)
    assert files.fv("paper-text", 80) in base and files.isometric("authors-code", 20) in base
    targets = _targets()
    targets["targets"].append({"id": "vb_peak_pi20_f55", "statistic": "vb_peak", "role": "phosphate",
                               "frequency": 55})
    cfg["studies"]["series"]["protocols"] = ["twitch", "tetanus"]  # the paired targets need the control
    more = inputs.validation_inputs(cfg, targets, files)
    assert set(more) - set(base) == {files.fv("paper-text_pi20", 55), files.fv("authors-code_pi20", 55)}
    assert files.series("paper-text", "twitch_control") in more


def test_validation_inputs_keep_the_studies_simulations_of_each_role(default_plan):
    cfg = _config()
    st = cfg["studies"]
    got = set(default_plan.validation_inputs)
    F = default_plan.files
    for s, roles in cfg["figure_sets"].items():
        assert {F.fv(s, f) for f in st["frequency"]["frequencies"]} <= got
        assert {F.fv(roles["phosphate"], f) for f in st["motor_units"]["frequencies"]} <= got
        assert {F.isometric(s, f) for f in st["isometric"]["frequencies"]} <= got
    assert json.loads(default_plan.validation_columns)["paper-text"]["phosphate"] == "paper-text_pi20"


def test_a_statistic_the_plan_does_not_know_is_named():
    with pytest.raises(plan.PlanError, match="'new_stat'"):
        inputs.target_needs({"id": "x", "statistic": "new_stat"})


def test_every_statistic_of_the_validation_has_its_inputs_in_the_plan():
    from myofiber import validation

    for stat in validation.STATISTICS:
        t = {"id": "x", "statistic": stat, "frequency": 40, "frequencies": [40, 100], "t1": {"frequency": 100}}
        assert inputs.target_needs(t), stat


def test_attribution_inputs_cover_every_variant(default_plan):
    att = _config()["studies"]["attribution"]
    variants = json.loads(default_plan.attribution_variants)
    names = [variants["paper"], variants["reference"], *variants["one_in"].values(), *variants["one_out"].values()]
    assert all(n in default_plan.conditions.table for n in names)
    n = len(names)
    assert len(set(default_plan.attribution_inputs)) == n * (len(att["frequencies"]) + len(att["clamp_frequencies"])
                                                             + 1)
    assert set(json.loads(default_plan.attribution_factors)) == set(att["factors"])


# ---- the jobs' checks ----------------------------------------------------------------------
@pytest.mark.parametrize("edit, kind, freq, needle", [
    (lambda c: c["excitation"].update(frequencies=[40, 5000]), "excitation", 5000,
     "excitation at 5000 Hz: --frequency 5000 Hz is above 1000 Hz"),
    (lambda c: c["excitation"].update(duration_ms=1e9), "excitation", 40, "records, above 1000000"),
    (lambda c: None, "isotonic", 5000, "isotonic at 5000 Hz"),
])
def test_a_job_that_would_refuse_its_values_is_named(edit, kind, freq, needle):
    cfg = _config()
    edit(cfg)
    p = _plan(cfg)  # the plan itself builds: the job's check is the job's
    with pytest.raises(plan.PlanError, match="condition 'paper-text'") as err:
        p.check_job(kind, "paper-text", freq)
    assert needle in str(err.value) and len(str(err.value).splitlines()) == 1


def test_jobs_the_config_asks_for_pass_their_checks(default_plan):
    for kind, f in (("excitation", 200), ("isotonic", 100), ("isometric", 20), ("twitch", 0), ("twitch_control", 0)):
        assert default_plan.checked(7, kind, "paper-text", f) == 7


def test_a_null_figure_set_is_left_out():
    cfg = _config(quick=True)
    cfg["figure_sets"]["authors-code"] = None  # as a config merged over this one drops it
    cfg["studies"]["audit"]["sets"] = ["paper-text"]
    p = _plan(cfg)
    assert list(p.config["figure_sets"]) == ["paper-text"]
    assert not any("authors-code" in f for f in p.figures.figure_outputs())
    cfg["figure_sets"]["paper-text"] = None
    _fails(cfg, "figure_sets: every figure set is null")


def test_protocol_files_are_checked_for_their_condition(default_plan, tmp_path):
    assert default_plan.protocol_replicates("doublet", "paper-text") == _config()["protocols"]["replicates"]
    with pytest.raises(plan.PlanError, match="no protocol file named 'nosuch'"):
        default_plan.protocol_replicates("nosuch", "paper-text")


def _vars(text):
    return dict(v.split("=") for v in text.replace("--var ", "").split())


def test_work_loop_variables_turn_fractions_of_a_cycle_into_times(default_plan):
    wl = _config()["studies"]["work_loop"]
    got = _vars(default_plan.study_variables("work_loop", "paper-text", "f40Hz_p-0.1"))
    period = 1000.0 / wl["cycle_hz"]
    assert float(got["burst_start_ms"]) == pytest.approx(0.9 * period)
    assert float(got["burst_stop_ms"]) - float(got["burst_start_ms"]) == pytest.approx(wl["duty"] * period)
    assert float(got["loops_ms"]) == pytest.approx(wl["cycles"] * period) and got["frequency_hz"] == "40"


def test_protocol_study_jobs_follow_the_grid(default_plan):
    st = _config()["studies"]
    wl, ls = st["work_loop"], st["length_steps"]
    outs = default_plan.study_outputs
    assert len(outs) == (len(wl["sets"]) * len(wl["frequencies"]) * len(wl["phases"])
                         + len(ls["sets"]) * len(ls["steps_nm"]))
    assert default_plan.files.study("paper-text", "work_loop", 40, -0.1) in outs
    assert json.loads(default_plan.studies.wildcards("work_loop", "paper-text", "f40Hz_p-0.1").strip("'")) == {
        "condition": "paper-text", "freq": "40", "phase": "-0.1"}
    with pytest.raises(plan.PlanError, match="studies.length_steps: 'f40Hz' is not a point name"):
        default_plan.studies.variables("length_steps", "f40Hz")


def test_a_value_the_protocol_refuses_stops_the_job():
    # the schema passes a 2 um release, the protocol's compilation refuses it (the filaments' overlap):
    # the plan says so, naming the study, when the job is planned, before any job runs
    cfg = _config()
    cfg["studies"]["length_steps"]["steps_nm"] = [-4, -2000]
    p = _plan(cfg)
    with pytest.raises(plan.PlanError) as err:
        p.study_variables("length_steps", "paper-text", "step-2000nm")
    msg = str(err.value)
    assert len(msg.splitlines()) == 1 and msg.startswith("config: studies.length_steps at step-2000nm"), msg
    assert "-2000" in msg and "overlap" in msg


def _new_study(cfg):
    """A second length-step study declared in the config alone, beside the first."""
    cfg["studies"]["short_steps"] = {"protocol": "length_step", "sets": ["paper-text"], "frequency": 40,
                                     "steps_nm": [-2, 1], "replicates": 3}
    return cfg


def test_a_new_study_is_config_data_alone():
    p = _plan(_new_study(_config()))
    new = [o for o in p.study_outputs if "/short_steps/" in o]
    assert new == [p.files.out("short_steps", "paper-text", n) for n in ("step-2nm.nc", "step1nm.nc")]
    assert _vars(p.study_variables("short_steps", "paper-text", "step-2nm")) == {"frequency_hz": "40",
                                                                                 "step_nm": "-2"}
    assert p.studies.protocol("short_steps") == "length_step" and p.studies.replicates("short_steps") == 3
    # the original study is untouched
    assert _vars(p.study_variables("length_steps", "paper-text", "step-4nm"))["frequency_hz"] == str(
        _config()["studies"]["length_steps"]["frequency"])


def test_the_dag_schedules_a_new_study_with_no_rule_edit(tmp_path):
    from test_workflow import _project_copy, _scheduled, _snakemake

    proj = _project_copy(tmp_path)
    extra = proj / "config" / "extra.yaml"
    extra.write_text(yaml.safe_dump({"studies": _new_study({"studies": {}})["studies"]}))
    out = "results/short_steps/paper-text/step-2nm.nc"
    _, text = _snakemake(proj, "-n", "-p", "--forceall", "--configfile", "config/extra.yaml", "--", out)
    assert _scheduled(text) == {"protocol_study": 1}
    assert "myofiber simulate length_step " in text and "--var frequency_hz=40 --var step_nm=-2" in text
    assert "--replicates 3 " in text and out in text


# ---- the Morris points -------------------------------------------------------------------------
def test_morris_plan_sizes_seeds_and_files():
    cfg = _config(quick=True)
    m = _plan(cfg).morris
    g = cfg["studies"]["global_sensitivity"]
    assert len(m.points) == g["trajectories"] * (len(g["factors"]) + 1) + g["repeats"]
    assert m.clamp_freqs == ["40"]  # clamp_force_f40 is an output
    seeds = [m.recipe(p)[0] for p in m.points]
    assert len(set(seeds)) == len(seeds)
    assert m.recipe("base0")[1] == {"overlays": [], "overrides": []}
    files = m.point_files("paper-text", "p0")
    assert len(files) == len(g["frequencies"]) + 1 and all("/points/p0/" in f for f in files)
    with pytest.raises(plan.PlanError, match="no sample point 'p999'"):
        m.recipe("p999")


def test_a_morris_points_parameters_are_its_resolved_recipe():
    # the gsa_point rule's params: a parameter edit reruns the point only if
    # the point's resolved values (not its recipe's text) are in them
    import json

    cfg = _config(quick=True)
    p = _plan(cfg)
    m, gset = p.morris, cfg["studies"]["global_sensitivity"]["sets"][0]
    base = json.loads(m.parameters(gset, "base0"))
    assert base == json.loads(p.conditions.resolved(gset).canonical_json())
    point = next(q for q in m.points if m.recipe(q)[1]["overrides"])
    got = json.loads(m.parameters(gset, point))
    changed = {k for k in got if got[k] != base[k]}
    named = {o.split("*=")[0].split("=")[0] for o in m.recipe(point)[1]["overrides"]}
    # an overlay factor at its base level sets a switch to its current value: not every named one changes
    assert changed & named, (changed, named)


def test_a_morris_points_batch_runs_one_command_per_file_with_its_recipe_seed_and_condition():
    import shlex

    from myofiber.cli import batch_commands

    cfg = _config(quick=True)
    m, gset = _plan(cfg).morris, "paper-text"
    point = next(q for q in m.points if m.recipe(q)[1]["overrides"])
    seed, recipe = m.recipe(point)
    args = batch_commands(shlex.split(m.point_commands(gset, point, "--workdir-git .")))
    assert [a.out for a in args] == m.point_files(gset, point)  # one run per file, in the files' order
    assert [a.command for a in args] == ["isotonic"] * len(m.freqs) + ["isometric"] * len(m.clamp_freqs)
    assert [a.frequency for a in args] == [float(f) for f in m.freqs + m.clamp_freqs]
    assert all(a.param == recipe["overrides"] and a.seed == seed and a.jobs == 1 and a.workdir_git == "."
               and a.condition == m.condition(gset, point) for a in args)
    reps = cfg["studies"]["global_sensitivity"]["replicates"]
    assert [a.replicates for a in args] == [reps["isotonic"]] * len(m.freqs) + [reps["isometric"]] * len(m.clamp_freqs)
    # the rule's threads reach every run (`--set-threads gsa_point=N`)
    assert all(a.jobs == 3 for a in batch_commands(shlex.split(m.point_commands(gset, point, "", 3))))


# ---- parse time: the plan loads no kernel -------------------------------------------------------
def test_building_the_plan_and_checking_its_jobs_imports_no_engine_xarray_or_matplotlib():
    """What every DAG parse does (and every cluster job's): it loads no
    compiled code, no xarray and no plotting."""
    code = ("import sys, yaml, myofiber; before = set(sys.modules)\n"
            "from snakemake.utils import validate\n"
            "from myofiber import plan\n"
            f"cfg = yaml.safe_load(open({str(ROOT / 'config' / 'config.yaml')!r}))\n"
            f"validate(cfg, {SCHEMA!r})\n"
            f"p = plan.Plan(cfg, {str(ROOT)!r})\n"
            "p.figures.figure_outputs(); p.morris.point_files('paper-text', 'p0')\n"
            "for kind, f in (('excitation', 40), ('isotonic', 40), ('isometric', 40), ('twitch', 0),"
            " ('tetanus', 0), ('twitch_control', 0)):\n"
            "    p.check_job(kind, 'paper-text', f)\n"
            "p.protocol_replicates('doublet', 'paper-text')\n"
            "new = set(sys.modules) - before\n"
            "print(sorted(m for m in new if m.split('.')[0] in ('numba', 'xarray', 'matplotlib', 'netCDF4', 'SALib')"
            " or m in ('myofiber.engine', 'myofiber.excitation', 'myofiber.motors', 'myofiber.mechanics')))\n")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300)
    assert out.returncode == 0, out.stderr[-2000:]
    assert out.stdout.strip() == "[]", out.stdout


def _stand_in(kind, f):
    """A tiny ensemble file of `kind` at `f` Hz with every variable the validation reads."""
    import numpy as np
    import xarray as xr

    rng = np.random.default_rng(int(f or 0))
    n = 4
    if kind == "isotonic":
        loads = 250 * np.array([0.08, 0.2, 0.4, 0.6, 0.8, 1.1])  # the power ratios read TB 0.08 to 0.4
        v = (250 - loads)[:, None] * (1 + 0.05 * rng.standard_normal((loads.size, n)))
        eta = 0.3 * np.exp(-((v / 1000 - 0.1) / 0.1) ** 2)
        var = {"velocity": v, "VB": v / 900, "efficiency": eta, "P_out": v * loads[:, None],
               "P_in": v * loads[:, None] / np.maximum(eta, 1e-3), "R_f": 0 * v + 0.5, "slipped": 0 * v}
        ds = xr.Dataset({k: (("load", "replicate"), a) for k, a in var.items()},
                        coords={"load": loads, "TB": ("load", loads / 250)})
    elif kind == "isometric":
        ds = xr.Dataset({"isometric_force": ("replicate", 250 + rng.standard_normal(n))})
    else:
        t = np.arange(-100.0, 400.0, 1.0)
        force = np.exp(-((t - 40) / 30) ** 2) * (t > 0) * (0 if kind == "twitch_control" else 100)
        ds = xr.Dataset({"force": (("replicate", "time"), force + 0.1 * rng.standard_normal((n, t.size)))},
                        coords={"time": t})
    ds.attrs.update(_path=f"{kind}_{f}.nc", protocol=json.dumps({"kind": kind, "t_off_ms": 200.0}),
                    seeds=json.dumps({"base_seed": 1}))
    return ds


def test_target_needs_are_what_each_statistic_reads():
    """Given only the files target_needs names, every target of the targets
    file is computed; without any one of them, it is "not run"."""
    from myofiber import validation

    every = (20.0, 40.0, 100.0)  # a need at no particular frequency: the studies' frequencies

    def roles_of(needs):
        roles = {}
        for role, kind, f in needs:
            for x in (every if kind == "isotonic" and f is None else (f,)):
                roles.setdefault(role, {})[(kind, x)] = _stand_in(kind, x)
        return roles

    for t in _targets()["targets"]:
        needs = inputs.target_needs(t)
        validation.prepare(t, roles_of(needs))
        for i in range(len(needs)):
            rest = needs[:i] + needs[i + 1:]
            if needs[i] in rest:
                continue
            with pytest.raises(validation.NotRun):
                validation.prepare(t, roles_of(rest))


# ---- the calibrated figure set -------------------------------------------------------
def test_calibrated_set_is_planned_but_not_in_all_until_the_fit_has_run(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)  # the workflow's jobs read the fit's best.yaml relative to their directory
    cfg = _config()
    p = _plan(cfg)
    name = cfg["calibrate"]["figure_set"]["name"]
    assert p.calibrated == name
    assert p.conditions.pending(name)  # best.yaml not yet written: resolved only once a job of it is planned
    assert not any(f"/{name}/" in f for f in p.figures.figure_outputs())  # `all` builds the configured sets
    outs = p.calibrated_outputs()
    root = cfg["output_root"]
    assert f"{root}/figures/{name}/fig3.png" in outs
    assert outs[-2:] == [f"{root}/validation/report_calibrated.md", f"{root}/validation/report_calibrated.json"]
    assert set(json.loads(p.calibrated_validation_columns)) == set(cfg["figure_sets"]) | {name}
    assert json.loads(p.validation_columns).keys() == cfg["figure_sets"].keys()


def test_calibrated_conditions_put_the_fits_point_before_a_roles_overlays(tmp_path, monkeypatch):
    from myofiber.params import resolve

    monkeypatch.chdir(tmp_path)
    cfg = _config()
    best = Path(cfg["output_root"]) / "calibrate" / "best.yaml"
    best.parent.mkdir(parents=True)
    best.write_text("name: best\ndescription: a fitted point\ninclude: [ref_beta]\nset:\n  kPi: 77.0\n  Pi: 3.0\n")
    p = _plan(cfg)
    name, like = cfg["calibrate"]["figure_set"]["name"], cfg["calibrate"]["figure_set"]["like"]
    assert not p.conditions.pending(name)
    base = p.conditions.resolved(name)
    assert base.canonical_json() == resolve("paper", [str(best)]).canonical_json()
    assert base["kPi"] == 77.0 and base["q_bind"] == 3.0
    role = p.conditions.resolved(f"{name}_pi20")  # the role's pi20 comes after the point, as in the fit
    assert role["Pi"] == 20.0 and role["kPi"] == 77.0
    assert p.conditions[f"{name}_pi20"]["overlays"] == [str(best), "pi20"]
    assert set(p.conditions.table) >= {name, f"{name}_pi20", f"{name}_pi20_cavail"}
    assert like in cfg["figure_sets"]


@pytest.mark.parametrize("edit, needles", [
    (lambda c: c["calibrate"]["figure_set"].update(like="nosuch"), ["calibrate.figure_set.like", "'nosuch'"]),
    (lambda c: c["calibrate"]["figure_set"].update(like="authors-code"),
     ["calibrate.figure_set.like", "'authors-code'", "'reference'", "'paper'"]),
    (lambda c: c["calibrate"]["figure_set"].update(name="authors-code"), ["calibrate.figure_set.name", "already"]),
])
def test_a_calibrated_set_the_fit_cannot_give_is_named(edit, needles):
    cfg = _config()
    edit(cfg)
    _fails(cfg, *needles)


def test_a_calibration_spec_naming_no_set_is_named(tmp_path):
    spec = tmp_path / "nosets.yaml"
    spec.write_text("name: x\nparameters: []\ntargets: []\n")
    cfg = _config()
    cfg["calibrate"]["spec"] = str(spec)
    _fails(cfg, "calibrate.spec", "nosets.yaml", "`set`")


def test_the_attributions_simulations_go_first_and_no_others():
    from snakemake.iocontainers import Wildcards

    p = _plan(_config())
    conds = {f.split("/")[-2] for f in p.attribution_inputs}
    assert conds and all(c.startswith("attr-") for c in conds)
    for c in conds:
        assert p.priority(Wildcards(fromdict={"condition": c, "freq": "40"})) == 1
    for c in ("paper-text", "authors-code", "paper-text-ka_x0.8"):
        assert p.priority(Wildcards(fromdict={"condition": c, "protocol": "twitch"})) == 0
