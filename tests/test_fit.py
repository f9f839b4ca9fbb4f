"""`myofiber fit` (docs/fitting.md): the spec's checks, parameter recovery
(a deterministic excitation target; a stochastic clamp force; a user's
force trace), resume after SIGTERM, two workers on one study, fit.json's
schema, --overlay PATH; data targets: units, normalisation, scores, bad files."""

import csv
import json
import math
import os
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import jsonschema
import pytest

from myofiber import cli, params
from myofiber.fit import report
from myofiber.fit import spec as fspec

REPO = Path(__file__).resolve().parents[1]
TARGETS = REPO / "config" / "validation_targets.yaml"

GOOD = """\
name: q_bind_recovery
set: paper
overlays: []
parameters:
  - {param: q_bind, scale: [0.7, 1.6]}
  - {param: gamma, range: [0.2, 0.5]}
  - {overlay: ref_full_stroke}
targets:
  - {id: clamp_force_f40, value: 238.4, sd: 2.0}
  - {id: twitch_t50}
budget:
  trials: 40
  replicates: {isometric: 16, isotonic: 12, series: 32}
seed: 3
"""

# an excitation target: deterministic, ~0.1 s a point once compiled
EXC = """\
name: exc
set: paper
parameters:
  - {{param: kon_Tn, scale: [0.7, 1.3]}}
targets:
  - {{id: excitation_r_active_f20, value: {value}, sd: 0.001}}
budget:
  trials: {trials}
  replicates: {{isometric: 1}}
seed: 5
"""


def _write(tmp_path, text, name="spec.yaml"):
    p = tmp_path / name
    p.write_text(textwrap.dedent(text))
    return p


def test_the_issue_core_spec_loads(tmp_path):
    s = fspec.load(_write(tmp_path, GOOD))
    assert [p.key for p in s.parameters] == ["q_bind", "gamma", "overlay:ref_full_stroke"]
    assert [t.rule for t in s.targets] == ["z", "band"]
    # the simulations follow from the targets: a 40 Hz clamp and a twitch
    assert s.simulations == [("base", "isometric", 40.0), ("base", "twitch", None)]
    assert s.parameters[0].base == params.resolve("paper")["q_bind"]


def test_simulations_follow_from_the_targets(tmp_path):
    text = GOOD.replace("  - {id: twitch_t50}\n",
                        "  - {id: efficiency_gap_pi20}\n  - {id: power_ratio_tb0.4}\n  - {id: twitch_t50_paired}\n")
    s = fspec.load(_write(tmp_path, text))
    assert ("phosphate", "isotonic", 100.0) in s.simulations and ("phosphate", "isotonic", 40.0) in s.simulations
    assert ("base", "isotonic", 80.0) in s.simulations and ("base", "twitch_control", None) in s.simulations
    assert 0.4 in s.loads_TB  # the power ratio's TB joins the load grid


BAD = {
    "unknown parameter": (("q_bind, scale", "qbind, scale"), "parameters[0].param"),
    "unknown target": (("id: twitch_t50}", "id: twitch_t51}"), "targets[1].id"),
    "unknown overlay": (("overlay: ref_full_stroke", "overlay: ref_fullstroke"), "parameters[2].overlay"),
    "unknown fixed overlay": (("overlays: []", "overlays: [nope]"), "set/overlays"),
    "inverted range": (("range: [0.2, 0.5]", "range: [0.5, 0.2]"), "parameters[1].range"),
    "empty range": (("scale: [0.7, 1.6]", "scale: [1.0, 1.0]"), "parameters[0].scale"),
    "sd <= 0": (("sd: 2.0", "sd: 0"), "targets[0].sd"),
    "zero budget": (("trials: 40", "trials: 0"), "budget.trials"),
    "zero replicates": (("isometric: 16", "isometric: 0"), "budget.replicates.isometric"),
    "unknown key": (("seed: 3", "seed: 3\nsampler_options: {}"), "sampler_options"),
    "unknown key in a parameter": (("{param: gamma, range", "{param: gamma, rnage: [0.2, 0.5], range"),
                                   "parameters[1]"),
    "duplicate key": (("seed: 3", "seed: 3\nseed: 4"), "duplicate key 'seed'"),
    "non-finite value": (("value: 238.4", "value: .nan"), "targets[0].value"),
    "infinite range": (("range: [0.2, 0.5]", "range: [0.2, .inf]"), "parameters[1].range[1]"),
    "parameter twice": (("  - {overlay: ref_full_stroke}", "  - {overlay: ref_full_stroke}\n  - {param: q_bind, "
                                                            "range: [2, 3]}"), "q_bind listed twice"),
    "set by a listed overlay": (("overlays: []", "overlays: [ref_beta]"), "parameters[0].param"),
    "target without a band or value": (("id: twitch_t50}", "id: resting_force}"), "targets[1]"),
    "replicates the targets need": (("isometric: 16, ", ""), "budget.replicates"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_spec_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, case):
    (old, new), key = BAD[case]
    assert old in GOOD
    _refused(tmp_path, capsys, _write(tmp_path, GOOD.replace(old, new)), key)


def _refused(tmp_path, capsys, spec, *names):
    """`myofiber fit SPEC` exits 2 with one line naming the spec and `names`, and writes nothing."""
    out = tmp_path / "out"
    assert cli.main(["fit", str(spec), "--out", str(out)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1, err
    assert str(spec) in err[0] and all(n in err[0] for n in names), err[0]
    assert not out.exists()


def test_bad_figure_format_exits_2_before_the_study(tmp_path, capsys):
    spec = _write(tmp_path, GOOD)
    out = tmp_path / "out"
    assert cli.main(["fit", str(spec), "--out", str(out), "--formats", "png", "jpg"]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--formats" in err[0] and "'jpg'" in err[0], err
    assert not out.exists()


def _exc_value(factor):
    from myofiber.fit import evaluate

    s = fspec.load(_write(Path(os.environ.get("TMPDIR", "/tmp")), EXC.format(value=0.2, trials=1),
                          f"exc-probe-{os.getpid()}.yaml"))
    return evaluate.evaluate(s, {"kon_Tn": factor}, 0)["targets"]["excitation_r_active_f20"]["value"]


@pytest.fixture(scope="module")
def exc_fit(tmp_path_factory):
    """A deterministic recovery: the target made by the model at kon_Tn x 0.9."""
    d = tmp_path_factory.mktemp("exc")
    value = _exc_value(0.9)
    spec = _write(d, EXC.format(value=f"{value:.8g}", trials=24))
    out = d / "out"
    assert cli.main(["fit", str(spec), "--out", str(out), "--no-figures"]) == 0
    return spec, out, value


def test_deterministic_recovery(exc_fit):
    _, out, _ = exc_fit
    doc = json.loads((out / "fit.json").read_text())
    f = doc["best"]["parameters"]["kon_Tn"]["factor"]
    assert abs(f - 0.9) < 0.02
    assert abs(f - 0.9) <= 3 * doc["best"]["parameters"]["kon_Tn"]["uncertainty"] + 1e-3
    assert doc["best"]["all_met"] and doc["targets"][0]["rule"] == "z"


def test_fit_json_schema_and_keys(exc_fit):
    _, out, _ = exc_fit
    doc = json.loads((out / "fit.json").read_text())
    jsonschema.validate(doc, report.schema())
    assert set(doc["best"]["parameters"]["kon_Tn"]) >= {"value", "factor"}
    assert doc["trials"]["completed"] == 24 and doc["trials"]["sampler"] == "tpe"
    assert doc["provenance"]["spec_sha256"] and "kon_Tn" in doc["provenance"]["spec_text"]
    broken = dict(doc, best=dict(doc["best"], all_met="yes"))
    with pytest.raises(jsonschema.ValidationError):
        jsonschema.validate(broken, report.schema())
    rows = list(csv.DictReader((out / "trials.csv").open()))
    assert [int(r["number"]) for r in rows] == list(range(24)) and all(r["seed"] for r in rows)


def test_best_yaml_is_an_overlay_path(exc_fit, tmp_path):
    _, out, _ = exc_fit
    doc = json.loads((out / "fit.json").read_text())
    ps = params.resolve("paper", [str(out / "best.yaml")])
    assert ps["kon_Tn"] == pytest.approx(doc["best"]["parameters"]["kon_Tn"]["value"], rel=1e-12)
    assert ps.hash() == doc["provenance"]["parameters_hash"]
    nc = tmp_path / "e.nc"
    assert cli.main(["excitation", "--overlay", str(out / "best.yaml"), "--frequency", "20", "--duration-ms", "20",
                     "--out", str(nc)]) == 0
    assert nc.is_file()
    assert cli.main(["excitation", "--overlay", str(tmp_path / "missing.yaml"), "--frequency", "20",
                     "--duration-ms", "20", "--out", str(tmp_path / "f.nc")]) == 2


def test_reproducible_and_refuses_an_edited_spec(exc_fit, tmp_path, capsys):
    spec, out, value = exc_fit
    again = tmp_path / "again"
    assert cli.main(["fit", str(spec), "--out", str(again), "--no-figures"]) == 0
    assert (again / "trials.csv").read_text() == (out / "trials.csv").read_text()
    edited = _write(tmp_path, EXC.format(value=f"{value * 1.01:.8g}", trials=24), "edited.yaml")
    capsys.readouterr()
    assert cli.main(["fit", str(edited), "--out", str(again), "--no-figures"]) == 2
    assert "--restart" in capsys.readouterr().err
    assert cli.main(["fit", str(edited), "--out", str(again), "--no-figures", "--restart", "--trials", "5"]) == 0
    assert json.loads((again / "fit.json").read_text())["trials"]["completed"] == 5


def _env():
    env = dict(os.environ)
    env["PYTHONPATH"] = str(REPO / "src") + os.pathsep + env.get("PYTHONPATH", "")
    return env


def _completed(out):
    import optuna
    from optuna.trial import TrialState

    from myofiber.fit import study

    st = study.storage(out)
    s = optuna.load_study(study_name="exc", storage=st)
    trials = s.get_trials(deepcopy=False)
    return ([t for t in trials if t.state == TrialState.COMPLETE], [t for t in trials if t.state == TrialState.FAIL],
            [t for t in trials if t.state == TrialState.RUNNING])


def test_sigterm_then_resume_to_exactly_the_budget(tmp_path):
    value = _exc_value(1.1)
    spec = _write(tmp_path, EXC.format(value=f"{value:.8g}", trials=60))
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "myofiber.cli", "fit", str(spec), "--out", str(out), "--no-figures"]
    p = subprocess.Popen(cmd, env=_env(), stderr=subprocess.PIPE, text=True)
    t0 = time.time()
    while time.time() - t0 < 300:  # until a few trials are in the journal
        time.sleep(0.5)
        if (out / "study.journal").is_file() and (out / "study.journal").read_text().count('"state":1,') >= 4:
            break
    p.send_signal(signal.SIGTERM)
    _, err = p.communicate(timeout=120)
    if p.returncode == 0:
        pytest.skip("the fit finished before the signal")
    assert p.returncode == 143, err
    assert not (out / "best.yaml").exists() and not (out / "fit.json").exists()
    done, failed, running = _completed(out)
    assert 0 < len(done) < 60 and not running
    r = subprocess.run(cmd, env=_env(), capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    done2, failed2, running2 = _completed(out)
    assert len(done2) == 60 and not running2
    assert {t.number for t in done} <= {t.number for t in done2}
    assert len({t.number for t in done2}) == 60
    assert not ({t.number for t in failed2} & {t.number for t in done2})
    assert json.loads((out / "fit.json").read_text())["trials"]["completed"] == 60


def test_two_workers_share_one_study(tmp_path):
    value = _exc_value(1.1)
    spec = _write(tmp_path, EXC.format(value=f"{value:.8g}", trials=30))
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "myofiber.cli", "fit", str(spec), "--out", str(out), "--no-figures"]
    procs = [subprocess.Popen(cmd, env=_env(), stderr=subprocess.PIPE, text=True) for _ in range(2)]
    for p in procs:
        _, err = p.communicate(timeout=600)
        assert p.returncode == 0, err
    done, failed, running = _completed(out)
    assert len(done) == 30 and not running and not failed
    pids = {t.user_attrs["pid"] for t in done}
    assert len(pids) == 2  # both worked on it
    assert json.loads((out / "fit.json").read_text())["trials"]["completed"] == 30


def test_stochastic_clamp_force_recovers_q_bind(tmp_path):
    """The acceptance: q_bind alone fitted to a 40 Hz clamp force the model
    gives at q_bind x 1.2 (its mean over 48 replicates of another seed):
    found within 0.1 and within the fit's own 95% interval."""
    from myofiber.protocols import paper as ens

    ps = params.resolve("paper", (), ["q_bind*=1.2"])
    target = float(ens.isometric_ensemble(ps, 40.0, 48, 777, jobs=2)["isometric_force"].values.mean())
    spec = _write(tmp_path, f"""\
        name: q_bind_recovery
        set: paper
        parameters:
          - {{param: q_bind, scale: [0.8, 1.5]}}
        targets:
          - {{id: clamp_force_f40, value: {target:.3f}, sd: 1.5}}
        budget:
          trials: 12
          replicates: {{isometric: 8}}
          reevaluate: {{candidates: 3, factor: 6}}
        seed: 11
        """)
    out = tmp_path / "out"
    assert cli.main(["fit", str(spec), "--out", str(out), "--jobs", "2", "--no-figures"]) == 0
    doc = json.loads((out / "fit.json").read_text())
    f = doc["best"]["parameters"]["q_bind"]["factor"]
    lo, hi = doc["uncertainty"]["q_bind"]["interval95"]
    assert abs(f - 1.2) < 0.1, doc["uncertainty"]
    assert lo <= 1.2 <= hi, doc["uncertainty"]
    assert doc["targets"][0]["n"] == 48 and doc["targets"][0]["sem"] > 0
    # any trial runs again exactly from its row of trials.csv, through the CLI
    row = next(csv.DictReader((out / "trials.csv").open()))
    nc = tmp_path / "again.nc"
    assert cli.main(["isometric", "--frequency", "40", "--param", f"q_bind*={row['q_bind']}", "--seed", row["seed"],
                     "--replicates", "8", "--out", str(nc)]) == 0
    import xarray as xr

    with xr.open_dataset(nc) as ds:
        assert float(ds["isometric_force"].mean()) == pytest.approx(float(row["clamp_force_f40"]), rel=1e-9)


@pytest.mark.parametrize("profile", [[], ["--profile", "profiles/quick"]])
def test_calibrate_is_its_own_target_in_no_profile_part_of_all(profile):
    def jobs(target):
        r = subprocess.run([sys.executable, "-m", "snakemake", target, "-n", "--forceall", *profile,
                            "--quiet", "rules"], cwd=REPO, capture_output=True, text=True, timeout=600)
        assert r.returncode == 0, r.stderr[-2000:]
        return r.stdout + r.stderr

    assert "calibrate_fit" in jobs("calibrate")
    assert "calibrate_fit" not in jobs("all")
    # the calibrated figure set reads the fit's best point: the fit is its checkpoint
    assert "calibrate_fit" in jobs("calibrated")


# ---- a user's data as targets (fit.data) ----------------------------------------------------
FV_SPEC = """\
name: fv_data
set: paper
parameters:
  - {{param: q_bind, scale: [0.8, 1.5]}}
targets:
  - {{id: my_fv, data: force_velocity, file: {file}, frequency: 40{extra}}}
budget:
  trials: 4
  replicates: {{isotonic: 2, isometric: 2, series: 2}}
seed: 1
"""
TRACE_SPEC = FV_SPEC.replace("data: force_velocity", "data: force_trace").replace(", frequency: 40", "")


def _data(tmp_path, table, spec=FV_SPEC, extra="", name="data.csv"):
    (tmp_path / name).write_text(textwrap.dedent(table))
    return _write(tmp_path, spec.format(file=name, extra=extra))


def test_data_table_units_convert_to_the_model_units(tmp_path):
    # nN -> pN and um/s -> nm/s are each x 1000; the sd converts on its own unit
    s = fspec.load(_data(tmp_path, """\
        # loads in nN, velocities in um/s
        load [nN],velocity [um/s],sd [nm/s]
        0.05,0.4,20
        0.125,0.1,10
        """))
    t = s.targets[0]
    assert t.rule == "wls" and t.data.n == 2
    assert list(t.data.x) == pytest.approx([0.05 * 1000, 0.125 * 1000], rel=1e-12)
    assert list(t.data.y) == pytest.approx([0.4 * 1000, 0.1 * 1000], rel=1e-12)
    assert list(t.data.sd) == [20.0, 10.0]
    # the table's own run follows from it: its loads at its frequency, on the isotonic replicates
    assert s.simulations == [("base", "data_isotonic", "my_fv")]
    assert s.replicates_for("data_isotonic") == 2


def test_relative_data_are_ratios_with_their_normalisation(tmp_path):
    # P/P0 loads by the isometric plateau at the table's frequency (its clamp joins the simulations);
    # velocities in L0/s, with an sd in 1/min, by the first row
    s = fspec.load(_data(tmp_path, """\
        load [P/P0],velocity [L0/s],sd [1/min]
        0.2,2.0,6
        0.5,0.5,3
        """, extra=", normalise: {load: {by: isometric_plateau}, velocity: {by: row, row: 0}}"))
    d = s.targets[0].data
    assert list(d.x) == [0.2, 0.5]
    assert list(d.y) == pytest.approx([1.0, 0.25])
    assert list(d.sd) == pytest.approx([6 / 60 / 2.0, 3 / 60 / 2.0])
    assert d.normalise["load"] == {"by": "isometric_plateau", "frequency": 40.0}
    assert s.simulations == [("base", "isometric", 40.0), ("base", "data_isotonic", "my_fv")]
    # a ratio in % is a fraction
    s = fspec.load(_data(tmp_path, "load [%],velocity [nm/s],sd [nm/s]\n20,400,20\n",
                         extra=", normalise: {load: {by: T0_ref}}"))
    assert list(s.targets[0].data.x) == pytest.approx([0.2])
    # a stress trace by its row 1
    s = fspec.load(_data(tmp_path, """\
        time [s],force [kPa],sd [Pa]
        0.01,50,5000
        0.05,100,5000
        """, spec=TRACE_SPEC, extra=", protocol: twitch, normalise: {force: {by: row, row: 1}}"))
    d = s.targets[0].data
    assert list(d.x) == pytest.approx([10.0, 50.0]) and list(d.y) == pytest.approx([0.5, 1.0])
    assert list(d.sd) == pytest.approx([0.05, 0.05])
    assert s.simulations == [("base", "data_protocol", "my_fv")] and s.replicates_for("data_protocol") == 2


def test_the_data_files_content_is_in_the_spec_hash(tmp_path):
    table = "load [pN],velocity [nm/s],sd [nm/s]\n50,400,20\n"
    h = fspec.load(_data(tmp_path, table)).hash()
    assert fspec.load(_data(tmp_path, table.replace("400", "401"))).hash() != h


FV_OK = "load [pN],velocity [nm/s],sd [nm/s]\n50,400,20\n150,100,10\n"
BAD_DATA = {  # table (or None: no file), extra spec keys, what the one line names
    "missing file": (None, "", "no such file"),
    "header without a unit": (FV_OK.replace("velocity [nm/s]", "velocity"), "", "line 1, column 2 'velocity'"),
    "empty unit": (FV_OK.replace("[nm/s],sd", "[],sd"), "", "column 2"),
    "wrong dimension": (FV_OK.replace("load [pN]", "load [ms]"), "", "column 'load': unit [ms] has the wrong"),
    "sd of another dimension": (FV_OK.replace("sd [nm/s]", "sd [pN]"), "", "column 'sd'"),
    "not a unit": (FV_OK.replace("[pN]", "[furlongs]"), "", "column 'load'"),
    "unknown column": (FV_OK.replace("sd [nm/s]", "sdev [nm/s]"), "", "column 'sdev'"),
    "non-numeric cell": (FV_OK.replace("150,100", "150,fast"), "", "line 3, column 'velocity'"),
    "non-finite cell": (FV_OK.replace("150,100", "150,nan"), "", "line 3, column 'velocity'"),
    "infinite cell": (FV_OK.replace(",20\n", ",inf\n"), "", "line 2, column 'sd'"),
    "sd <= 0": (FV_OK.replace(",10\n", ",0\n"), "", "line 3, column 'sd': must be > 0"),
    "negative sd": (FV_OK.replace(",10\n", ",-1\n"), "", "line 3, column 'sd'"),
    "empty table": ("load [pN],velocity [nm/s],sd [nm/s]\n", "", "an empty table"),
    "empty file": ("", "", "empty"),
    "short row": (FV_OK.replace("150,100,10", "150,100"), "", "line 3"),
    "load <= 0": (FV_OK.replace("150,100", "-5,100"), "", "line 3, column 'load'"),
    "load twice": (FV_OK.replace("150,100", "50,100"), "", "line 3, column 'load'"),
    "ratio without a normalisation": (FV_OK.replace("load [pN]", "load [P/P0]"), "", "normalise.load"),
    "stress loads": (FV_OK.replace("load [pN]", "load [kPa]"), "", "normalise.load"),
    "row of the loads": (FV_OK.replace("load [pN]", "load [1]"), ", normalise: {load: {by: row, row: 0}}",
                         "normalise.load"),
    "row outside the table": (FV_OK, ", normalise: {velocity: {by: row, row: 2}}", "normalise.velocity.row"),
    "unknown column to normalise": (FV_OK, ", normalise: {speed: {by: row, row: 0}}", "normalise.speed"),
}


@pytest.mark.parametrize("case", sorted(BAD_DATA))
def test_bad_data_file_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, case):
    table, extra, key = BAD_DATA[case]
    spec = _data(tmp_path, table or "", extra=extra)
    if table is None:
        (tmp_path / "data.csv").unlink()
    _refused(tmp_path, capsys, spec, "data.csv", key)


TRACE_OK = "time [ms],force [pN],sd [pN]\n5,10,2\n20,30,2\n"
BAD_TRACE = {
    "time after the protocol": (TRACE_OK.replace("20,30", "5000,30"), ", protocol: twitch", "line 3, column 'time'"),
    "time before the protocol": (TRACE_OK.replace("5,10", "-900,10"), ", protocol: twitch", "line 2, column 'time'"),
    "times not increasing": (TRACE_OK.replace("20,30", "5,30"), ", protocol: twitch", "line 3, column 'time'"),
    "time in a length unit": (TRACE_OK.replace("time [ms]", "time [nm]"), ", protocol: twitch", "column 'time'"),
    "time as a ratio": (TRACE_OK.replace("time [ms]", "time [1]"), ", protocol: twitch", "column 'time': unit [1]"),
    "unknown protocol": (TRACE_OK, ", protocol: no_such_protocol", "targets[0].protocol"),
    "no protocol": (TRACE_OK, "", "protocol"),
    "unknown key of a data target": (TRACE_OK, ", protocol: twitch, units: pN", "targets[0]: Additional"),
    "plateau without its frequency": (TRACE_OK.replace("force [pN],sd [pN]", "force [1],sd [1]"),
                                      ", protocol: twitch, normalise: {force: {by: isometric_plateau}}",
                                      "normalise.force"),
}


@pytest.mark.parametrize("case", sorted(BAD_TRACE))
def test_bad_trace_exits_2_with_one_line_and_writes_nothing(tmp_path, capsys, case):
    table, extra, key = BAD_TRACE[case]
    _refused(tmp_path, capsys, _data(tmp_path, table, spec=TRACE_SPEC, extra=extra), key)


TRAIN = """\
name: train40
description: a 40 Hz train from rest, 100 ms
time_origin: stimulus
record_ms: 1
phases:
  - name: pre
    duration_ms: 20
    control: {mode: length}
  - name: stimulus
    duration_ms: 100
    control: {mode: length}
    stimulus: {train: {frequency_hz: 40}}
"""


def test_force_trace_recovers_ka(tmp_path):
    """A recovery from a user's data: a force trace under a protocol file,
    made by the model at ka x 1.2 (the mean of 32 replicates of another
    seed, in nN, its sd the mean's sem), is fitted by ka alone and found
    within 0.1 and within the fit's own 95% interval."""
    import numpy as np

    from myofiber.protocols import simulate as sim

    (tmp_path / "train40.yaml").write_text(TRAIN)
    ds = sim.simulate(str(tmp_path / "train40.yaml"), params.resolve("paper", (), ["ka*=1.2"]), 32, 4242, jobs=2)
    times = [10.0, 25.0, 50.0, 75.0, 100.0]
    i = np.searchsorted(ds["time"].values, times)
    f = ds["force"].values[:, i]
    mean, sem = f.mean(0), f.std(0, ddof=1) / np.sqrt(f.shape[0])
    rows = "".join(f"{t:g},{m / 1000:.6g},{max(s, 1.0) / 1000:.6g}\n" for t, m, s in zip(times, mean, sem))
    (tmp_path / "trace.csv").write_text("time [ms],force [nN],sd [nN]\n" + rows)
    spec = _write(tmp_path, """\
        name: ka_trace
        set: paper
        parameters:
          - {param: ka, scale: [0.8, 1.5]}
        targets:
          - {id: trace, data: force_trace, file: trace.csv, protocol: train40.yaml}
        budget:
          trials: 12
          replicates: {series: 8}
          reevaluate: {candidates: 3, factor: 4}
        seed: 2
        """)
    out = tmp_path / "out"
    assert cli.main(["fit", str(spec), "--out", str(out), "--jobs", "2", "--no-figures"]) == 0
    doc = json.loads((out / "fit.json").read_text())
    jsonschema.validate(doc, report.schema())
    t = doc["targets"][0]
    assert t["rule"] == "wls" and len(t["data"]["rows"]) == 5
    # the objective is the weighted sum of squares over the rows, from the rows fit.json gives
    chi2 = sum(((r["model"] - r["data"]) / r["sd"]) ** 2 for r in t["data"]["rows"])
    assert t["value"] == pytest.approx(chi2, rel=1e-9) and doc["best"]["objective"] == pytest.approx(chi2, rel=1e-9)
    assert [r["data"] for r in t["data"]["rows"]] == pytest.approx(list(mean), rel=1e-5)  # nN read as pN
    f = doc["best"]["parameters"]["ka"]["factor"]
    lo, hi = doc["uncertainty"]["ka"]["interval95"]
    assert abs(f - 1.2) < 0.1, doc["uncertainty"]
    assert lo <= 1.2 <= hi, doc["uncertainty"]


@pytest.mark.parametrize("name", ["fv_data", "trace_data"])
def test_the_shipped_data_examples_load(name):
    s = fspec.load(REPO / "config" / "fit" / "examples" / f"{name}.yaml")
    (t,) = s.targets
    assert t.rule == "wls" and t.data.n >= 4 and t.data.file.is_file()
    if name == "fv_data":  # P/P0 loads, um/s read as nm/s x 1000
        assert s.simulations == [("base", "data_isotonic", "fv_40hz")] and t.data.normalise["load"]["by"] == "T0_ref"
        assert t.data.y[0] == pytest.approx(1.3205e3)
    else:  # s read as ms, kPa as a ratio to the last row
        assert list(t.data.x[:2]) == pytest.approx([10.0, 25.0]) and t.data.y[-1] == pytest.approx(1.0)


def test_data_scores_are_the_weighted_squares_of_the_models_own_runs(tmp_path):
    """evaluate's rows against the same runs made directly: an F-V table in
    P/P0 (x T0_ref) with its velocities by row 0, and a trace in P/P0 of the
    40 Hz isometric plateau (the clamp_force statistic: the clamps' mean)."""
    import numpy as np

    from myofiber.fit import evaluate
    from myofiber.protocols import paper as ens
    from myofiber.protocols import simulate as sim

    s = fspec.load(_data(tmp_path, "load [P/P0],velocity [1],sd [1]\n0.2,1.0,0.05\n0.4,0.5,0.05\n",
                         extra=", normalise: {load: {by: T0_ref}, velocity: {by: row, row: 0}}"))
    point, seed = {"q_bind": 1.1}, 17
    res = evaluate.evaluate(s, point, seed)["targets"]["my_fv"]
    ps = params.resolve("paper", (), ["q_bind*=1.1"])
    v = ens.isotonic_ensemble(ps, 40.0, [0.2 * ps["T0_ref"], 0.4 * ps["T0_ref"]], 2, seed)["velocity"].values
    m = np.nanmean(v, axis=1)
    model = m / m[0]
    assert [r["model"] for r in res["rows"]] == pytest.approx(list(model), rel=1e-12)
    assert res["value"] == pytest.approx(float(np.sum(((model - [1.0, 0.5]) / 0.05) ** 2)), rel=1e-12)
    assert res["score"] == pytest.approx(math.sqrt(res["value"]))

    (tmp_path / "train40.yaml").write_text(TRAIN)
    s = fspec.load(_data(tmp_path, "time [ms],force [1],sd [1]\n25,0.4,0.1\n100,0.9,0.1\n", spec=TRACE_SPEC,
                         extra=", protocol: train40.yaml, normalise: {force: {by: isometric_plateau, frequency: 40}}"))
    assert s.simulations == [("base", "isometric", 40.0), ("base", "data_protocol", "my_fv")]
    res = evaluate.evaluate(s, point, seed)["targets"]["my_fv"]
    p0 = float(ens.isometric_ensemble(ps, 40.0, 2, seed)["isometric_force"].values.mean())
    ds = sim.simulate(str(tmp_path / "train40.yaml"), ps, 2, seed)
    f = ds["force"].values.mean(axis=0)
    model = np.interp([25.0, 100.0], ds["time"].values, f) / p0
    assert [r["model"] for r in res["rows"]] == pytest.approx(list(model), rel=1e-12)
    assert res["met"] == bool(np.all(np.abs((model - [0.4, 0.9]) / 0.1) <= 2))
