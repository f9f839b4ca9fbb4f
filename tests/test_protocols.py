"""Protocols as data (issue 16): protocol files load, check and compile;
bad files stop before anything runs with one line naming the file, the
phase and the key; the built-in definitions of the paper's protocols give
the same sample paths as the direct functions; a file no one has seen runs
from the CLI; the registry is the one list."""

from __future__ import annotations

import json
import math
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from myofiber import cli, excitation as ex, observables as obs
from myofiber import protocols as P
from myofiber.params import resolve
from myofiber.protocols import paper, registry, schedule, simulate

ROOT = Path(__file__).resolve().parents[1]


@pytest.fixture(scope="module")
def ps():
    return resolve("paper")


def _spec(text, name="p.yaml"):
    return schedule.load_text(textwrap.dedent(text), name)


GOOD = """
name: probe
phases:
  - name: pre
    duration_ms: 50
    control: {mode: length}
  - name: stim
    duration_ms: 40
    control: {mode: length}
    stimulus: {spikes_ms: [0, 10]}
"""


# ---- compiling ----------------------------------------------------------------------
def test_every_builtin_compiles_for_both_sets():
    for set_name in ("paper", "reference"):
        p = resolve(set_name)
        for e in registry.REGISTRY:
            c = paper.builtin(e.name, p)
            assert c.name == e.name
            assert c.record_ms[0] == c.t0_ms and c.record_ms[-1] == c.duration_ms
            assert np.all(np.diff(c.record_ms) > 0)


def test_every_builtin_file_meets_the_schema():
    # a job reads the shipped files without the schema check (schedule._builtin)
    from myofiber.yamlio import loads_strict

    for e in registry.REGISTRY:
        text = schedule.builtin_path(e.name).read_text()
        assert schedule.schema_error(loads_strict(text, e.name), e.name) is None, e.name
    bad = loads_strict(schedule.builtin_path("twitch").read_text(), "twitch")
    bad["phases"][0]["bogus"] = 1
    assert "bogus" in schedule.schema_error(bad, "twitch")


def test_builtin_schedules_match_the_direct_protocols(ps):
    """The isotonic file's train is the activation's, its t_off the loading
    end; the tetanus's spikes are the direct function's shifted by t_pre."""
    c = paper.builtin("isotonic", ps, frequency_hz=60.0, load_pN=80.0)
    act = P.activation(ps, 60.0, ps["loading_duration"])
    assert np.array_equal(c.spikes_ms, act.spikes) and c.t_off_ms == act.t_off_ms and c.t0_ms == act.t_ms
    assert c.segments[0].load_pN == 80.0 and c.segments[0].ramp_pN_per_s == ps["load_rate"]
    te = paper.builtin("tetanus", ps)
    stim = P.tetanus_stimulus(ps)
    t_pre = ps["t_pre"] * 1e3
    assert np.array_equal(te.spikes_ms, stim.spikes_ms + t_pre) and te.t_off_ms == stim.t_off_ms + t_pre
    assert np.array_equal(te.record_s, np.arange(te.record_s.size) * ps["record_dt"])
    assert np.array_equal(te.time_ms, te.record_s * 1e3 - t_pre)


def test_parameter_references_convert_units(ps):
    # t_pre is in s, the key in ms; a variable set from the command line wins
    c = schedule.compile_protocol(_spec("""
        name: u
        variables: {hold_ms: 30}
        phases:
          - {duration_ms: $t_pre, control: {mode: length}}
          - {duration_ms: $hold_ms, control: {mode: length}}
        """), ps, {"hold_ms": 12.5})
    assert c.phases[0].t_end_ms == ps["t_pre"] * 1000.0
    assert c.phases[1].t_end_ms - c.phases[1].t_start_ms == 12.5


def test_trains_continue_repeat_and_cut(ps):
    c = schedule.compile_protocol(_spec("""
        name: t
        phases:
          - {duration_ms: 100, control: {mode: excitation}, stimulus: {train: {frequency_hz: 40}}}
          - {duration_ms: 100, control: {mode: length}, stimulus: {continue: true}}
          - duration_ms: 300
            control: {mode: length}
            stimulus: {train: {frequency_hz: 100, start_ms: 10, stop_ms: 40, repeat_every_ms: 100}}
        """), ps)
    first = ex.spike_train(40, 0.0, 200.0)
    bursts = np.concatenate([ex.spike_train(100, 210.0 + k * 100, 240.0 + k * 100) for k in range(3)])
    assert np.array_equal(c.spikes_ms, np.concatenate([first, bursts]))
    assert c.t_off_ms == 440.0  # the last train's stop, no spike after it
    assert c.t0_ms == 100.0 and len(c.segments) == 2


# ---- bad files: one error naming the file, phase and key -----------------------------
BAD = [
    ("unknown key", GOOD.replace("control: {mode: length}\n  - name: stim", "control: {mode: length}\n    colour: red\n  - name: stim"),
     ["phase 1 (pre)", "colour"]),
    ("misspelt control key", GOOD.replace("stimulus: {spikes_ms: [0, 10]}", "stimulus: {spike_ms: [0, 10]}"),
     ["phase 2 (stim)", "spike_ms"]),
    ("wrong type", GOOD.replace("duration_ms: 40", "duration_ms: forty"), ["phase 2 (stim)", "duration_ms"]),
    ("non-finite", GOOD.replace("duration_ms: 40", "duration_ms: .inf"), ["phase 2 (stim)", "duration_ms", "finite"]),
    ("zero duration", GOOD.replace("duration_ms: 40", "duration_ms: 0"), ["phase 2 (stim)", "duration_ms", "> 0"]),
    ("frequency <= 0", GOOD.replace("{spikes_ms: [0, 10]}", "{train: {frequency_hz: -5}}"),
     ["phase 2 (stim)", "frequency_hz", "> 0"]),
    ("spike outside its phase", GOOD.replace("[0, 10]", "[0, 45]"), ["phase 2 (stim)", "spikes_ms[1]", "outside"]),
    ("unsorted spikes", GOOD.replace("[0, 10]", "[10, 5]"), ["phase 2 (stim)", "increasing"]),
    ("empty phases", "name: probe\nphases: []\n", ["phases"]),
    ("duplicate key", GOOD.replace("    duration_ms: 40\n", "    duration_ms: 40\n    duration_ms: 41\n"),
     ["duplicate key 'duration_ms'"]),
    ("force without a load", GOOD.replace("control: {mode: length}\n    stimulus", "control: {mode: force}\n    stimulus"),
     ["phase 2 (stim)", "load_pN"]),
    ("excitation after motors", GOOD.replace("duration_ms: 40\n    control: {mode: length}",
                                             "duration_ms: 40\n    control: {mode: excitation}"),
     ["phase 2 (stim)", "before the first mechanical phase"]),
]


@pytest.mark.parametrize("what,text,needles", BAD, ids=[b[0] for b in BAD])
def test_bad_protocol_files_are_refused_naming_the_key(ps, tmp_path, capsys, what, text, needles):
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    out = tmp_path / "out.nc"
    rc = cli.main(["simulate", str(f), "--replicates", "1", "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert rc == 2, what
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    assert str(f) in err, err
    for n in needles:
        assert n in err, (what, err)
    assert not out.exists()


@pytest.mark.parametrize("argv,needle", [
    (["isotonic", "--frequency", "40", "--load-pN", "100", "--param", "record_dt=1e-9"], "record"),
    (["tetanus", "--param", "tetanus_frequency=1e7"], "frequency_hz"),
    (["twitch", "--param", "twitch_after=1e6"], "record"),
])
def test_protocol_quantities_from_params_are_bounded(tmp_path, capsys, argv, needle):
    out = tmp_path / "o.nc"
    rc = cli.main([*argv, "--replicates", "1", "--out", str(out)])
    err = capsys.readouterr().err.strip()
    assert rc == 2 and len(err.splitlines()) == 1 and needle in err, err
    assert not out.exists()


# ---- the same sample paths through the files -----------------------------------------
def test_builtin_files_give_the_direct_sample_paths(ps):
    """The isotonic and twitch definitions, run by the one entry, are bit
    for bit the direct functions (benchmarks/bitcheck.py checks every array
    of more cases against the previous commit)."""
    seed = np.random.SeedSequence([5, 2])
    act = P.activation(ps, 40.0, ps["loading_duration"])
    a, _ = P.isotonic(ps, act, 150.0, seed)
    c = paper.builtin("isotonic", ps, frequency_hz=40.0, load_pN=150.0)
    b, _ = schedule.run_replicate(c, ps, np.random.SeedSequence([5, 2]))
    a2, _ = P.prestimulated(ps, P.twitch_stimulus(ps), np.random.SeedSequence([5, 3]))
    b2, _ = schedule.run_replicate(paper.builtin("twitch", ps), ps, np.random.SeedSequence([5, 3]))
    for x, y in ((a, b), (a2, b2)):
        for f in ("t", "x_load", "force", "R_active", "n_attached", "atp_cum", "cycle_swing"):
            assert np.array_equal(getattr(x, f), getattr(y, f), equal_nan=True), f
        assert x.diagnostics["n_events"] == y.diagnostics["n_events"] > 0


# ---- a file no one has seen, from the CLI --------------------------------------------
DOUBLET = """
name: {name}
seed_label: pair
time_origin: stim
record_ms: 1
phases:
  - name: pre
    duration_ms: 200
    control: {{mode: length}}
  - name: stim
    duration_ms: 120
    control: {{mode: length}}
    stimulus: {{spikes_ms: {spikes}}}
"""


@pytest.fixture(scope="module")
def doublet_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("doublet")
    out = {}
    for name, spikes in (("doublet", "[0, 10]"), ("singlet", "[0]")):
        f = d / f"{name}.yaml"
        f.write_text(DOUBLET.format(name=name, spikes=spikes))
        out[name] = d / f"{name}.nc"
        assert cli.main(["simulate", str(f), "--replicates", "24", "--seed", "2", "--jobs", "2",
                         "--condition", "base", "--out", str(out[name])]) == 0
    return out


def test_doublet_exceeds_the_single_spike(doublet_files):
    """Force over the first 80 ms after the onset: the doublet's exceeds the
    single spike's by far more than the sem of the difference (paired seeds)."""
    def window(ds):
        t = ds["time"].values
        return ds["force"].sel(time=t[(t >= 0) & (t <= 80)]).mean("time").values
    dd = window(xr.open_dataset(doublet_files["doublet"])) - window(xr.open_dataset(doublet_files["singlet"]))
    sem = dd.std(ddof=1) / math.sqrt(dd.size)
    assert dd.mean() > 4 * sem and dd.mean() > 0


def test_simulate_file_is_cf_clean_with_the_protocol_in_its_provenance(doublet_files, capsys):
    ds = xr.open_dataset(doublet_files["doublet"])
    for name in ("force", "x_load", "R_active", "n_attached", "atp_cum"):
        assert ds[name].dims == ("replicate", "time") and ds[name].attrs["units"]
        m = ds[f"{name}_mean"]
        assert m.attrs["cell_methods"] == "realization: mean"
        assert set(m.attrs["ancillary_variables"].split()) == {f"{name}_sd", f"{name}_sem", f"{name}_n"}
    text = (ROOT / "tests").exists() and ds.attrs["protocol_text"]
    assert "spikes_ms: [0, 10]" in text
    assert len(ds.attrs["protocol_sha256"]) == 64
    assert json.loads(ds.attrs["protocol"])["kind"] == "doublet"
    assert ds.attrs["title"].startswith("myofiber doublet protocol ensemble")
    assert cli.main(["provenance", str(doublet_files["doublet"])]) == 0
    lineage = json.loads(capsys.readouterr().out)
    assert lineage["protocol_sha256"] == ds.attrs["protocol_sha256"] and "spikes_ms" in lineage["protocol_text"]


def test_cumulative_atp_counts_the_hydrolyses(doublet_files):
    ds = xr.open_dataset(doublet_files["doublet"])
    atp = ds["atp_cum"].values
    assert (np.diff(atp, axis=1) >= 0).all() and atp[:, 0].max() == 0 and atp[:, -1].min() > 0


# ---- the work loop and the length step --------------------------------------------------
def test_loop_work_of_an_ellipse_is_its_area():
    # x = A cos(w t), F = F0 + B sin(w t): the fibre shortens while it pulls harder,
    # and does work pi A B per cycle (the trapezoid rule converges to it)
    t = np.linspace(0.0, 1.0, 20001)
    A, B = 7.0, 3.0
    x, F = A * np.cos(2 * np.pi * t), 50.0 + B * np.sin(2 * np.pi * t)
    assert obs.loop_work(F, x) == pytest.approx(np.pi * A * B, rel=1e-6)
    assert obs.loop_work(50.0 + 2.0 * x, x) == pytest.approx(0.0, abs=1e-8)  # an elastic element does none
    r = obs.work_loop_cycles(t * 1000.0, np.tile(F, 1), x, np.linspace(0, 10, t.size), 0.0, 500.0, 2, 83.0)
    assert r["net_work"].sum() == pytest.approx(np.pi * A * B, rel=1e-6)
    assert r["atp"].sum() == pytest.approx(10.0)


def test_length_step_forces_from_a_synthetic_trace():
    t = np.round(np.arange(-30.0, 10.0, 0.01), 6)
    f = np.where(t < 0, 100.0, 80.0 + 10.0 * (1 - np.exp(-np.maximum(t, 0) / 0.5)))
    r = obs.length_step_forces(t, f, 0.0, 20.0, (2.0, 4.0))
    # T2: the mean of 90 - 10 exp(-t / 0.5) over [2, 4] ms
    t2 = 90.0 - 10.0 * 0.5 * (math.exp(-4.0) - math.exp(-8.0)) / 2.0
    assert r["T0"] == 100.0 and r["T1"] == 80.0 and r["T2"] == pytest.approx(t2, abs=1e-3)
    with pytest.raises(ValueError, match="not a record time"):
        obs.length_step_forces(t, f, 0.005, 20.0, (2.0, 4.0))


WORK_LOOP_ZERO = """
name: {name}
analysis: {{kind: work_loop, phase: loops, settle_cycles: 1}}
phases:
  - name: pre
    duration_ms: 100
    control: {{mode: length}}
  - name: loops
    duration_ms: 600
    control: {{mode: length{sine}}}
    stimulus: {{train: {{frequency_hz: 60, start_ms: 150, stop_ms: 250, repeat_every_ms: 200}}}}
"""


def test_a_work_loop_of_amplitude_zero_is_the_isometric_hold(ps):
    """Same stimulus, independent seeds: mean force and ATP rate of the loop
    phase agree within 4 sem; the loop's net work is exactly 0."""
    zero = _spec(WORK_LOOP_ZERO.format(name="wl0", sine=", sine: {amplitude_nm: 0, frequency_hz: 5, phase_deg: 90}"))
    hold = _spec(WORK_LOOP_ZERO.format(name="hold", sine="").replace(
        "analysis: {kind: work_loop, phase: loops, settle_cycles: 1}\n", ""))
    a = simulate.simulate(zero, ps, 8, base_seed=1, jobs=2)
    b = simulate.simulate(hold, ps, 8, base_seed=1, jobs=2)
    assert np.all(a["cycle_work"].values == 0.0)
    sel = a["time"].values >= 0

    def stats(ds):
        f = ds["force"].values[:, sel].mean(axis=1)
        atp = ds["atp_cum"].values[:, sel]
        rate = (atp[:, -1] - atp[:, 0]) / 0.6
        return f, rate
    for x, y in zip(stats(a), stats(b)):
        sem = math.sqrt(x.var(ddof=1) / x.size + y.var(ddof=1) / y.size)
        assert abs(x.mean() - y.mean()) < 4 * sem + 1e-12


# ---- the registry is the one list ------------------------------------------------------
def test_registry_drives_schema_validation_titles_and_cli():
    from myofiber import io, validation

    schema = yaml.safe_load((ROOT / "workflow/schemas/config.schema.yaml").read_text())
    enum = schema["properties"]["studies"]["properties"]["series"]["properties"]["protocols"]["items"]["enum"]
    assert list(enum) == list(registry.SERIES)
    assert set(validation.NEEDS) <= set(registry.names())
    for e in registry.REGISTRY:
        assert schedule.builtin_path(e.name).is_file(), e.name
        ds = xr.Dataset(attrs={"protocol": json.dumps({"kind": e.name})})
        assert e.title in io._title(ds)
    help_text = cli.build_parser()._subparsers._group_actions[0].choices["simulate"].description
    for e in registry.REGISTRY:
        assert e.name in help_text
    for kind in registry.ANALYSES:
        assert callable(registry.analysis(kind))


def test_new_protocol_needs_no_code(tmp_path):
    """Copying a built-in file and editing it is enough: a force step then a
    length hold (modes switched in one run), run through the library."""
    text = """
    name: force_then_hold
    phases:
      - {duration_ms: 300, control: {mode: excitation}, stimulus: {train: {frequency_hz: 100}}}
      - {duration_ms: 100, control: {mode: force, load_pN: 40}, stimulus: {continue: true}}
      - {duration_ms: 50, control: {mode: length}, stimulus: {continue: true}}
    """
    ps = resolve("paper")
    ds = simulate.simulate(_spec(text), ps, 2, base_seed=3)
    x = ds["x_load"].values
    t = ds["time"].values
    hold = t >= 400.0
    # held where the force phase left it, while the force phase moved it
    assert np.all(np.isnan(x[:, 0]) | (np.abs(x[:, hold] - x[:, hold][:, :1]) < 1e-9).all(axis=1))
    assert np.all(ds["slipped"].values == 0) and np.ptp(x[:, ~hold], axis=1).min() > 1.0


def test_burst_phase_and_onset_are_inverses():
    """The work loop's burst phase (cycles from the start of shortening) and
    its onset in ms: one definition each way, and each undoes the other."""
    from myofiber.protocols import work_loop

    period = 250.0
    for phase in (-0.45, -0.25, -0.1, 0.0, 0.1, 0.25, 0.5):
        start = work_loop.burst_start_ms(phase, period)
        assert 0.0 <= start < period
        assert work_loop.burst_phase(start, period) == pytest.approx(phase, abs=1e-12)
    for start in (0.0, 50.0, 125.0, 126.0, 249.0):
        assert work_loop.burst_start_ms(work_loop.burst_phase(start, period), period) == pytest.approx(start)
    assert work_loop.burst_phase(0.75 * period, period) == pytest.approx(-0.25)  # still stretched
