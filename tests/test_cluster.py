"""The quick DAG, run as a cluster would run it (issue 12): every job
submitted through snakemake-executor-plugin-cluster-generic to a stand-in
scheduler (tests/cluster/submit.sh) that starts it as a separate background
process.  profiles/cluster-generic differs from profiles/slurm only in the
executor.  The same run checks what the quick profile must give (issue 11):
every figure of every figure set, the validation report, the attribution
table, non-empty logs and a report with its categories; then dry runs show
that an edit reruns exactly what reads it.  It runs on config/ci.yaml merged
over config/quick.yaml: the quick DAG's shape with fewer jobs and
replicates, sized for CI's two cores."""

import json
import re
from pathlib import Path

import jsonschema
import pytest
import yaml

from snakemake.utils import update_config

from myofiber import attribution, plan
from test_workflow import _edit, _project_copy, _scheduled, _snakemake

# The stand-in scheduler has no queue: poll each second, not every 10 s (the
# default, sized for a real scheduler), so that a finished job frees its slot.
QUICK = ("--profile", "profiles/cluster-generic", "--configfile", "config/quick.yaml", "config/ci.yaml",
         "--seconds-between-status-checks", "1")


def _merged(proj):
    """The run's config: config.yaml, then quick.yaml, then ci.yaml, merged as Snakemake merges them."""
    cfg = {}
    for name in ("config.yaml", "quick.yaml", "ci.yaml"):
        update_config(cfg, yaml.safe_load((proj / "config" / name).read_text()))
    return plan.drop_null_sets(cfg)


def test_profiles_differ_only_in_the_executor():
    root = Path(__file__).resolve().parents[1] / "profiles"
    slurm = yaml.safe_load((root / "slurm" / "config.yaml").read_text())
    generic = yaml.safe_load((root / "cluster-generic" / "config.yaml").read_text())
    own = {"executor", "jobs", "cluster-generic-submit-cmd", "default-resources"}
    assert {k: v for k, v in slurm.items() if k not in own} == {k: v for k, v in generic.items() if k not in own}
    strip = lambda r: {k: v for k, v in r.items() if not k.startswith("slurm_")}  # noqa: E731
    assert strip(slurm["default-resources"]) == generic["default-resources"]


@pytest.fixture(scope="module")
def quick_run(tmp_path_factory):
    proj = _project_copy(tmp_path_factory.mktemp("quick"))
    # `crate` needs everything `all` builds, then records the run (issue 19)
    _snakemake(proj, "crate", *QUICK, timeout=1500)
    return proj


def test_quick_dag_through_a_scheduler_builds_everything(quick_run):
    proj = quick_run
    cfg = _merged(proj)
    root = proj / cfg["output_root"]
    sens = cfg["studies"]["sensitivity"]
    for s in cfg["figure_sets"]:
        names = ["fig2", "fig3", "fig4", "fig5", "fig6", "figS1", "figS2", "figS6"]
        names += list(sens["parameters"].values()) if s in sens["sets"] else []
        for name in names:
            for ext in cfg["figures"]["formats"]:
                assert (root / "figures" / s / f"{name}.{ext}").stat().st_size > 5_000, (s, name, ext)
    assert (root / "figures" / "audit.png").stat().st_size > 5_000
    report = (root / "validation" / "report.md").read_text()
    for s in cfg["figure_sets"]:
        assert s in report
    att = json.loads((root / "attribution" / "attribution.json").read_text())
    jsonschema.validate(att, attribution.schema())
    assert set(att["factors"]) == set(cfg["studies"]["attribution"]["factors"])
    # nothing was written outside the run's own root
    assert {p.name for p in (proj / "results").iterdir()} == {root.name}
    # every job left a log with something in it
    logs = list((root / "logs").rglob("*.log"))
    assert len(logs) > 50
    assert not [p for p in logs if not p.read_text().strip()], "empty logs"
    assert _scheduled(_snakemake(proj, *QUICK, "-n")[1]) == {}


def test_attribution_of_two_factors_is_a_target_of_its_own(quick_run):
    """The CI config's attribution: two factors composing a two-overlay
    reference.  Its table, markdown and matrix, the JSON valid against its
    schema; and its target's DAG holds only its own simulations."""
    proj = quick_run
    cfg = _merged(proj)
    att_cfg = cfg["studies"]["attribution"]
    factors = set(att_cfg["factors"])
    assert len(factors) == 2 and set(cfg["conditions"][att_cfg["reference"]]["overlays"]) == factors
    root = proj / cfg["output_root"] / "attribution"
    doc = json.loads((root / "attribution.json").read_text())
    assert doc["factors"]["ref_k10"]["settings"] == {"k10": 500.0}
    ids = {r["target"] for r in doc["rows"]}
    assert {"vb_peak_f40", "clamp_force_f40", "twitch_time_to_peak", "resting_force"} <= ids
    for row in doc["rows"]:
        assert set(row["one_in"]) == set(row["one_out"]) == factors
    assert (root / "attribution.png").stat().st_size > 10_000
    md = (root / "attribution.md").read_text()
    assert all(f in md for f in factors)
    target = str((root / "attribution.json").relative_to(proj))
    sched = _scheduled(_snakemake(proj, *QUICK, "-n", "--forceall", target)[1])
    n = 2 + 2 * len(factors)      # the paper, the reference, each factor in and out
    assert sched == {"isotonic": n * len(att_cfg["frequencies"]), "isometric": n * len(att_cfg["clamp_frequencies"]),
                     "series": n, "attribution": 1}, sched


def test_quick_run_leaves_a_workflow_run_crate(quick_run):
    pytest.importorskip("rocrate.rocrate")
    from test_crate import check_workflow_run_crate

    root = quick_run / _merged(quick_run)["output_root"]
    check_workflow_run_crate(root)
    meta = json.loads((root / "ro-crate-metadata.json").read_text())
    ids = {e["@id"] for e in meta["@graph"]}
    assert "validation/report.md" in ids and "figures/paper-text/work_loop.png" in ids


def test_report_has_its_categories_and_only_pngs(quick_run, tmp_path):
    out = tmp_path / "report.html"
    _, log = _snakemake(quick_run, *QUICK, "--report", str(out))
    html = out.read_text()
    for cat in ("Main figures", "Supplementary", "Validation", "Attribution"):
        assert cat in html, cat
    added = re.findall(r"^Adding (\S+) \(", log, re.M)
    assert "fig3.png" in added and "attribution.md" in added and "report.md" in added
    assert not [a for a in added if a.endswith(".pdf")], added
    assert "Xu &amp; Chen" in html or "Xu & Chen" in html


def test_edits_rerun_exactly_what_reads_them(quick_run):
    proj = quick_run
    cfg = _merged(proj)
    q0 = (proj / "config" / "quick.yaml").read_text()
    freqs = set(cfg["studies"]["motor_units"]["frequencies"]) | {cfg["studies"]["ca_precipitation"]["frequency"]}

    # gamma of one condition: only that condition's simulations, aggregates and figures
    _edit(proj, lambda c: c["conditions"]["paper-text_pi20"].update(overrides=["gamma*=0.9"]))
    sched = _scheduled(_snakemake(proj, *QUICK, "-n")[1])
    assert sched.get("isotonic") == len(freqs)
    assert sched.get("excitation") == 1            # Fig. S6's pi20 excitation run
    assert "series" not in sched and "isometric" not in sched and "attribution" not in sched
    assert sched.get("plot_fig6") == 1 and sched.get("plot_figS6") == 1 and sched.get("validation") == 1
    assert "plot_fig3" not in sched and "plot_fig2" not in sched
    _edit(proj, lambda c: c["conditions"]["paper-text_pi20"].update(overrides=[]))

    # a motor parameter everywhere: every mechanical job, no excitation job
    _edit(proj, lambda c: c.update(overrides=["kh*=1.01"]), "quick.yaml")
    sched = _scheduled(_snakemake(proj, *QUICK, "-n")[1])
    assert "excitation" not in sched and "plot_fig2" not in sched
    n_variants = 2 + 2 * len(cfg["studies"]["attribution"]["factors"])
    assert sched.get("series") == len(cfg["figure_sets"]) * len(cfg["studies"]["series"]["protocols"]) + n_variants
    (proj / "config" / "quick.yaml").write_text(q0)

    # figure style: only the jobs that draw (the plots, and the attribution and
    # Morris gathers, which draw their figures in the configured style)
    _edit(proj, lambda c: c.update(figures={"formats": ["png", "pdf"], "style": {"dpi": 120}}), "quick.yaml")
    sched = _scheduled(_snakemake(proj, *QUICK, "-n")[1])
    drawing = set(sched) - {"all", "attribution", "gsa_morris"}
    assert drawing and all(k.startswith("plot_") for k in drawing), sched
    assert sched.get("attribution") == 1 and sched.get("gsa_morris") == len(cfg["studies"]["global_sensitivity"]["sets"])
    (proj / "config" / "quick.yaml").write_text(q0)
