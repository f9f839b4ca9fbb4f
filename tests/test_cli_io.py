"""CLI and NetCDF provenance (issue 2, point 4)."""

import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from myofiber import cli, io
from myofiber import params as P


def _run(tmp_path, *args):
    out = tmp_path / "e.nc"
    rc = cli.main(["excitation", *args, "--out", str(out)])
    return rc, out


def test_excitation_file_has_variables_units_and_provenance(tmp_path):
    rc, out = _run(tmp_path, "--set", "reference", "--frequency", "40", "--duration-ms", "20",
                   "--sample-ms", "1", "--param", "gamma*=1.01")
    assert rc == 0
    ds = xr.open_dataset(out)
    for v in ("V", "r_open", "Ca_TMP", "Ca_BMP", "Ca_TSR", "Ca_GSR", "Ca_MP", "R_active", "C0", "O4", "D2", "A"):
        assert v in ds and "units" in ds[v].attrs, v
    assert ds["time"].attrs["units"] == "ms" and ds.sizes["time"] == 21
    for key in ("git_commit", "git_dirty", "parameters", "parameters_hash", "command",
                "software_versions", "created", "parameter_recipe"):
        assert key in ds.attrs, key
    ps = P.resolve("reference", overrides=["gamma*=1.01"])
    assert ds.attrs["parameters_hash"] == ps.hash()
    assert json.loads(ds.attrs["parameters"])["gamma"] == pytest.approx(0.175 * 1.01)
    assert json.loads(ds.attrs["parameter_recipe"]) == {"set": "reference", "overlays": [],
                                                        "overrides": ["gamma*=1.01"]}
    # reference starts from the section-10 state: A = 5 uM, no rest
    assert ds["A"].values[0] == 5.0 and ds["Ca_BMP"].values[0] == 35.0
    ds.close()


def test_paper_starts_from_rest_and_zero_frequency_means_no_stimulation(tmp_path):
    rc, out = _run(tmp_path, "--frequency", "0", "--duration-ms", "10", "--sample-ms", "1")
    assert rc == 0
    ds = xr.open_dataset(out)
    np.testing.assert_allclose(ds["V"].values, -80.0)
    np.testing.assert_allclose(ds["R_active"].values, ds["R_active"].values[0], rtol=1e-9)
    assert ds["Ca_MP"].values[0] == pytest.approx(0.49, rel=0.02)
    ds.close()


@pytest.mark.parametrize("args, needle", [
    (["--param", "kR=-1"], "kR"),
    (["--param", "nosuch=1"], "nosuch"),
    (["--overlay", "nosuch"], "nosuch"),
    (["--param", "kR=2[1/s]"], "1/s"),
    (["--duration-ms", "0"], "--duration-ms"),
])
def test_bad_input_is_a_clear_error_and_writes_nothing(tmp_path, capsys, args, needle):
    base = {"--frequency": "40", "--duration-ms": "5", "--sample-ms": "1"}
    for k in list(base):
        if k in args:
            del base[k]
    argv = [x for kv in base.items() for x in kv] + args
    rc, out = _run(tmp_path, *argv)
    assert rc == 2
    assert needle in capsys.readouterr().err
    assert not out.exists() and not list(tmp_path.iterdir())


def test_atomic_write_leaves_nothing_on_failure(tmp_path):
    class Boom(xr.Dataset):
        __slots__ = ()

        def to_netcdf(self, *a, **k):
            open(a[0], "w").write("partial")
            raise RuntimeError("killed mid-write")

    # a failed write is an OSError naming the target and the reason (issue 17)
    with pytest.raises(OSError, match="killed mid-write") as err:
        io.write_netcdf(Boom({"x": ("t", [1.0])}), tmp_path / "out.nc")
    assert err.value.filename == str(tmp_path / "out.nc")
    assert list(tmp_path.iterdir()) == []


def test_lineage_walks_inputs(tmp_path):
    a = tmp_path / "a.nc"
    io.write_netcdf(xr.Dataset({"x": ("t", [1.0])}, attrs=io.provenance(P.resolve(), "make a")), a)
    b = tmp_path / "b.nc"
    io.write_netcdf(xr.Dataset({"y": ("t", [2.0])}, attrs=io.provenance(None, "make b", inputs=[str(a)])), b)
    lin = io.lineage(b)
    assert lin["inputs"][0]["file"] == str(a)
    assert lin["inputs"][0]["parameters_hash"] == P.resolve().hash()


@pytest.mark.parametrize("argv", [["--help"], ["isotonic", "--help"], ["series", "--help"], ["provenance", "--help"]])
def test_help_imports_no_plotting_data_or_engine_module(argv):
    """The CLI imports a command's heavy modules when the command runs: its
    help (and parsing) loads neither matplotlib nor xarray nor the engine."""
    import subprocess
    import sys

    code = ("import sys\nfrom myofiber import cli\ntry:\n    cli.main(sys.argv[1:])\nexcept SystemExit:\n    pass\n"
            "print(sorted(m for m in ('matplotlib', 'xarray', 'myofiber.engine', 'myofiber.io') "
            "if m in sys.modules), file=sys.stderr)")
    r = subprocess.run([sys.executable, "-c", code, *argv], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert r.stderr.strip().splitlines()[-1] == "[]"


@pytest.mark.skipif(not Path("/proc/self/task").is_dir(), reason="counts threads in /proc")
@pytest.mark.parametrize("user", [None, "2"])
def test_the_command_starts_no_blas_threads_unless_the_user_asks(user):
    """`myofiber` (cli.run) sets OPENBLAS_NUM_THREADS=1 before NumPy loads,
    so NumPy's OpenBLAS starts no spinning thread; a value the user set is
    kept."""
    import os
    import subprocess
    import sys

    code = ("import os\nfrom myofiber import cli\n"
            "def probe():\n    import numpy\n"
            "    print(os.environ['OPENBLAS_NUM_THREADS'], len(os.listdir('/proc/self/task')))\n    return 0\n"
            "cli.main = probe\ncli.run()")
    env = {k: v for k, v in os.environ.items() if k != "OPENBLAS_NUM_THREADS"}
    if user:
        env["OPENBLAS_NUM_THREADS"] = user
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env)
    assert r.returncode == 0, r.stderr
    value, threads = r.stdout.split()
    assert value == (user or "1")
    if user is None:
        assert threads == "1"  # the main thread alone


def test_the_old_name_of_the_excitation_run_warns_and_gives_the_same_dataset():
    from myofiber.protocols import paper

    ps = P.resolve()
    with pytest.warns(DeprecationWarning, match="excitation_trace"):
        old = io.to_dataset(ps, 40.0, 5.0, 1.0)
    new = paper.excitation_trace(ps, 40.0, 5.0, 1.0)
    xr.testing.assert_identical(old, new)
