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


@pytest.mark.parametrize("argv", [["isotonic", "--frequency", "40", "--load-pN", "100"], ["isometric", "--frequency", "40"],
                                  ["twitch"]])
def test_a_simulation_job_runs_without_xarray_pandas_or_jsonschema(argv, tmp_path):
    """The paper's simulation commands build a Record and write it with
    netCDF4: their start-up pays for none of xarray, pandas (0.3 s),
    jsonschema (the shipped protocols are checked here, not in each job)
    or matplotlib, and the file they write reads back."""
    import subprocess
    import sys

    out = tmp_path / "o.nc"
    code = ("import sys\nfrom myofiber import cli\nrc = cli.main(sys.argv[1:])\n"
            "print(rc, sorted(m for m in ('xarray', 'pandas', 'jsonschema', 'matplotlib') if m in sys.modules), "
            "file=sys.stderr)")
    short = ["--param", "activation_duration=0.1", "--param", "loading_duration=0.2", "--param", "t_pre=0.06",
             "--param", "twitch_after=0.05", "--param", "isometric_duration=0.1", "--param", "isometric_average=0.05"]
    r = subprocess.run([sys.executable, "-c", code, *argv, "--replicates", "2", *short, "--out", str(out)],
                       capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, r.stderr
    assert r.stderr.strip().splitlines()[-1] == "0 []"
    ds = xr.open_dataset(out).load()
    assert ds.sizes["replicate"] == 2 and json.loads(ds.attrs["protocol"])["kind"] == argv[0]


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


# ---- myofiber batch: several commands in one process -------------------------------------------
def _exc(out, freq):
    return ["excitation", "--frequency", str(freq), "--duration-ms", "20", "--sample-ms", "1", "--out", str(out)]


def test_a_batch_writes_what_its_commands_write_alone(tmp_path):
    alone = [tmp_path / "a20.nc", tmp_path / "a40.nc", tmp_path / "a_iso.nc"]
    batch = [tmp_path / "b20.nc", tmp_path / "b40.nc", tmp_path / "b_iso.nc"]
    iso = ["isotonic", "--frequency", "40", "--load-pN", "100", "--replicates", "1", "--seed", "3", "--out"]
    for out, cmd in zip(alone, [_exc(alone[0], 20), _exc(alone[1], 40), iso + [str(alone[2])]]):
        assert cli.main(cmd) == 0
    assert cli.main(["batch", *_exc(batch[0], 20), "--then", *_exc(batch[1], 40), "--then",
                     *iso, str(batch[2])]) == 0
    for a, b in zip(alone, batch):
        da, db = xr.open_dataset(a), xr.open_dataset(b)
        assert da.equals(db), a.name
        # each file's history names its own command, not the batch
        assert db.attrs["history"].split(": ", 1)[-1].startswith("myofiber " + ("isotonic" if "iso" in b.name
                                                                                else "excitation"))
        assert "myofiber batch" not in db.attrs["history"] and "--then" not in db.attrs["history"]


@pytest.mark.parametrize("argv, needle", [
    (["batch"], "an empty command"),
    (["batch", "excitation", "--out", "x.nc", "--then"], "an empty command"),
    (["batch", "batch", "excitation", "--out", "x.nc"], "cannot hold another batch"),
])
def test_a_batch_without_commands_or_inside_a_batch_is_refused(capsys, argv, needle):
    assert cli.main(argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and needle in err[0], err


def test_a_batch_parses_every_command_before_it_runs_one_and_stops_at_the_first_failure(tmp_path, capsys):
    first, second, third = tmp_path / "1.nc", tmp_path / "2.nc", tmp_path / "3.nc"
    with pytest.raises(SystemExit) as exc:  # argparse's own error, about the second command
        cli.main(["batch", *_exc(first, 20), "--then", *_exc(second, 40), "--sampel-ms", "2"])
    assert exc.value.code == 2 and not first.exists()
    assert "--sampel-ms" in capsys.readouterr().err
    # the second fails when it runs (its own check of --sample-ms): the third does not run
    bad = [*_exc(second, 40)[:-2], "--sample-ms", "0", "--out", str(second)]
    rc = cli.main(["batch", *_exc(first, 20), "--then", *bad, "--then", *_exc(third, 40)])
    err = capsys.readouterr().err
    assert rc == 2 and first.exists() and not second.exists() and not third.exists()
    assert "myofiber excitation: error:" in err and "command 2 of 3 (excitation) exited 2; the 1 after it" in err
