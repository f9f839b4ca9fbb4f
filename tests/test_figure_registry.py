"""The figure registry (myofiber.figures.registry): what the workflow, the
CLI and the report captions derive from, and the package's boundaries."""

from __future__ import annotations

import inspect
import json
import re
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from myofiber import cli, figures
from myofiber.figures import registry

ROOT = Path(__file__).resolve().parents[1]
SRC = ROOT / "src" / "myofiber"
REPORT = ROOT / registry.CAPTION_DIR
# captions of products that are not figure datasets (tables, study documents)
OTHER_CAPTIONS = {"attribution.rst", "global_sensitivity.rst", "validation.rst", "workflow.rst"}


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


def test_captions_and_registry_agree():
    used = {f.caption for f in registry.FIGURES.values()}
    for f in registry.FIGURES.values():
        assert (REPORT / f.caption).is_file(), f.name
    on_disk = {p.name for p in REPORT.glob("*.rst")}
    assert on_disk - OTHER_CAPTIONS == used  # no caption of a figure that is not registered


def test_every_builder_and_plotter_resolves_and_plots_one_dataset():
    for name, f in registry.FIGURES.items():
        assert callable(f.build) and callable(f.draw), name
        params = list(inspect.signature(f.draw).parameters)
        assert params[1:3] == ["outs", "style"], (name, params)  # one dataset, then where and how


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
