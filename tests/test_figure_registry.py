"""The figure registry (myofiber.figures.registry): what the workflow, the
CLI and the report captions derive from, and the package's boundaries."""

from __future__ import annotations

import inspect
import json
import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml
from snakemake.utils import update_config, validate

from myofiber import cli, figures
from myofiber.figures import registry

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "myofiber"
REPORT = ROOT / registry.CAPTION_DIR


@pytest.fixture(scope="module")
def config():
    return yaml.safe_load((ROOT / "config" / "config.yaml").read_text())


def test_registry_imports_neither_matplotlib_nor_xarray():
    code = ("import sys, myofiber.figures.registry as r; r.FIGURES['fig3'].caption; "
            "print(sorted(m for m in ('matplotlib', 'xarray') if m in sys.modules))")
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]"


def test_no_module_outside_the_package_imports_matplotlib():
    pattern = re.compile(r"^\s*(import matplotlib|from matplotlib)", re.M)
    outside = [p.relative_to(SRC) for p in SRC.rglob("*.py")
               if "figures" not in p.relative_to(SRC).parts and pattern.search(p.read_text())]
    assert outside == []
    inside = [p.name for p in (SRC / "figures").glob("*.py") if pattern.search(p.read_text())]
    assert "registry.py" not in inside and "data.py" not in inside and inside  # the plotting side does


def _rule_captions():
    """{caption file: where} of the captions the rule files and the Snakefile
    name themselves (products that are no registered figure, and the
    workflow's own caption)."""
    out = {}
    for smk in [ROOT / "Snakefile", *sorted((ROOT / "workflow" / "rules").glob("*.smk"))]:
        for name in re.findall(r"(?:caption=|^report:\s*)[f]?\"(?:\.\./report/|workflow/report/)([^\"{}]+)\"",
                               smk.read_text(), re.M):
            out.setdefault(name, smk.name)
    return out


def test_every_figure_has_a_caption_and_every_caption_file_a_user():
    for f in registry.FIGURES.values():
        assert f.caption.strip(), f.name
        assert (REPORT / f.caption_file).is_file(), (f.name, f.caption_file)
        if registry.is_caption_file(f.caption):
            assert f.report_params == {}, f.name
        else:  # its text goes through the generic caption, as a param of its plot rule
            assert f.caption_file == registry.TEXT_CAPTION and f.report_params == {"caption": f.caption}
    rules = _rule_captions()
    # the protocol figure's rule names its caption file itself: the registry's
    proto = re.search(r'rule plot_protocol:.*?caption="\.\./report/([^"]+)"',
                      (ROOT / "workflow" / "rules" / "protocols.smk").read_text(), re.S)
    assert proto and proto.group(1) == registry.FIGURES["protocol"].caption_file
    assert "workflow.rst" in rules and "validation.rst" in rules  # the scan finds what the rules name
    for name, where in rules.items():
        assert (REPORT / name).is_file(), (where, name)
    used = {f.caption_file for f in registry.FIGURES.values()} | {registry.TEXT_CAPTION} | set(rules)
    on_disk = {p.name for p in REPORT.iterdir()}
    assert on_disk == used, ("caption files no figure or rule uses", on_disk - used)


def test_caption_text_and_caption_files_are_told_apart():
    assert registry.is_caption_file("fig3.rst") and registry.is_caption_file("figS6.rst")
    for text in ("Fig. 7: see sensitivity.rst", "(a) force.rst", "", "a b.rst", "../fig3.rst"):
        assert not registry.is_caption_file(text), text


def _config(quick=False):
    cfg = yaml.safe_load((ROOT / "config" / "config.yaml").read_text())
    if quick:
        update_config(cfg, yaml.safe_load((ROOT / "config" / "quick.yaml").read_text()))
    validate(cfg, str(ROOT / "workflow" / "schemas" / "config.schema.yaml"))  # fills defaults, as the Snakefile
    return cfg


def _render(caption_file, config, rule="", params=None, wildcards=None):
    """A caption as `snakemake --report` renders it (snakemake.report: Jinja2
    with `snakemake` = the job's object, then reST to HTML), but failing on
    a missing config key or wildcard, and on a reST warning, where the
    report would print a blank or a system message."""
    from docutils.core import publish_parts
    from jinja2 import Environment, StrictUndefined
    from snakemake.iocontainers import InputFiles, Log, OutputFiles, Params, ResourceList, Snakemake, Wildcards

    smk = Snakemake(InputFiles(), OutputFiles(), Params(fromdict=params or {}), Wildcards(fromdict=wildcards or {}),
                    1, ResourceList(), Log(), config, rule, None)
    env = Environment(trim_blocks=True, lstrip_blocks=True, undefined=StrictUndefined)
    text = env.from_string((REPORT / caption_file).read_text()).render(snakemake=smk, categories=[], files=[])
    with warnings.catch_warnings():  # docutils' notice on `writer_name`, which Snakemake passes
        warnings.simplefilter("ignore", PendingDeprecationWarning)
        html = publish_parts(text, writer_name="html",
                             settings_overrides={"halt_level": 2, "report_level": 5})["body"]
    return text, html


def test_a_text_caption_reaches_the_report_through_the_generic_file():
    text = "Fig. X: *efficiency* against the load, mean ± sem (``studies.frequency``)."
    fig = registry.Figure("figX", "Fig. X", registry.SUPP, "a", text, "series:figS1_data", "series:figS1")
    assert fig.caption_file == registry.TEXT_CAPTION
    _, html = _render(fig.caption_file, _config(), "plot_figX", dict(builder="figX", **fig.report_params),
                      {"figset": "paper-text"})
    assert "<em>efficiency</em> against the load, mean ± sem" in html
    assert 'literal">studies.frequency</' in html
    with pytest.raises(Exception, match="caption"):  # a rule without the param: no blank caption
        _render(fig.caption_file, _config(), "plot_figX", {"builder": "figX"})


def _plot_jobs(cfg):
    """(caption file, rule, params, wildcards) of every figure the workflow
    plots for a config, as the rules of figures.smk and protocols.smk name them."""
    table = registry.figure_table(cfg)
    for s, jobs in table.items():
        for name, job in jobs.items():
            yield (job.figure.caption_file, f"plot_{name}", dict(job.figure.report_params, builder=job.figure.name),
                   {"figset": s})
    audit = registry.audit_job(cfg).figure
    yield audit.caption_file, "plot_audit", dict(audit.report_params), {}
    proto = registry.FIGURES["protocol"]
    for s in cfg["protocols"]["sets"]:
        for f in cfg["protocols"]["files"]:
            yield proto.caption_file, "plot_protocol", dict(proto.report_params), \
                {"condition": s, "pname": Path(f).stem}


@pytest.mark.parametrize("quick", [False, True], ids=["config", "quick"])
def test_every_caption_renders_under_the_shipped_configs(quick):
    cfg = _config(quick)
    seen = set()
    for caption_file, rule, params, wildcards in _plot_jobs(cfg):
        text, html = _render(caption_file, cfg, rule, params, wildcards)
        assert text.strip() and html.strip(), (rule, wildcards)  # e.g. a scan the caption has no entry for
        if caption_file == registry.TEXT_CAPTION:
            assert text.strip() == params["caption"], rule
        seen.add(caption_file)
    # the captions of the other products, with the wildcards of their rules
    gs = cfg["studies"]["global_sensitivity"]["sets"]
    others = {"validation.rst": {}, "attribution.rst": {}, "workflow.rst": {},
              "global_sensitivity.rst": {"gset": gs[0]} if gs else None}
    assert set(others) | seen | {registry.TEXT_CAPTION} == {p.name for p in REPORT.glob("*.rst")}
    for caption_file, wildcards in others.items():
        if wildcards is not None:
            text, _ = _render(caption_file, cfg, params={}, wildcards=wildcards)
            assert text.strip(), caption_file


@pytest.mark.parametrize("quick", [False, True], ids=["config", "quick"])
def test_the_config_names_only_registered_figures_and_builds_all(quick):
    """The config keys that name figures (the scans' names) name registered
    ones, drawn by the scan plotter; and the shipped configs build every
    registered figure (the `sensitivity` record is the builder drawn under the
    scans' names, never a figure of its own)."""
    cfg = _config(quick)
    scans = set(cfg["studies"]["sensitivity"]["parameters"].values())
    for name in scans:
        assert name in registry.FIGURES, f"studies.sensitivity.parameters names {name!r}, not a registered figure"
        assert registry.FIGURES[name].plotter == registry.FIGURES["sensitivity"].plotter, name
        assert registry.FIGURES[name].caption == registry.FIGURES["sensitivity"].caption, name
    built = {name for jobs in registry.figure_table(cfg).values() for name in jobs}
    built |= {"audit"} | ({"protocol"} if cfg["protocols"]["files"] and cfg["protocols"]["sets"] else set())
    assert scans <= built
    assert built == set(registry.FIGURES) - {"sensitivity"}


def test_the_records_panels_are_those_of_the_default_config():
    """A figure whose panels follow the config (one column per frequency)
    reports under the default config the panels its record names."""
    for s, jobs in registry.figure_table(_config()).items():
        for name, job in jobs.items():
            assert job.panels == job.figure.panels or name != job.figure.name, (s, name, job.panels)
            if job.figure.name == "sensitivity":  # a scan reports its own record's panels
                assert job.panels == registry.FIGURES[name].panels, (s, name)


def test_every_builder_and_plotter_resolves_and_plots_one_dataset():
    for name, f in registry.FIGURES.items():
        assert callable(f.build) and callable(f.draw), name
        params = inspect.signature(f.draw).parameters
        assert list(params)[1:3] == ["outs", "style"], (name, list(params))  # one dataset, then where and how
        assert params["outs"].default is None and params["style"].default is None, name  # None: the Figure back


def test_the_old_pairs_still_unpack_with_a_warning():
    with pytest.warns(DeprecationWarning):
        builder, plotter = figures.FIGURES["fig3"]
    assert builder is figures.fig3_data and plotter is figures.fig3


def test_table_options_fit_the_builders(config):
    """Every option the workflow passes is one the builder takes, and every
    required one is there (else the job would fail at run time)."""
    table = registry.figure_table(config)
    assert set(table) == set(config["figure_sets"])
    for s, jobs in table.items():
        for name, job in jobs.items():
            fn = job.figure.build
            params = set(inspect.signature(inspect.unwrap(fn)).parameters) - {"paths"}
            opts = job.builder_options
            assert set(opts) <= params, (s, name, set(opts) - params)
            assert set(getattr(fn, "required_options", ())) <= set(opts), (s, name)
            json.dumps(opts)  # the workflow passes them as JSON
            assert job.inputs and all(isinstance(i, registry.Input) for i in job.inputs)


def test_table_follows_the_config(config):
    st = config["studies"]
    table = registry.figure_table(config)
    s, roles = next(iter(config["figure_sets"].items()))
    fig6 = table[s]["fig6"]
    conds = {i.condition for i in fig6.inputs}
    assert conds == {roles["phosphate"], s}  # the curves and the T1 reference
    assert fig6.options["reference_condition"] == s and fig6.options["condition"] == roles["phosphate"]
    sens = st["sensitivity"]
    for set_name in config["figure_sets"]:
        scans = {n for n, j in table[set_name].items() if j.figure.name == "sensitivity"}
        assert scans == (set(sens["parameters"].values()) if set_name in sens["sets"] else set())
        assert ("work_loop" in table[set_name]) == (set_name in st["work_loop"]["sets"])
    audit = registry.audit_job(config)
    assert audit.options == {"conditions": st["audit"]["sets"], "frequencies": st["audit"]["frequencies"]}
    assert {i.kind for i in audit.inputs} == {"fv", "series"}


def test_a_config_the_figures_cannot_follow_is_a_value_error(config):
    bad = json.loads(json.dumps(config))
    bad["studies"]["work_loop"]["sets"] = ["nowhere"]
    with pytest.raises(ValueError, match="studies.work_loop.sets names 'nowhere'"):
        registry.figure_table(bad)
    # a config without a protocol study draws no figure of it, and is no error
    less = json.loads(json.dumps(config))
    del less["studies"]["work_loop"], less["studies"]["length_steps"]
    assert not any({"work_loop", "length_steps"} & set(jobs) for jobs in registry.figure_table(less).values())
    bad = json.loads(json.dumps(config))
    s = next(iter(bad["studies"]["sensitivity"]["parameters"]))
    bad["studies"]["sensitivity"]["parameters"][s] = "fig3"  # a scan under the name of another figure
    with pytest.raises(ValueError, match="'fig3' is made by both"):
        registry.figure_table(bad)


def test_cli_knows_exactly_the_registry(capsys, tmp_path):
    assert cli.main(["figure", "fig99", str(tmp_path / "x.nc"), "--out", str(tmp_path / "x.png")]) == 2
    err = capsys.readouterr().err
    assert "unknown figure 'fig99'" in err and all(n in err for n in registry.FIGURES)
    assert "Traceback" not in err


def _protocol_ds(x_load):
    t = np.arange(0.0, 200.0, 1.0)
    force = 100.0 + 50.0 * np.sin(t / 20.0)
    data = {"force_mean": ("time", force), "force_sem": ("time", np.full_like(t, 1.0)),
            "x_load_mean": ("time", x_load(t)), "x_load_sem": ("time", np.zeros_like(t)),
            "R_active_mean": ("time", np.tanh(t / 50.0)), "R_active_sem": ("time", np.zeros_like(t))}
    x = x_load(t)
    data["length_varies"] = ((), np.int8(np.ptp(x) > 1e-6))
    data["n"] = ((), np.int32(3))
    return xr.Dataset(data, coords={"time": ("time", t, {"long_name": "time"})}, attrs={"protocol_name": "p"})


def test_protocol_figure_leaves_out_a_constant_trace():
    held = figures.protocol_plot(_protocol_ds(lambda t: np.full_like(t, -3.0)), None)
    assert len(held.axes) == 2  # force and R_active; the held position is said in the title
    assert "constant at -3 nm" in held._suptitle.get_text()
    moving = figures.protocol_plot(_protocol_ds(lambda t: np.sin(t / 30.0)), None)
    assert len(moving.axes) == 4  # three traces and the force-length loop


def test_attribution_matrix_follows_the_style(tmp_path):
    from PIL import Image

    from myofiber.figures.attribution import draw_matrix

    row = {"target": "eta_peak_f40", "unit": "1", "paper": {"value": 0.3, "sem": 0.01, "n": 4},
           "reference": {"value": 0.2, "sem": 0.01, "n": 4},
           "one_in": {"k10": {"value": 0.25, "sem": 0.01, "n": 4, "shift_sem": 0.005}},
           "one_out": {"k10": {"value": 0.29, "sem": 0.01, "n": 4, "shift_sem": 0.005}}}
    doc = {"rows": [row], "provenance": {"git_commit": "abc", "git_dirty": "false"}}
    sizes = {}
    for dpi in (40, 80):
        out = tmp_path / f"m{dpi}.png"
        assert draw_matrix(doc, [out], {"dpi": dpi}) == [out]
        im = Image.open(out)
        sizes[dpi] = im.size
        assert round(im.info["dpi"][0]) == dpi and im.text["git_commit"] == "abc"
    assert sizes[80][0] > 1.8 * sizes[40][0]
