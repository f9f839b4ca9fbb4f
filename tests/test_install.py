"""A normal (non-editable) install works outside the repository:
`pip install .` into a fresh venv, then a run of `myofiber excitation` from
another directory reads the parameter files shipped as package data and
compiles its kernels where the installed package keeps them.

The venv borrows the dependencies of the running environment through a
.pth line (no download); its own site-packages comes first, so the
`myofiber` it imports is the installed copy, not this checkout.  One such
test only: the installed copy compiles its Numba kernels afresh.  The
excitation kernels alone (~40 s) take the same compile-and-cache path as
the engine's (~100 s with them), so the run is an excitation run.
"""

import json
import os
import shutil
import subprocess
import sys
import sysconfig
from pathlib import Path

import pytest
import xarray as xr

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).with_name("data")


def _source_copy(dst: Path) -> Path:
    """The files a build reads, copied so the build leaves nothing in the
    checkout (build/, *.egg-info); the params symlink is kept as a link."""
    dst.mkdir()
    for f in ("pyproject.toml", "README.md", "LICENSE"):
        shutil.copy2(ROOT / f, dst / f)
    shutil.copytree(ROOT / "src", dst / "src", symlinks=True,
                    ignore=shutil.ignore_patterns("__pycache__", "*.egg-info"))
    shutil.copytree(ROOT / "config" / "params", dst / "config" / "params")
    return dst


def test_pip_install_then_a_run_outside_the_checkout(tmp_path):
    src = _source_copy(tmp_path / "src-copy")
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True)
    py = venv / "bin" / "python"
    site = Path(subprocess.run([str(py), "-c", "import sysconfig; print(sysconfig.get_path('purelib'))"],
                               check=True, capture_output=True, text=True).stdout.strip())
    # the running environment's packages (pip, setuptools, numpy, ...) after the venv's own
    (site / "borrowed.pth").write_text(sysconfig.get_path("purelib") + "\n")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "NUMBA_CACHE_DIR")}
    subprocess.run([str(py), "-m", "pip", "install", "--quiet", "--no-deps", "--no-build-isolation",
                    "--no-index", str(src)], check=True, env=env, cwd=tmp_path)
    work = tmp_path / "elsewhere"
    work.mkdir()
    exe = venv / "bin" / "myofiber"
    version = subprocess.run([str(exe), "--version"], check=True, capture_output=True, text=True,
                             env=env, cwd=work).stdout.split()[-1]
    installed = subprocess.run(
        [str(py), "-c", "import importlib.metadata as m, myofiber; "
         "print(m.version('myofiber')); print(myofiber.__file__)"],
        check=True, capture_output=True, text=True, env=env, cwd=work).stdout.split()
    assert version == installed[0]
    assert Path(installed[1]).is_relative_to(venv), installed[1]
    assert (Path(installed[1]).parent / "py.typed").is_file()
    r = subprocess.run([str(exe), "excitation", "--frequency", "100", "--duration-ms", "20", "--out", "t.nc"],
                       capture_output=True, text=True, env=env, cwd=work, timeout=900)
    assert r.returncode == 0, r.stderr[-2000:]
    with xr.open_dataset(work / "t.nc") as ds:
        assert ds.sizes["time"] > 10 and float(ds["Ca_MP"].max()) > float(ds["Ca_MP"][0])  # a spike released Ca
        assert Path(ds.attrs["myofiber_location"]).is_relative_to(venv)
        # the shipped parameter files resolve to the pinned paper set
        stored = (DATA / "resolved_paper.json").read_text().strip()
        assert json.loads(ds.attrs["parameters"]) == json.loads(stored)
