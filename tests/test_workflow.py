"""The Snakemake pipeline: config schema and checks, the DAG, and reruns
after an edit (dry runs; the quick DAG itself runs in test_cluster.py)."""

import copy
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
import yaml
from snakemake.utils import validate

from myofiber import params as P

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"


@pytest.fixture
def config():
    return yaml.safe_load((ROOT / "config" / "config.yaml").read_text())


def _rejects(cfg, *needles):
    with pytest.raises(Exception) as err:
        validate(cfg, str(SCHEMA))
    for n in needles:
        assert n in str(err.value), (n, str(err.value)[:500])


def test_default_config_is_valid(config):
    validate(copy.deepcopy(config), str(SCHEMA))


def test_schema_rejects_misspelt_key(config):
    config["excitation"]["frequncies"] = config["excitation"].pop("frequencies")
    _rejects(config, "frequncies")


def test_schema_rejects_negative_replicates(config):
    config["replicates"]["isotonic"] = -5
    _rejects(config, "-5")


def test_schema_rejects_unknown_overlay(config):
    config["conditions"]["bad"] = {"set": "paper", "overlays": ["refrence"]}
    _rejects(config, "refrence")


def test_schema_rejects_nonpositive_frequency(config):
    config["excitation"]["frequencies"] = [40, 0]
    _rejects(config, "0")


def test_schema_rejects_repeated_frequency(config):
    # issue 12 (5): [40, 40.0] used to fail only after every simulation ran
    config["studies"]["frequency"]["frequencies"] = [20, 40, 40.0]
    _rejects(config, "non-unique")


@pytest.mark.parametrize("name", ["..", "../x", "a/b", ".hidden", "-x"])
def test_schema_rejects_condition_names_that_are_paths(config, name):
    # issue 12 (5): a condition named '..' wrote results/isometric/../f40Hz.nc
    config["conditions"][name] = {"set": "paper"}
    _rejects(config, name)


def test_schema_rejects_output_root_outside_the_workflow(config):
    config["output_root"] = "results/../../elsewhere"
    _rejects(config, "output_root")


def test_schema_overlay_list_matches_overlay_files():
    schema = yaml.safe_load(SCHEMA.read_text())
    assert sorted(schema["$defs"]["overlay"]["enum"]) == P.available_overlays()


def test_every_config_key_has_a_description_and_the_readme_is_current():
    out = subprocess.run([sys.executable, "workflow/scripts/config_readme.py", "--check"], cwd=ROOT,
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr
    rows = [r for r in (ROOT / "config" / "README.md").read_text().splitlines() if r.startswith("| `")]
    assert len(rows) > 40
    assert all(r.split("|")[3].strip() for r in rows), [r for r in rows if not r.split("|")[3].strip()]


def test_conda_env_matches_environment_txt():
    out = subprocess.run([sys.executable, "workflow/scripts/make_env.py", "--check"], cwd=ROOT,
                         capture_output=True, text=True)
    assert out.returncode == 0, out.stderr


# ---- dry runs of copies of the project -------------------------------------------
def _project_copy(tmp_path):
    for name in ("Snakefile", "workflow", "config", "profiles", "tests"):
        src = ROOT / name
        (shutil.copytree if src.is_dir() else shutil.copy)(src, tmp_path / name)
    return tmp_path


def _env():
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    return env


def _snakemake(cwd, *args, ok=True, timeout=900):
    out = subprocess.run([sys.executable, "-m", "snakemake", *args], cwd=cwd, env=_env(),
                         capture_output=True, text=True, timeout=timeout)
    if ok:
        assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    return out.returncode, out.stdout + out.stderr


def _scheduled(text):
    """Job counts from a dry run's job table."""
    if "Nothing to be done" in text:
        return {}
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\w+)\s+(\d+)\s*$", text, re.M)
            if m.group(1) != "total"}


def _edit(proj, fn, name="config.yaml"):
    path = proj / "config" / name
    cfg = yaml.safe_load(path.read_text())
    fn(cfg)
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))


def _outputs(cwd, *args):
    """Every output file of a DAG (dry run, all jobs)."""
    _, text = _snakemake(cwd, "-n", "--forceall", "--quiet", "all", "-p", *args)
    files = set()
    for m in re.finditer(r"--out(?:-\w+)? (.+?)(?: 2>| --|$)", text, re.M):
        files |= set(m.group(1).replace("'", "").split())
    return files


def _fails_naming(proj, *needles):
    code, text = _snakemake(proj, "-n", ok=False)
    assert code != 0
    assert "Traceback" not in text.split("Building DAG")[-1] or all(n in text for n in needles)
    for n in needles:
        assert n in text, (n, text[-2000:])


def test_duplicate_config_key_stops_the_dag(tmp_path):
    proj = _project_copy(tmp_path)
    path = proj / "config" / "config.yaml"
    path.write_text(path.read_text() + "\nseed: 7\n")
    _fails_naming(proj, "duplicate key 'seed'")


def _replicate_refs(node, under=False):
    """The $ref of every replicate count of the schema (a `replicates` key or a value below one)."""
    out = []
    if isinstance(node, dict):
        if under and "$ref" in node:
            out.append(node["$ref"])
        for k, v in node.items():
            out += _replicate_refs(v, under or k == "replicates")
    return out


def test_schema_bounds_are_the_cli_constants():
    # issue 17 (5): one owner of the bounds; a YAML schema cannot import them, so they are pinned here
    from myofiber import limits

    schema = yaml.safe_load(SCHEMA.read_text())
    assert schema["$defs"]["replicate_count"]["maximum"] == limits.MAX_REPLICATES
    style = yaml.safe_load((ROOT / "src" / "myofiber" / "schemas" / "style.schema.yaml").read_text())["properties"]
    workflow_style = schema["properties"]["figures"]["properties"]["style"]["properties"]
    for key, spec in workflow_style.items():  # the workflow may ask for more (dpi >= 50), never for what --style refuses
        assert (spec["type"], spec["maximum"]) == (style[key]["type"], style[key]["maximum"]), key
        assert spec.get("minimum", 0) >= style[key].get("minimum", 0), key
    # every replicate count of the schema is bounded by it
    refs = _replicate_refs(schema["properties"])
    assert len(refs) >= 8 and set(refs) == {"#/$defs/replicate_count"}, refs


def test_schema_refuses_replicates_above_the_cli_bound(config):
    config["replicates"]["isotonic"] = 1_000_000_000
    _rejects(config, "1000000000 is greater than the maximum of 10000")


def test_dry_run_refuses_what_the_jobs_would_refuse(tmp_path):
    # the jobs' own bounds (myofiber.limits, protocols.run_size) stop the DAG; the plan's
    # tests (tests/test_plan.py) cover the other config mistakes without a dry run
    proj = _project_copy(tmp_path)
    _edit(proj, lambda c: c["excitation"].update(frequencies=[40, 5000]))
    _fails_naming(proj, "excitation at 5000 Hz: --frequency 5000 Hz is above 1000 Hz")


def test_injection_through_a_target_gives_no_job():
    # issue 12 (1): the freq wildcard went into the shell unquoted
    code, text = _snakemake(ROOT, "-n", "-p", "results/excitation/paper-text/f40$(touch${IFS}PWNED)Hz.nc", ok=False)
    assert code != 0 and ("MissingRuleException" in text or "No rule to produce" in text)
    assert "--frequency 40$(" not in text
    assert not (ROOT / "PWNED").exists()


def test_default_dry_run_lists_the_full_dag(config):
    # --forceall: the whole DAG, whatever a checkout has already built
    _, text = _snakemake(ROOT, "-n", "--quiet", "rules", "--forceall")
    sched = _scheduled(text)
    st, sets = config["studies"], config["figure_sets"]
    mu, sens, att = st["motor_units"], st["sensitivity"], st["attribution"]
    pairs = set()
    for s, roles in sets.items():
        pairs |= {(s, float(f)) for f in st["frequency"]["frequencies"] + mu["frequencies"]
                  + [mu["t1_frequency"]] + st["audit"]["frequencies"]}
        pairs |= {(roles["phosphate"], float(f)) for f in mu["frequencies"] + [st["ca_precipitation"]["frequency"]]}
        pairs.add((roles["ca_precipitation"], float(st["ca_precipitation"]["frequency"])))
    for s in sens["sets"]:
        pairs |= {(f"{s}-{p}_x{x:g}", float(f)) for p in sens["parameters"] for x in sens["scales"] if x != 1.0
                  for f in sens["frequencies"]}
    variants = 2 + 2 * len(att["factors"])
    assert sched["isotonic"] == len(pairs) + variants * len(att["frequencies"])
    assert sched["series"] == len(sets) * len(st["series"]["protocols"]) + variants
    assert sched["isometric"] == len(sets) * len(st["isometric"]["frequencies"]) + variants * len(
        att["clamp_frequencies"])
    assert sched["excitation"] == len(sets) * (len(config["excitation"]["frequencies"]) + 2)  # + Fig. S6's two
    wl, ls, pr = st["work_loop"], st["length_steps"], config["protocols"]
    assert sched["protocol_study"] == (len(wl["sets"]) * len(wl["frequencies"]) * len(wl["phases"])
                                       + len(ls["sets"]) * len(ls["steps_nm"]))
    n_runs = len(pr["sets"]) * len(pr["files"])
    assert sched["protocol"] == sched["protocol_data"] == sched["plot_protocol"] == n_runs
    n_figs = len(sets) * 8 + len(sens["sets"]) * len(sens["parameters"]) + len(wl["sets"]) + len(ls["sets"])
    assert sched["figure_data"] == n_figs
    assert sum(v for k, v in sched.items()
               if k.startswith("plot_") and k not in ("plot_audit", "plot_protocol")) == n_figs
    assert sched["validation"] == sched["attribution"] == sched["audit_data"] == sched["plot_audit"] == 1


def test_renamed_condition_builds_the_same_dag_under_the_new_name(tmp_path, config):
    """Issue 9: no Python code knows a condition name; renaming one in the
    config renames every file of the DAG and changes nothing else."""
    before = _outputs(ROOT)
    proj = _project_copy(tmp_path)

    def rename(c):
        c["conditions"]["paper_text"] = c["conditions"].pop("paper-text")
        c["figure_sets"] = {("paper_text" if k == "paper-text" else k): v for k, v in c["figure_sets"].items()}
        for study in ("sensitivity", "audit", "work_loop", "length_steps", "global_sensitivity"):
            c["studies"][study]["sets"] = ["paper_text" if s == "paper-text" else s for s in c["studies"][study]["sets"]]
        c["protocols"]["sets"] = ["paper_text" if s == "paper-text" else s for s in c["protocols"]["sets"]]
        c["studies"]["attribution"]["paper"] = "paper_text"
        c["calibrate"]["figure_set"]["like"] = "paper_text"
    _edit(proj, rename)
    after = _outputs(proj)

    def sub(path):
        return re.sub(r"(?<=/)paper-text(?=[/-])", "paper_text", path)
    assert len(before) > 200
    assert {sub(p) for p in before} == after


def test_quick_and_full_dags_share_no_output_file():
    full = _outputs(ROOT)
    quick = _outputs(ROOT, "--profile", "profiles/quick")
    assert full and quick
    assert not full & quick
    assert all(p.startswith("results/quick/") for p in quick)


def test_fig2_pipeline_reruns_exactly_what_an_edit_touches(tmp_path):
    proj = _project_copy(tmp_path)

    def short(c):  # three frequencies, 100 ms
        c["excitation"].update(frequencies=[20, 40, 100], duration_ms=100, sample_ms=0.5, saturation_window_ms=20)
    _edit(proj, short)

    target = "results/figures/paper-text/fig2.png"
    _snakemake(proj, "--cores", "2", target)
    assert (proj / target).stat().st_size > 10_000
    log = proj / "results" / "logs" / "excitation" / "paper-text" / "f40Hz.log"
    assert log.read_text().strip(), "the excitation log is empty"
    assert _scheduled(_snakemake(proj, "-n", target)[1]) == {}

    def overrides(ov):
        return lambda c: c["conditions"]["paper-text"].update(overrides=ov)

    # a motor parameter: the excitation does not read it, nothing reruns
    _edit(proj, overrides(["kh=151"]))
    assert _scheduled(_snakemake(proj, "-n", target)[1]) == {}

    # an excitation parameter: every excitation job, the aggregate and the figure
    _edit(proj, overrides(["gamma*=0.9"]))
    assert _scheduled(_snakemake(proj, "-n", target)[1]) == {"excitation": 3, "figure_data": 1, "plot_fig2": 1}

    # figure style only: just the figure
    _edit(proj, overrides([]))
    _edit(proj, lambda c: c["figures"]["style"].update(font_size=11))
    assert _scheduled(_snakemake(proj, "-n", target)[1]) == {"plot_fig2": 1}


def test_killed_job_leaves_no_complete_output_and_rerun_finishes(tmp_path):
    import signal
    import time

    import xarray as xr

    proj = _project_copy(tmp_path)
    _edit(proj, lambda c: c["replicates"].update(series=60))
    target = "results/series/paper-text/twitch.nc"
    proc = subprocess.Popen([sys.executable, "-m", "snakemake", "--cores", "1", target], cwd=proj, env=_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    log = proj / "results" / "logs" / "series" / "paper-text" / "twitch.log"
    deadline = time.time() + 120
    while not (log.exists() and log.read_text().count("\n") >= 2) and time.time() < deadline:
        time.sleep(0.2)
    assert proc.poll() is None, "the job finished before it could be killed"
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    out = proj / target
    assert not out.exists()
    assert not [p for p in out.parent.glob("*") if p.suffix == ".nc"]
    _snakemake(proj, "--unlock")
    _snakemake(proj, "--cores", "1", target)
    with xr.open_dataset(out) as ds:
        assert ds.sizes["replicate"] == 60
    assert _scheduled(_snakemake(proj, "-n", target)[1]) == {}


SIMULATING = re.compile(r"myofiber (?:batch )?(isotonic|isometric|series|twitch|tetanus|simulate) ")


def _simulating_jobs(text):
    """Job counts, per rule, of the jobs whose command runs a motor simulation (a dry run with -p)."""
    counts = {}
    for block in re.split(r"\n(?=(?:local)?rule \w+:)", text):
        m = re.match(r"(?:local)?rule (\w+):", block)
        if m and SIMULATING.search(block):
            counts[m.group(1)] = counts.get(m.group(1), 0) + 1
    return counts


def test_a_parameter_edit_reruns_every_job_that_simulates_with_it(tmp_path):
    """Every study's simulating jobs hold the resolved values they read, so an
    edit of a motor parameter reruns each of them, the Morris points
    included; the excitation jobs, which do not read it, stay."""
    proj = _project_copy(tmp_path)
    quick = ("--profile", "profiles/quick")
    targets = ("all", "global_sensitivity")
    _, summary = _snakemake(proj, *quick, "--summary", *targets)
    outs = [ln.split("\t")[0] for ln in summary.splitlines() if ln.startswith("results/")]
    assert len(outs) > 100
    for f in outs:
        (proj / f).parent.mkdir(parents=True, exist_ok=True)
        (proj / f).touch()
    _snakemake(proj, *quick, "--touch", "--forceall", *targets)  # records each job's params
    every = _simulating_jobs(_snakemake(proj, *quick, "-n", "-p", "--forceall", *targets)[1])
    assert {"isotonic", "isometric", "series", "gsa_point", "protocol_study"} <= set(every)
    assert _scheduled(_snakemake(proj, *quick, "-n", *targets)[1]) == {}
    paper = proj / "config" / "params" / "paper.yaml"
    text = paper.read_text()
    assert text.count("  kPi:    {value: 250.0,") == 1
    paper.write_text(text.replace("  kPi:    {value: 250.0,", "  kPi:    {value: 260.0,"))
    for target in ("global_sensitivity", "all"):  # the Morris study, then every other study (in `all`)
        jobs = _scheduled(_snakemake(proj, *quick, "-n", target)[1])
        want = _simulating_jobs(_snakemake(proj, *quick, "-n", "-p", "--forceall", target)[1])
        assert want and {r: jobs.get(r, 0) for r in want} == want, (target, jobs, want)
        assert "excitation" not in jobs
