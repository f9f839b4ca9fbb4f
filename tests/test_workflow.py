"""The Snakemake pipeline: config schema, DAG, and reruns after an edit."""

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


def test_quick_config_merged_is_valid(config):
    quick = yaml.safe_load((ROOT / "config" / "quick.yaml").read_text())
    config.update(quick)
    validate(config, str(SCHEMA))


def test_schema_rejects_unknown_overlay(config):
    config["conditions"]["bad"] = {"set": "paper", "overlays": ["refrence"]}
    _rejects(config, "refrence")


def test_schema_rejects_nonpositive_frequency(config):
    config["excitation"]["frequencies"] = [40, 0]
    _rejects(config, "0")


def test_schema_overlay_list_matches_overlay_files():
    schema = yaml.safe_load(SCHEMA.read_text())
    assert sorted(schema["$defs"]["overlay"]["enum"]) == P.available_overlays()


def _project_copy(tmp_path):
    for name in ("Snakefile", "workflow", "config", "profiles"):
        src = ROOT / name
        (shutil.copytree if src.is_dir() else shutil.copy)(src, tmp_path / name)
    return tmp_path


def _snakemake(cwd, *args):
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    env.pop("MYOFIBER_CONFIG", None)
    out = subprocess.run([sys.executable, "-m", "snakemake", *args], cwd=cwd, env=env,
                         capture_output=True, text=True, timeout=900)
    assert out.returncode == 0, out.stdout[-3000:] + out.stderr[-3000:]
    return out.stdout + out.stderr


def _scheduled(text):
    """Job counts from a dry run's job table."""
    if "Nothing to be done" in text:
        return {}
    return {m.group(1): int(m.group(2)) for m in re.finditer(r"^(\w+)\s+(\d+)\s*$", text, re.M)
            if m.group(1) != "total"}


def _set_overrides(proj, overrides):
    path = proj / "config" / "config.yaml"
    cfg = yaml.safe_load(path.read_text())
    cfg["conditions"]["baseline"]["overrides"] = overrides
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))


def test_fig2_pipeline_reruns_exactly_what_an_edit_touches(tmp_path):
    proj = _project_copy(tmp_path)
    # keep the run short: three frequencies, 100 ms
    path = proj / "config" / "config.yaml"
    cfg = yaml.safe_load(path.read_text())
    cfg["excitation"].update(frequencies=[20, 40, 100], duration_ms=100, sample_ms=0.5)
    cfg["excitation"]["saturation_window_ms"] = 20
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))

    target = "results/figures/fig2.png"
    _snakemake(proj, "--cores", "2", target)
    assert (proj / target).stat().st_size > 10_000
    assert _scheduled(_snakemake(proj, "-n", target)) == {}

    # a motor parameter: the excitation does not read it, nothing reruns
    _set_overrides(proj, ["kh=151"])
    assert _scheduled(_snakemake(proj, "-n", target)) == {}

    # an excitation parameter: every excitation job, the aggregate and the figure
    _set_overrides(proj, ["gamma*=0.9"])
    assert _scheduled(_snakemake(proj, "-n", target)) == {"excitation": 3, "fig2_data": 1, "fig2": 1}

    # figure style only: just the figure
    _set_overrides(proj, [])
    cfg = yaml.safe_load(path.read_text())
    cfg["figures"]["style"]["font_size"] = 11
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    assert _scheduled(_snakemake(proj, "-n", target)) == {"fig2": 1}


def test_killed_job_leaves_no_complete_output_and_rerun_finishes(tmp_path):
    import signal
    import time

    proj = _project_copy(tmp_path)
    path = proj / "config" / "config.yaml"
    cfg = yaml.safe_load(path.read_text())
    cfg["replicates"]["series"] = 60
    path.write_text(yaml.safe_dump(cfg, sort_keys=False))
    target = "results/series/baseline/twitch.nc"
    env = dict(os.environ)
    env["PATH"] = str(Path(sys.executable).parent) + os.pathsep + env.get("PATH", "")
    proc = subprocess.Popen([sys.executable, "-m", "snakemake", "--cores", "1", target], cwd=proj, env=env,
                            stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, start_new_session=True)
    log = proj / "results" / "logs" / "series" / "baseline" / "twitch.log"
    deadline = time.time() + 120
    while not log.exists() and time.time() < deadline:
        time.sleep(0.2)
    time.sleep(3.0)  # the job is simulating now
    assert proc.poll() is None, "the job finished before it could be killed"
    os.killpg(proc.pid, signal.SIGKILL)
    proc.wait()
    out = proj / target
    assert not out.exists()
    assert not [p for p in out.parent.glob("*") if p.suffix == ".nc"]
    _snakemake(proj, "--unlock")
    _snakemake(proj, "--cores", "1", target)
    import xarray as xr
    with xr.open_dataset(out) as ds:
        assert ds.sizes["replicate"] == 60
    assert _scheduled(_snakemake(proj, "-n", target)) == {}


def test_quick_profile_builds_everything_and_reruns_what_an_edit_touches(tmp_path):
    """Issue 5: the quick profile produces every figure and the report; an
    edited parameter reruns the jobs that read it (and their aggregates and
    figures), a style edit only the figures."""
    proj = _project_copy(tmp_path)
    _snakemake(proj, "--profile", "profiles/quick")
    figs = proj / "results" / "figures"
    for name in ("fig2", "fig3", "fig4", "fig5", "fig6", "figS1", "figS2", "figS3", "figS4", "figS5",
                 "figS6", "audit"):
        for ext in ("png", "pdf"):
            assert (figs / f"{name}.{ext}").stat().st_size > 5_000, (name, ext)
    assert "| twitch time to peak (ms) |" in (proj / "results" / "validation" / "report.md").read_text()
    assert _scheduled(_snakemake(proj, "--profile", "profiles/quick", "-n")) == {}

    quick = proj / "config" / "quick.yaml"
    q0 = quick.read_text()
    cfg = yaml.safe_load(q0)
    # gamma of one condition: only that condition's simulations rerun
    cfg["conditions"] = yaml.safe_load((proj / "config" / "config.yaml").read_text())["conditions"]
    cfg["conditions"]["pi20"]["overrides"] = ["gamma*=0.9"]
    quick.write_text(yaml.safe_dump(cfg, sort_keys=False))
    sched = _scheduled(_snakemake(proj, "--profile", "profiles/quick", "-n"))
    n_loads = len(cfg["loads_TB"])
    pi_freqs = set(cfg["studies"]["phosphate"]["frequencies"]) | {100}
    assert sched.get("isotonic") == len(pi_freqs) * n_loads
    assert sched.get("fv") == len(pi_freqs)
    assert sched.get("excitation") == 1            # Fig. S6's pi20 excitation run
    assert "series" not in sched and "isometric" not in sched
    assert sched.get("figure_data") == 2 and sched.get("plot_fig6") == 1 and sched.get("plot_figS6") == 1
    assert "plot_fig3" not in sched and "fig2" not in sched

    # a motor parameter everywhere: every mechanical job, no excitation job
    cfg = yaml.safe_load(q0)
    cfg["overrides"] = ["kh*=1.01"]
    quick.write_text(yaml.safe_dump(cfg, sort_keys=False))
    sched = _scheduled(_snakemake(proj, "--profile", "profiles/quick", "-n"))
    assert "excitation" not in sched and "fig2" not in sched
    assert sched.get("series") == 2 * len(cfg["studies"]["series"]["conditions"])

    # figure style: only the plots
    cfg = yaml.safe_load(q0)
    cfg["figures"] = {"formats": ["png", "pdf"], "style": {"dpi": 120}}
    quick.write_text(yaml.safe_dump(cfg, sort_keys=False))
    sched = _scheduled(_snakemake(proj, "--profile", "profiles/quick", "-n"))
    assert set(sched) - {"all"} == {"fig2"} | {f"plot_{n}" for n in ("fig3", "fig4", "fig5", "fig6", "figS1", "figS2",
                                                                  "figS3", "figS4", "figS5", "figS6", "audit")}


def test_default_dry_run_lists_the_full_dag(config):
    # --forceall: the whole DAG, whatever a checkout has already built
    sched = _scheduled(_snakemake(ROOT, "-n", "--quiet", "rules", "--forceall"))
    st = config["studies"]
    sens = st["sensitivity"]
    pairs = {(st["frequency"]["condition"], f) for f in st["frequency"]["frequencies"] + [40, 100]}
    pairs |= {(st["phosphate"]["condition"], f) for f in st["phosphate"]["frequencies"] + [100]}
    pairs |= {(st["ca_precipitation"]["condition"], f) for f in st["ca_precipitation"]["frequencies"]}
    pairs |= {(st["audit"]["condition"], f) for f in st["audit"]["frequencies"] + [40, 100]}
    pairs |= {(f"{p}_x{s:g}", f) for p in sens["parameters"] for s in sens["scales"] if s != 1.0
              for f in sens["frequencies"]}
    assert sched["isotonic"] == len(pairs) * len(config["loads_TB"])
    assert sched["fv"] == len(pairs)
    assert sched["series"] == 2 * len(st["series"]["conditions"])
    assert sched["isometric"] == len(st["isometric"]["conditions"]) * len(st["isometric"]["frequencies"])
    assert sched["excitation"] == len(config["excitation"]["frequencies"]) + 2   # + Fig. S6's two
    assert sched["figure_data"] == 11 and sched["validation"] == 1 and sched["fig2"] == 1
    assert all(sched.get(f"plot_{n}") == 1 for n in ("fig3", "fig4", "fig5", "fig6", "figS1", "figS2",
                                                     "figS3", "figS4", "figS5", "figS6", "audit"))
