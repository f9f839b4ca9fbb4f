"""Bad input and faults at the CLI boundary (issue 12; docs/reliability.md).
Each test feeds the input that used to misbehave at b1752cd and asserts the
clear outcome: exit 2 (130 for an interrupt), one line naming the culprit,
no traceback, nothing written."""

import json
import math
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from myofiber import cli, io
from myofiber import params as P
from myofiber import yamlio

SRC = str(Path(__file__).resolve().parents[1] / "src")


def _fails(capsys, argv, needle, tmp_path=None, code=2):
    """Run the CLI in-process: exit `code`, one stderr line containing
    `needle`, no traceback, and (if given) nothing left in tmp_path but
    what was there before."""
    before = set(tmp_path.rglob("*")) if tmp_path is not None else set()
    try:
        rc = cli.main(argv)
    except SystemExit as exc:  # argparse's own errors
        rc = exc.code
    err = capsys.readouterr().err
    assert rc == code, err
    lines = [ln for ln in err.splitlines() if ln.strip() and not ln.startswith(("usage:", " "))]
    assert len(lines) == 1, err
    assert needle in lines[0], err
    assert "Traceback" not in err
    if tmp_path is not None:
        assert set(tmp_path.rglob("*")) == before, "something was written"
    return lines[0]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("inputs")
    ex, iso = d / "ex.nc", d / "iso.nc"
    assert cli.main(["excitation", "--frequency", "40", "--duration-ms", "5", "--sample-ms", "1",
                     "--out", str(ex)]) == 0
    assert cli.main(["isotonic", "--frequency", "40", "--load-pN", "150", "--replicates", "1",
                     "--out", str(iso)]) == 0
    return {"ex": ex, "iso": iso}


EXC = ["excitation", "--frequency", "40", "--duration-ms", "5", "--sample-ms", "1"]
ISO = ["isotonic", "--frequency", "40", "--load-pN", "150", "--replicates", "1"]


# ---- finding 2: non-finite values --------------------------------------------
@pytest.mark.parametrize("extra, needle", [
    (["--param", "gamma=1e400"], "'gamma' must be finite"),
    (["--param", "gamma=inf"], "'gamma' must be finite"),
    (["--param", "gamma*=inf"], "scale factor 'inf' must be finite"),
    (["--param", "ap_window=-inf"], "'ap_window' must be finite"),
])
def test_non_finite_parameters_exit_2(tmp_path, capsys, extra, needle):
    _fails(capsys, ISO + extra + ["--out", str(tmp_path / "x.nc")], needle, tmp_path)


@pytest.mark.parametrize("argv, needle", [
    (["isotonic", "--frequency", "40", "--load-pN", "inf", "--replicates", "1"], "argument --load-pN: must be a finite"),
    (["isotonic", "--frequency", "nan", "--load-pN", "100"], "argument --frequency: must be a finite"),
    (["excitation", "--frequency", "40", "--duration-ms", "5", "--sample-ms", "inf"], "argument --sample-ms"),
])
def test_non_finite_cli_values_exit_2(tmp_path, capsys, argv, needle):
    _fails(capsys, argv + ["--out", str(tmp_path / "x.nc")], needle, tmp_path)


def test_nan_observable_without_a_slip_is_an_error_not_a_result():
    from myofiber import checks

    ds = xr.Dataset({"velocity": (("load", "replicate"), [[1.0, np.nan], [np.nan, 2.0]]),
                     "slipped": (("load", "replicate"), np.array([[0, 1], [0, 0]], np.int8))},
                    coords={"load": [100.0, 200.0]})
    with pytest.raises(ValueError, match=r"velocity is not finite at load 200.0, replicate 0 without a slip"):
        checks.finite_results(ds, ["velocity"], "isotonic")
    ds["velocity"][1, 0] = 3.0  # the only NaN is a slipped run: fine
    checks.finite_results(ds, ["velocity"], "isotonic")


# ---- finding 3: unbounded CLI values --------------------------------------------
@pytest.mark.parametrize("argv, needle", [
    (["excitation", "--frequency", "1e9", "--duration-ms", "5"], "above 1000 Hz"),
    (["excitation", "--frequency", "40", "--duration-ms", "inf"], "argument --duration-ms"),
    (["excitation", "--frequency", "40", "--duration-ms", "50", "--sample-ms", "80"], "--sample-ms 80 exceeds --duration-ms 50"),
    (["excitation", "--frequency", "40", "--duration-ms", "1e9", "--sample-ms", "0.1"], "records, above"),
    (ISO[:-1] + ["1000000000"], "--replicates must be in [1, 10000]"),
    (["isotonic", "--frequency", "40", "--load-pN", "150", "--replicates", "2", "--jobs", "16"], "--jobs must be in [1, 2]"),
    (ISO + ["--jobs", "0"], "--jobs must be in [1, 1]"),
    (ISO + ["--param", "h_max=10", "--param", "h_ap=10"], "h_max * ap_decay_rate <= 1 fails"),
    (["isotonic", "--frequency", "40", "--load-pN", "100", "100.0"], "lists a load twice"),
    (ISO + ["--seed", "-1"], "argument --seed: must be >= 0"),
])
def test_out_of_range_cli_values_exit_2(tmp_path, capsys, argv, needle):
    _fails(capsys, argv + ["--out", str(tmp_path / "x.nc")], needle, tmp_path)


def test_frequency_bound_follows_h_ap(tmp_path, capsys):
    # the bound is derived from the parameters, not a constant: a finer h_ap allows more
    _fails(capsys, EXC[:2] + ["1500"] + EXC[3:] + ["--out", str(tmp_path / "x.nc")], "above 1000 Hz", tmp_path)
    assert cli.main(EXC[:2] + ["1500"] + EXC[3:] + ["--param", "h_ap=0.005", "--out", str(tmp_path / "x.nc")]) == 0


# ---- finding 4: files from the wrong step -----------------------------------------
def test_aggregate_fv_refuses_a_file_without_velocity(tmp_path, capsys, files):
    bad = tmp_path / "novel.nc"
    io.write_netcdf(io.read_netcdf(files["iso"]).drop_vars(["velocity", "velocity_mean"]), bad)
    _fails(capsys, ["aggregate", "fv", str(bad), "--out", str(tmp_path / "fv.nc")],
           f"{bad}: lacks variable(s) velocity, velocity_mean", tmp_path)


def test_aggregate_fv_refuses_another_kind(tmp_path, capsys, files):
    _fails(capsys, ["aggregate", "fv", str(files["ex"]), "--out", str(tmp_path / "fv.nc")],
           f"{files['ex']}: expected a file of kind isotonic, got kind 'excitation'", tmp_path)


def test_figure_refuses_a_simulation_file(tmp_path, capsys, files):
    _fails(capsys, ["figure", "fig3", str(files["iso"]), "--out", str(tmp_path / "f.png")],
           f"{files['iso']}: expected the dataset of fig3, got 'isotonic'", tmp_path)


@pytest.mark.parametrize("content", [b"", b"\x89HDF\r\n\x1a\ngarbage", None])
def test_empty_truncated_or_missing_inputs(tmp_path, capsys, files, content):
    p = tmp_path / "in.nc"
    if content is not None:
        p.write_bytes(content)
    needle = f"{p}: not a readable NetCDF" if content is not None else f"{p}: no such file"
    _fails(capsys, ["aggregate", "fv", str(p), "--out", str(tmp_path / "fv.nc")], needle, tmp_path)
    _fails(capsys, ["aggregate", "fig2", str(p), "--out", str(tmp_path / "f2.nc")], needle, tmp_path)
    _fails(capsys, ["provenance", str(p)], needle, tmp_path)


def test_truncated_real_file(tmp_path, capsys, files):
    p = tmp_path / "trunc.nc"
    p.write_bytes(files["iso"].read_bytes()[:4000])
    _fails(capsys, ["aggregate", "fv", str(p), "--out", str(tmp_path / "fv.nc")], f"{p}: not a readable NetCDF",
           tmp_path)


def test_provenance_of_a_file_listing_itself_reports_a_cycle(tmp_path, capsys):
    a, b = tmp_path / "a.nc", tmp_path / "b.nc"
    io.write_netcdf(xr.Dataset(attrs={"inputs": json.dumps([str(a)])}), a)
    assert cli.main(["provenance", str(a)]) == 0
    lin = json.loads(capsys.readouterr().out)
    assert lin["inputs"] == [{"file": str(a), "cycle": True}]
    # a longer cycle a -> b -> a
    io.write_netcdf(xr.Dataset(attrs={"inputs": json.dumps(["b.nc"]), "inputs_relative_to": "file"}), a)
    io.write_netcdf(xr.Dataset(attrs={"inputs": json.dumps(["a.nc"]), "inputs_relative_to": "file"}), b)
    lin = io.lineage(a)
    assert lin["inputs"][0]["inputs"][0]["cycle"] is True


# ---- finding 6: output errors before the computation -------------------------------
def test_out_that_is_a_directory_fails_before_computing(tmp_path, capsys):
    (tmp_path / "d").mkdir()
    t0 = time.perf_counter()
    _fails(capsys, ["isotonic", "--frequency", "40", "--load-pN", "150", "--replicates", "50",
                    "--out", str(tmp_path / "d")], f"--out {tmp_path / 'd'}: is a directory", tmp_path)
    # 50 replicates take seconds: nothing ran before the check
    assert time.perf_counter() - t0 < 2.0


def test_out_in_an_unwritable_place(tmp_path, capsys):
    f = tmp_path / "file"
    f.write_text("")
    _fails(capsys, EXC + ["--out", str(f / "x.nc")], f"{f} is not a directory", tmp_path)
    ro = Path("/proc/self")  # read-only even for root
    _fails(capsys, EXC + ["--out", str(ro / "x.nc")], "--out /proc/self/x.nc: cannot write in /proc/self")


def test_figure_outputs_checked_before_drawing(tmp_path, capsys, files):
    # no suffix, and a good file before a bad one: nothing is drawn
    _fails(capsys, ["figure", "fig2", str(files["ex"]), "--out", str(tmp_path / "name")],
           "unknown figure format '(no suffix)'", tmp_path)
    _fails(capsys, ["figure", "fig2", str(files["ex"]), "--out", str(tmp_path / "a.png"), str(tmp_path / "b.xyz")],
           "--out " + str(tmp_path / "b.xyz") + ": unknown figure format 'xyz'", tmp_path)


# ---- CLI boundary: OSError / KeyError / TypeError / ValueError, SIGINT --------------
def test_library_errors_are_one_line_exit_2(tmp_path, capsys, files, monkeypatch):
    from myofiber import ensemble

    for exc, needle in ((KeyError("TB"), "missing entry 'TB' in an input of aggregate"),
                        (TypeError("bad type"), "bad type"),
                        (PermissionError(13, "Permission denied", "/x/y.nc"), "/x/y.nc: Permission denied"),
                        (ZeroDivisionError("float division by zero"), "ZeroDivisionError: float division")):
        def boom(*a, _e=exc, **k):
            raise _e
        monkeypatch.setattr(ensemble, "concat_loads", boom)
        _fails(capsys, ["aggregate", "fv", str(files["iso"]), "--out", str(tmp_path / "fv.nc")], needle, tmp_path)


def _sigint_default():
    # as in a terminal: a child started from a background job of a
    # non-interactive shell inherits SIGINT ignored, and Python then installs
    # no KeyboardInterrupt handler (the test would measure how it was launched)
    signal.signal(signal.SIGINT, signal.SIG_DFL)


def test_sigint_exits_130_with_one_line(tmp_path):
    out = tmp_path / "x.nc"
    env = dict(os.environ, PYTHONPATH=SRC)
    proc = subprocess.Popen([sys.executable, "-m", "myofiber.cli", "isotonic", "--frequency", "40",
                             "--load-pN", "150", "--replicates", "500", "--out", str(out)],
                            stderr=subprocess.PIPE, text=True, env=env, cwd=tmp_path,
                            preexec_fn=_sigint_default)
    # wait until replicates are running (one log line each), then interrupt
    first = proc.stderr.readline()
    assert "replicate 1/500" in first, first
    proc.send_signal(signal.SIGINT)
    err = proc.stderr.read()
    assert proc.wait(timeout=60) == 130
    assert "Traceback" not in err and "SystemError" not in err
    assert err.strip().splitlines()[-1] == "myofiber isotonic: interrupted; nothing written"
    assert not out.exists() and list(tmp_path.iterdir()) == []


def _start(tmp_path, *extra):
    env = dict(os.environ, PYTHONPATH=SRC)
    proc = subprocess.Popen([sys.executable, "-m", "myofiber.cli", "isotonic", "--frequency", "40",
                             "--load-pN", "150", "--replicates", "200", "--jobs", "2", *extra,
                             "--out", str(tmp_path / "x.nc")],
                            stderr=subprocess.PIPE, text=True, env=env, cwd=tmp_path, start_new_session=True,
                            preexec_fn=_sigint_default)
    assert "replicate 1/200" in proc.stderr.readline()
    return proc


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason="needs 2 CPUs for --jobs 2")
def test_sigint_to_the_process_group_with_workers(tmp_path):
    # as a terminal's Ctrl-C: parent and workers all get SIGINT; one line, no worker tracebacks
    proc = _start(tmp_path)
    os.killpg(proc.pid, signal.SIGINT)
    err = proc.stderr.read()
    assert proc.wait(timeout=60) == 130
    assert "Traceback" not in err, err
    assert err.strip().splitlines()[-1] == "myofiber isotonic: interrupted; nothing written"
    assert list(tmp_path.iterdir()) == []


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason="needs 2 CPUs for --jobs 2")
def test_a_killed_worker_is_one_line_and_nothing_written(tmp_path):
    proc = _start(tmp_path)
    kids = subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True, text=True).stdout.split()
    os.kill(int(kids[-1]), signal.SIGKILL)
    err = proc.stderr.read()
    assert proc.wait(timeout=60) == 1
    assert "Traceback" not in err
    assert err.strip().splitlines()[-1].startswith("myofiber isotonic: error: a worker process died")
    assert list(tmp_path.iterdir()) == []


# ---- finding 9 (small ones) and issue 11's CLI section ------------------------------
def test_bench_passes_options_through(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["bench", "--repeat", "1", "--help"])
    assert exc.value.code == 0
    assert "--repeat" in capsys.readouterr().out


def test_version_and_help_show_defaults_and_units(capsys):
    with pytest.raises(SystemExit) as exc:
        cli.main(["--version"])
    assert exc.value.code == 0 and capsys.readouterr().out.strip() == f"myofiber {cli.__version__}"
    with pytest.raises(SystemExit):
        cli.main(["isotonic", "--help"])
    text = " ".join(capsys.readouterr().out.split())
    assert "(default: 100)" in text and "frequency, Hz" in text and "load(s), pN" in text
    assert "example: myofiber isotonic" in text
    for sub in ("excitation", "isometric", "twitch", "tetanus", "aggregate", "figure", "validate",
                "provenance"):
        with pytest.raises(SystemExit):
            cli.main([sub, "--help"])
        assert "example:" in capsys.readouterr().out, sub


@pytest.mark.parametrize("name", ["pi20", "papr"])
def test_set_accepts_only_the_two_sets(tmp_path, capsys, name):
    _fails(capsys, EXC + ["--set", name, "--out", str(tmp_path / "x.nc")],
           f"argument --set: invalid choice: '{name}'", tmp_path)


def test_progress_lines_go_to_the_log(tmp_path, capsys):
    # stderr is not a terminal under pytest: one line per replicate and a summary
    out = tmp_path / "x.nc"
    assert cli.main(["isotonic", "--frequency", "40", "--load-pN", "150", "200", "--replicates", "2",
                     "--seed", "7", "--out", str(out)]) == 0
    lines = capsys.readouterr().err.strip().splitlines()
    assert len(lines) == 5
    assert lines[0].startswith("isotonic 40 Hz load 150 pN replicate 1/2 (seed 7/0): ")
    assert lines[3].startswith("isotonic 40 Hz load 200 pN replicate 2/2 (seed 7/1): ")
    assert all(ln.endswith(("slipped no", "slipped yes")) for ln in lines[:4])
    n_slipped = int(xr.open_dataset(out)["n_slipped"].sum())
    assert f"4 run(s), {n_slipped} slipped" in lines[4] and str(out) in lines[4]


def test_config_dir_option_replaces_the_environment_variable(tmp_path, capsys):
    import shutil

    cfg = tmp_path / "cfg"
    shutil.copytree(P.config_dir() / "params", cfg / "params")
    (cfg / "params" / "overlays" / "mine.yaml").write_text("set: {V0: -70.0}\n")
    out = tmp_path / "x.nc"
    assert cli.main(EXC[:1] + ["--config-dir", str(cfg), "--overlay", "mine"] + EXC[1:] + ["--out", str(out)]) == 0
    assert json.loads(xr.open_dataset(out).attrs["parameters"])["V0"] == -70.0
    capsys.readouterr()  # the success's own summary line
    _fails(capsys, EXC + ["--overlay", "mine", "--out", str(tmp_path / "y.nc")], "unknown overlay 'mine'")
    _fails(capsys, EXC + ["--config-dir", str(tmp_path / "nope"), "--out", str(tmp_path / "y.nc")],
           f"--config-dir {tmp_path / 'nope'}: no params/paper.yaml there")
    (cfg / "params" / "overlays" / "dup.yaml").write_text("set:\n  V0: -70.0\n  V0: -60.0\n")
    _fails(capsys, EXC[:1] + ["--config-dir", str(cfg), "--overlay", "dup"] + EXC[1:] + ["--out", str(out) + "2"],
           "duplicate key 'V0'")


# ---- finding 5 (parameter part): the strict YAML loader ----------------------------
def test_strict_yaml_loader(tmp_path):
    p = tmp_path / "c.yaml"
    p.write_text("a: 1\nb:\n  x: 1\n  x: 2\n")
    with pytest.raises(yamlio.YAMLInputError, match=r"c\.yaml: line 4, column 3: found duplicate key 'x' \(first on line 3\)"):
        yamlio.load_strict(p)
    p.write_text("base: &b {x: 1}\nderived:\n  <<: *b\n  y: 2\nl: [1, 1]\n")
    assert yamlio.load_strict(p) == {"base": {"x": 1}, "derived": {"x": 1, "y": 2}, "l": [1, 1]}
    with pytest.raises(yamlio.YAMLInputError, match="YAML file not found"):
        yamlio.load_strict(tmp_path / "none.yaml")
    with pytest.raises(yamlio.YAMLInputError, match="python/object"):
        yamlio.loads_strict("a: !!python/object:os.system x")


# ---- finding 8: provenance ----------------------------------------------------------
def test_provenance_records_the_given_workdir_and_the_installed_version(tmp_path):
    repo = tmp_path / "wd"
    repo.mkdir()
    git = ["git", "-C", str(repo), "-c", "user.email=t@t", "-c", "user.name=t"]
    subprocess.run(git + ["init", "-q"], check=True)
    (repo / "f").write_text("x")
    subprocess.run(git + ["add", "f"], check=True)
    subprocess.run(git + ["commit", "-qm", "c"], check=True)
    head = subprocess.run(git + ["rev-parse", "HEAD"], capture_output=True, text=True, check=True).stdout.strip()
    out = tmp_path / "x.nc"
    assert cli.main(EXC + ["--workdir-git", str(repo), "--out", str(out)]) == 0
    attrs = xr.open_dataset(out).attrs
    assert attrs["git_commit"] == head and attrs["git_dirty"] == "false"
    assert attrs["git_workdir"] == str(repo.resolve())
    sv = json.loads(attrs["software_versions"])
    assert "myofiber_installed" in sv and sv["myofiber"] == cli.__version__
    assert attrs["myofiber_location"] == str(Path(io.__file__).resolve().parent)
    # outside any repository: unknown, not some other repository's state
    (tmp_path / "plain").mkdir()
    assert io.git_state(tmp_path / "plain") == {"git_commit": "unknown", "git_dirty": "unknown"}


def test_lineage_resolves_inputs_relative_to_the_listing_file(tmp_path, files, monkeypatch, capsys):
    work = tmp_path / "work"
    (work / "res").mkdir(parents=True)
    iso = work / "res" / "iso.nc"
    iso.write_bytes(files["iso"].read_bytes())
    monkeypatch.chdir(work)
    assert cli.main(["aggregate", "fv", "res/iso.nc", "--out", "agg/fv.nc"]) == 0
    attrs = xr.open_dataset(work / "agg" / "fv.nc").attrs
    assert json.loads(attrs["inputs"]) == ["../res/iso.nc"] and attrs["inputs_relative_to"] == "file"
    monkeypatch.chdir(tmp_path)  # from another directory, the input is still found
    capsys.readouterr()
    assert cli.main(["provenance", "work/agg/fv.nc"]) == 0
    lin = json.loads(capsys.readouterr().out)
    assert lin["inputs"][0]["file"] == "work/agg/../res/iso.nc" and "missing" not in lin["inputs"][0]
    assert lin["inputs"][0]["protocol"]


def test_temp_names_carry_host_and_pid_and_stale_ones_are_removed(tmp_path):
    target = tmp_path / "fig.png"
    tmp = io.temp_path(target)
    assert tmp.parent == tmp_path and tmp.suffix == ".png" and f"-{os.getpid()}.tmp" in tmp.name
    # a temp of a dead process of this host (as a SIGKILL leaves it), one of a live one, one of another host
    dead = subprocess.Popen([sys.executable, "-c", "pass"])
    dead.wait()
    stale = tmp.with_name(tmp.name.replace(f"-{os.getpid()}.", f"-{dead.pid}."))
    live = tmp.with_name(tmp.name.replace(f"-{os.getpid()}.", f"-{os.getppid()}."))
    other = tmp_path / f".fig.png.otherhost-{dead.pid}.tmp.png"
    for p in (stale, live, other):
        p.write_text("partial")
    io.temp_path(target)
    assert not stale.exists() and live.exists() and other.exists()


def test_netcdf_write_uses_the_pid_temp(tmp_path, monkeypatch):
    seen = []
    orig = xr.Dataset.to_netcdf

    def spy(self, path, *a, **k):
        seen.append(Path(path).name)
        return orig(self, path, *a, **k)

    monkeypatch.setattr(xr.Dataset, "to_netcdf", spy)
    io.write_netcdf(xr.Dataset({"x": ("t", [1.0])}), tmp_path / "a.nc")
    assert seen and f"-{os.getpid()}.tmp.nc" in seen[0]
    assert [p.name for p in tmp_path.iterdir()] == ["a.nc"]


# ==== issue 17: the second corpus (docs/reliability.md, "Reliability II") ==========
ROOT = Path(__file__).resolve().parents[1]
TARGETS = ROOT / "config" / "validation_targets.yaml"


def _copy(src, dst, edit=None, **attrs):
    """A copy of a NetCDF file, its dataset edited by `edit(ds)` and its attributes by `attrs`."""
    ds = io.read_netcdf(src)
    if edit is not None:
        ds = edit(ds) or ds
    ds.attrs.update(attrs)
    io.write_netcdf(ds, dst)
    return dst


def _unchanged(paths):
    return {p: (p.lstat().st_mode, p.read_bytes() if p.is_file() and not p.is_symlink() else None) for p in paths}


# ---- finding 1: an output destroys an input or a special file ------------------------
def _sock(path):
    import socket

    s = socket.socket(socket.AF_UNIX)
    s.bind(str(path))
    return s


@pytest.mark.parametrize("case", ["validate-md-is-input", "aggregate-out-is-input", "md-and-json-same", "fifo",
                                  "socket", "device", "symlink"])
def test_an_output_is_never_an_input_another_output_or_a_special_file(tmp_path, capsys, files, case):
    inp = tmp_path / "in.nc"
    inp.write_bytes(files["iso"].read_bytes())
    validate = ["validate", str(inp), "--targets", str(TARGETS), "--columns", '{"paper": {"base": "baseline"}}']
    keep = None
    if case == "validate-md-is-input":
        argv, needle = validate + ["--out-md", str(inp)], f"--out-md {inp}: is the input {inp}"
    elif case == "aggregate-out-is-input":
        argv, needle = ["aggregate", "fv", str(inp), "--out", str(tmp_path / "." / "in.nc")], "is the input"
    elif case == "md-and-json-same":
        r = tmp_path / "r.x"
        argv, needle = validate + ["--out-md", str(r), "--out-json", str(r)], f"--out-json {r}: is also --out-md {r}"
    else:
        special = tmp_path / "special"
        if case == "fifo":
            os.mkfifo(special)
            needle = "is a FIFO, not a regular file"
        elif case == "socket":
            keep = _sock(special)
            needle = "is a socket, not a regular file"
        elif case == "device":
            if os.geteuid() != 0:
                pytest.skip("mknod of a device node needs root")
            os.mknod(special, 0o666 | __import__("stat").S_IFCHR, os.makedev(1, 3))  # like /dev/null
            needle = "is a character device, not a regular file"
        else:  # a symlink at --out: refused (an atomic write would replace the link, not its target)
            (tmp_path / "target.nc").write_bytes(b"keep")
            special.symlink_to("target.nc")
            needle = f"--out {special}: is a symbolic link (to target.nc)"
        argv = ["aggregate", "fv", str(inp), "--out", str(special)]
    before = _unchanged(list(tmp_path.iterdir()))
    try:
        _fails(capsys, argv, needle)
    finally:
        if keep is not None:
            keep.close()
    assert _unchanged(list(tmp_path.iterdir())) == before, "an input or special file was touched"


# ---- finding 7: a full disk ------------------------------------------------------------
def _statvfs(*free_blocks):
    """A stand-in for os.statvfs reporting these free 4 kB blocks, call after call (the last one repeats)."""
    seq = list(free_blocks)

    def fake(path):
        n = seq.pop(0) if len(seq) > 1 else seq[0]
        return os.statvfs_result((4096, 4096, 10**6, n, n, 100, 10, 10, 0, 255))
    return fake


def test_full_disk_is_one_line_before_computing_and_a_failed_write_names_path_and_reason(tmp_path, capsys,
                                                                                         monkeypatch, files):
    out = tmp_path / "x.nc"
    monkeypatch.setattr(os, "statvfs", _statvfs(2))  # 8 kB free: 100 replicates need more
    t0 = time.perf_counter()
    _fails(capsys, ["isotonic", "--frequency", "40", "--load-pN", "150", "--replicates", "100", "--out", str(out)],
           f"--out {out}: 0.00819 MB free in {tmp_path}", tmp_path)
    assert time.perf_counter() - t0 < 2.0  # refused before computing (100 replicates take ~10 s)
    # the write itself fails as netCDF4 reports a full disk ("NetCDF: HDF error"):
    # one line with the path and the OS reason, no temp file left
    monkeypatch.setattr(os, "statvfs", _statvfs(10**6, 0))

    def hdf_error(self, path, *a, **k):
        Path(path).write_bytes(b"partial")
        raise RuntimeError("NetCDF: HDF error")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", hdf_error)
    _fails(capsys, ["aggregate", "fv", str(files["iso"]), "--out", str(tmp_path / "fv.nc")],
           f"{tmp_path / 'fv.nc'}: No space left on device", tmp_path)


# ---- finding 2: workers outlive their parent ---------------------------------------------
def _alive(pid):
    """Running (a zombie awaiting its reaper counts as gone)."""
    try:
        return Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0] != "Z"
    except (FileNotFoundError, ProcessLookupError):
        return False


def _gone_within(pids, seconds):
    t_end = time.monotonic() + seconds
    while time.monotonic() < t_end:
        if not any(_alive(p) for p in pids):
            return True
        time.sleep(0.1)
    return False


def _workers(proc):
    kids = subprocess.run(["pgrep", "-P", str(proc.pid)], capture_output=True, text=True).stdout.split()
    assert len(kids) >= 2, kids
    return [int(k) for k in kids]


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason="needs 2 CPUs for --jobs 2")
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGHUP])
def test_sigterm_or_sighup_stops_the_pool_and_exits_128_plus_signum(tmp_path, sig):
    # a scheduler's cancel or time-out (SIGTERM), a closed terminal (SIGHUP): to the parent only
    proc = _start(tmp_path)
    kids = _workers(proc)
    try:
        proc.send_signal(sig)
        assert proc.wait(timeout=20) == 128 + sig
        assert _gone_within(kids, 5.0), "a worker outlived its run"
        err = proc.stderr.read()
        assert "Traceback" not in err, err
        assert err.strip().splitlines()[-1] == f"myofiber isotonic: terminated by {sig.name}; nothing written"
        assert list(tmp_path.iterdir()) == []
    finally:
        for k in kids:
            if _alive(k):
                os.kill(k, signal.SIGKILL)


@pytest.mark.skipif(len(os.sched_getaffinity(0)) < 2, reason="needs 2 CPUs for --jobs 2")
def test_workers_end_when_their_parent_is_killed(tmp_path):
    # SIGKILL runs no handler: the workers notice that their parent is gone
    proc = _start(tmp_path)
    kids = _workers(proc)
    try:
        proc.kill()
        proc.wait(timeout=20)
        assert _gone_within(kids, 5.0), "a worker outlived its killed parent"
        assert not (tmp_path / "x.nc").exists()
    finally:
        for k in kids:
            if _alive(k):
                os.kill(k, signal.SIGKILL)


# ---- finding 3: aggregate trusts the stored summaries --------------------------------------
def _set(name, value):
    def edit(ds):
        ds[name].values[0, 0] = value
    return edit


def _negative_load(ds):
    return ds.assign_coords(load=-ds["load"])


@pytest.mark.parametrize("edit, attrs, needle", [
    (_set("velocity", np.nan), {}, "velocity is not finite at load 150.0, replicate 0 without a slip"),
    (_set("velocity", 1e6), {}, "velocity_mean does not match the per-replicate velocity"),
    (_negative_load, {}, "loads must be finite and > 0 pN, got [-150.0]"),
    (None, {"parameters": "{not json"}, "attribute 'parameters' is not JSON"),
])
def test_aggregate_checks_the_replicates_not_the_stored_summaries(tmp_path, capsys, files, edit, attrs, needle):
    bad = _copy(files["iso"], tmp_path / "bad.nc", edit, **attrs)
    _fails(capsys, ["aggregate", "fv", str(bad), "--out", str(tmp_path / "fv.nc")], f"{bad}: {needle}", tmp_path)


# ---- finding 4: validate mixes or ignores inputs -----------------------------------------
def test_validate_refuses_mixed_hashes_unknown_roles_and_roles_without_inputs(tmp_path, capsys, files):
    a = _copy(files["iso"], tmp_path / "a.nc", condition="c")
    proto = dict(json.loads(io.read_netcdf(files["iso"]).attrs["protocol"]), frequency_hz=20.0)
    b = _copy(files["iso"], tmp_path / "b.nc", lambda ds: ds.assign_coords(frequency=20.0), condition="c",
              parameters_hash="0123456789abcdef", protocol=json.dumps(proto))
    val = ["validate", "--targets", str(TARGETS), "--out-md", str(tmp_path / "r.md")]
    _fails(capsys, val[:1] + [str(a), str(b)] + val[1:] + ["--columns", '{"paper": {"base": "c"}}'],
           "paper/base: the inputs carry different parameter hashes", tmp_path)
    _fails(capsys, val[:1] + [str(a)] + val[1:] + ["--columns", '{"paper": {"bsae": "c"}}'],
           "column 'paper' maps unknown role(s) 'bsae'", tmp_path)
    _fails(capsys, val[:1] + [str(a)] + val[1:] + ["--columns", '{"paper": {"base": "c", "phosphate": "nosuch"}}'],
           "paper/phosphate (condition 'nosuch') matches no input", tmp_path)
    # a role absent by design still gives "not run" rows, rc 0
    assert cli.main(val[:1] + [str(a)] + val[1:] + ["--columns", '{"paper": {"base": "c"}}']) == 0
    assert "not run" in (tmp_path / "r.md").read_text()


# ---- finding 6: run time is unbounded ------------------------------------------------------
def test_run_time_is_bounded_before_the_run(tmp_path, capsys):
    t0 = time.perf_counter()
    _fails(capsys, ISO + ["--param", "h_ap=1e-9", "--out", str(tmp_path / "x.nc")],
           "needs about 6e+10 excitation steps, above 2e+07", tmp_path)
    _fails(capsys, ["twitch", "--replicates", "1", "--param", "record_dt=5e-7", "--out", str(tmp_path / "x.nc")],
           "records 1.8e+06 points, above 1000000", tmp_path)
    assert time.perf_counter() - t0 < 2.0  # refused, not run (h_ap=1e-9 ran for minutes)


def test_step_estimate_matches_the_steps_taken():
    from myofiber import excitation as ex
    from myofiber import limits, protocols

    ps = P.resolve("paper")
    rec = ps.to_record()
    for f, dur in ((40.0, 200.0), (200.0, 100.0), (0.0, 50.0)):
        y = ex.initial_state(ps)
        taken = ex.advance(y, 0.0, dur, rec, ex.spike_train(f, 0.0, dur), dur, ex.make_workspace(rec))
        n = ex.spike_count(f, 0.0, dur)
        est = limits.estimate_steps(ps, dur, n, 1000.0 / f if f else math.inf, rest=False)
        assert est == pytest.approx(taken, rel=0.03), (f, dur)
        assert limits.estimate_steps_of(ps, dur, ex.spike_train(f, 0.0, dur), dur, rest=False) == pytest.approx(est)
    # an irregular train (a doublet, as a protocol file may give): the explicit-onset estimate
    spikes = np.array([0.0, 0.8, 60.0])
    taken = ex.advance(ex.initial_state(ps), 0.0, 100.0, rec, spikes, 100.0, ex.make_workspace(rec))
    assert limits.estimate_steps_of(ps, 100.0, spikes, 100.0, rest=False) == pytest.approx(taken, rel=0.03)
    # a default run is far below the limit
    steps, records = protocols.run_size("isotonic", ps, frequency_hz=40.0)
    assert steps < 1e5 and records == ps["loading_duration"] / ps["record_dt"] + 1


# ---- finding 8: messages that name the wrong thing -------------------------------------------
@pytest.fixture(scope="module")
def fig2_file(files, tmp_path_factory):
    out = tmp_path_factory.mktemp("fig2") / "fig2.nc"
    assert cli.main(["aggregate", "fig2", str(files["ex"]), "--window-ms", "1", "--out", str(out)]) == 0
    return out


@pytest.mark.parametrize("case", ["two-datasets", "dpi", "style-key", "colormap", "fig2-of-isotonic", "string"])
def test_messages_name_the_culprit(tmp_path, capsys, files, fig2_file, case):
    fig = ["figure", "fig2", str(fig2_file), "--out", str(tmp_path / "f.png")]
    argv, needle = {
        "two-datasets": (fig[:3] + [str(fig2_file)] + fig[3:], "figure fig2 draws 1 dataset(s), got 2 input(s)"),
        "dpi": (fig + ["--style", '{"dpi": 1e9}'], "--style dpi: 1000000000.0 is greater than the maximum of 1200"),
        "style-key": (fig + ["--style", '{"dpy": 100}'], "--style: Additional properties are not allowed ('dpy'"),
        "colormap": (fig + ["--style", '{"cmap": "viridiss"}'], "--style cmap: unknown colormap 'viridiss'"),
        "fig2-of-isotonic": (["aggregate", "fig2", str(files["iso"]), "--window-ms", "1", "--out",
                              str(tmp_path / "f2.nc")], f"{files['iso']}: expected a file of kind excitation"),
        "string": (None, None),
    }[case]
    if case == "string":
        bad = _copy(files["iso"], tmp_path / "s.nc", lambda ds: ds.assign(velocity=ds["velocity"].astype(str)))
        argv, needle = ["aggregate", "fv", str(bad), "--out", str(tmp_path / "fv.nc")], f"{bad}: variable(s) velocity"
    _fails(capsys, argv, needle, tmp_path)


# ---- finding 9: the minor ones ---------------------------------------------------------------
def test_an_unwritable_numba_cache_is_said_once():
    env = dict(os.environ, PYTHONPATH=SRC, NUMBA_CACHE_DIR="/proc/self/no-cache")  # read-only, even for root
    out = subprocess.run([sys.executable, "-c", "import myofiber.engine, myofiber.motors"], env=env, capture_output=True,
                         text=True, timeout=60)
    assert out.returncode == 0
    lines = [ln for ln in out.stderr.splitlines() if "cannot be written" in ln]
    assert len(lines) == 1 and "/proc/self/no-cache" in lines[0], out.stderr


def test_caches_of_other_source_versions_are_pruned_but_the_recent_ones_kept(tmp_path):
    from myofiber import jit

    day, now = 86400.0, time.time()
    ages = {"numba-a": 10 * day, "numba-b": 5 * day, "numba-c": 3 * day, "numba-d": 2 * day,
            "numba-e": 0.1 * day, "numba-f": 0.5 * day, "other": 30 * day}
    for name, age in ages.items():
        (tmp_path / name).mkdir()
        (tmp_path / name / "x.nbi").write_text("")
        os.utime(tmp_path / name, (now - age, now - age))
    current = tmp_path / "numba-new"
    current.mkdir()
    removed = jit._prune_caches(str(current), keep=3, stale_s=day)
    # kept: the 3 most recent (e, f, d), the fresh one, a directory not a Numba cache
    assert sorted(os.path.basename(r) for r in removed) == ["numba-a", "numba-b", "numba-c"]
    assert sorted(os.listdir(tmp_path)) == ["numba-d", "numba-e", "numba-f", "numba-new", "other"]
    # the second of two processes finds nothing more to remove, and no error
    assert jit._prune_caches(str(current), keep=3, stale_s=day) == []
    assert jit._prune_caches(str(tmp_path / "gone" / "numba-x")) == []


def test_one_replicate_summaries_give_no_runtime_warning():
    import warnings

    from myofiber import ensemble

    # as `twitch --replicates 1` summarises its traces (n_attached is an integer count)
    ds = xr.Dataset({"force": (("replicate", "time"), [[1.0, 2.0]]),
                     "n_attached": (("replicate", "time"), np.array([[3, 4]]))})
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        ensemble.summarize(ds, ["force", "n_attached"])
    assert np.isnan(ds["n_attached_sd"]).all() and (ds["n_attached_mean"].values == [3.0, 4.0]).all()


@pytest.mark.parametrize("extra, needle", [
    (["--condition", ""], "argument --condition: a condition name is"),
    (["--condition", "a\nb"], "argument --condition: a condition name is"),
    (["--condition", "../x"], "argument --condition: a condition name is"),
    (["--workdir-git", "/nonexistent"], "argument --workdir-git: '/nonexistent' is not a directory"),
])
def test_condition_names_and_workdir_git_are_checked(tmp_path, capsys, extra, needle):
    _fails(capsys, ISO + extra + ["--out", str(tmp_path / "x.nc")], needle, tmp_path)


# ---- a long single replicate answers SIGTERM and SIGINT (the kernel returns in chunks) --
_MARKED_CLI = """
import sys
from myofiber import cli, engine
real = engine.run_segments
def marked(*a, **k):
    print("engine started", file=sys.stderr, flush=True)
    return real(*a, **k)
engine.run_segments = marked
sys.exit(cli.main(sys.argv[1:]))
"""


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGINT])
def test_a_single_long_replicate_answers_a_signal(tmp_path, sig):
    # a 300 s tetanus, one replicate: the signal arrives inside the engine,
    # which returns to Python every engine.CHUNK_WORK units of work; before,
    # it was heard only when the whole kernel call returned.  The wait's
    # timeout guards against a hang, it measures no speed.
    out = tmp_path / "x.nc"
    env = dict(os.environ, PYTHONPATH=SRC)
    proc = subprocess.Popen([sys.executable, "-c", _MARKED_CLI, "tetanus", "--replicates", "1",
                             "--param", "tetanus_duration=300", "--out", str(out)],
                            stderr=subprocess.PIPE, text=True, env=env, cwd=tmp_path,
                            preexec_fn=_sigint_default)
    try:
        line = proc.stderr.readline()
        while line and "engine started" not in line:
            line = proc.stderr.readline()
        assert "engine started" in line
        time.sleep(1.0)  # inside the kernel
        proc.send_signal(sig)
        assert proc.wait(timeout=30) == 128 + sig
        err = proc.stderr.read()
        what = "interrupted" if sig == signal.SIGINT else "terminated by SIGTERM"
        assert "Traceback" not in err and err.strip().splitlines()[-1] == f"myofiber tetanus: {what}; nothing written"
        assert list(tmp_path.iterdir()) == []
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.wait()


# ==== issue 26: the third corpus (docs/reliability.md, "Reliability III") ==========
def _proto(tmp_path, text, name="p.yaml"):
    path = tmp_path / name
    path.write_text(text)
    return path


def _repo_copy(tmp_path):
    """The workflow's files in a fresh git repository (every file tracked)."""
    import shutil

    repo = tmp_path / "repo"
    repo.mkdir()
    for name in ("Snakefile", "workflow", "config", "environment.txt"):
        src = ROOT / name
        (shutil.copytree if src.is_dir() else shutil.copy)(src, repo / name)
    for args in (["init", "-q"], ["add", "-A"], ["-c", "user.name=t", "-c", "user.email=t@t", "commit", "-qm", "x"]):
        subprocess.run(["git", *args], cwd=repo, check=True, capture_output=True)
    return repo


def _tracked_intact(repo):
    out = subprocess.run(["git", "status", "--porcelain", "--untracked-files=no"], cwd=repo, capture_output=True, text=True, check=True)
    return out.stdout.strip()


# ---- finding 1: crate deletes what it did not make -------------------------------------
def test_crate_writes_only_its_own_files(tmp_path, capsys):
    pytest.importorskip("rocrate")
    repo = _repo_copy(tmp_path)
    (repo / "results").mkdir()
    os.chdir(repo)
    try:
        # the root is the workflow directory: its workflow/ used to be removed (34 files)
        _fails(capsys, ["crate", "."], ".: contains the workflow's Snakefile")
        # the root inside a copied part: a recursive copy of config into itself
        _fails(capsys, ["crate", "config", "--workflow-dir", "."], "config: is inside the workflow's config")
        _fails(capsys, ["crate", "workflow", "--workflow-dir", "."], "contains the workflow's workflow/rules")
        assert _tracked_intact(repo) == ""
        # a ROOT/workflow the crate did not make is left alone
        (repo / "results" / "workflow").mkdir()
        (repo / "results" / "workflow" / "mine.txt").write_text("keep")
        _fails(capsys, ["crate", "results"], "results/workflow: exists and was not made by myofiber crate")
        assert (repo / "results" / "workflow" / "mine.txt").read_text() == "keep"
        (repo / "results" / "workflow" / "mine.txt").unlink()
        (repo / "results" / "workflow").rmdir()
        # the crate's own copy is replaced by the next crate, nothing else is written
        for _ in range(2):
            assert cli.main(["crate", "results"]) == 0
        made = {p.relative_to(repo / "results").parts[0] for p in (repo / "results").iterdir()}
        assert made == {"workflow", "ro-crate-metadata.json"}
        assert (repo / "results" / "workflow" / "Snakefile").read_bytes() == (repo / "Snakefile").read_bytes()
        assert _tracked_intact(repo) == ""
    finally:
        os.chdir(ROOT)


# ---- finding 11: crate's messages and links that leave the root ---------------------------
def test_crate_names_the_bad_file_and_skips_links_that_leave_the_root(tmp_path, capsys, files):
    pytest.importorskip("rocrate")
    repo = _repo_copy(tmp_path)
    root = repo / "results"
    root.mkdir()
    bad = _copy(files["iso"], root / "bad.nc", inputs="not json [")
    _fails(capsys, ["crate", str(root), "--workflow-dir", str(repo)], f"{bad}: attribute 'inputs' is not JSON")
    bad.unlink()
    outside = tmp_path / "secret.txt"
    outside.write_text("not part of the run")
    (root / "link.txt").symlink_to(outside)
    (root / "linkdir").symlink_to(tmp_path)
    (root / "inside.txt").write_text("a result")
    assert cli.main(["crate", str(root), "--workflow-dir", str(repo)]) == 0
    err = capsys.readouterr().err
    assert "skipped" in err and "link.txt" in err and "linkdir" in err
    ids = {e["@id"] for e in json.loads((root / "ro-crate-metadata.json").read_text())["@graph"]}
    assert "inside.txt" in ids and "link.txt" not in ids and not any(i.startswith("linkdir") for i in ids)


# ---- finding 3 (and 10): the output rule in the API and export-sbml -----------------------
def test_the_api_follows_the_output_rule(tmp_path):
    import myofiber as mf
    from myofiber.protocols import schedule

    inp = tmp_path / "inp.yaml"
    inp.write_bytes(schedule.builtin_path("twitch").read_bytes())
    before = inp.read_bytes()
    with pytest.raises(io.InputError, match=r"out .*inp.yaml: is the input"):
        mf.simulate(str(inp), replicates=1, out=str(inp))
    assert inp.read_bytes() == before
    link = tmp_path / "link.nc"
    link.symlink_to(inp)
    with pytest.raises(io.InputError, match="is a symbolic link"):
        mf.excitation_trace(duration_ms=5.0, sample_ms=1.0, out=link)
    assert inp.read_bytes() == before and link.is_symlink()


@pytest.mark.parametrize("case", ["symlink", "fifo"])
def test_export_sbml_out_follows_the_output_rule(tmp_path, capsys, case):
    out = tmp_path / "x.xml"
    if case == "symlink":
        (tmp_path / "t.xml").write_text("keep")
        out.symlink_to("t.xml")
        needle = "is a symbolic link"
    else:
        os.mkfifo(out)
        needle = "is a FIFO, not a regular file"
    before = _unchanged(list(tmp_path.iterdir()))
    _fails(capsys, ["export-sbml", "--out", str(out)], needle)
    assert _unchanged(list(tmp_path.iterdir())) == before


# ---- finding 4: slips are results under any force control --------------------------------
def test_slips_are_results_under_every_force_control_protocol(tmp_path):
    from myofiber import checks

    ds = xr.Dataset({"force": (("replicate", "time"), [[1.0, np.nan], [2.0, 3.0]]),
                     "slipped": (("replicate",), np.array([1, 0], np.int8))})
    checks.finite_results(ds, ["force"], "protocol p")  # the NaN is after replicate 0's slip
    ds["force"][1, 1] = np.nan
    with pytest.raises(ValueError, match="force is not finite at replicate 1, time 1 without a slip"):
        checks.finite_results(ds, ["force"], "protocol p")
    out = tmp_path / "slip.nc"
    run = subprocess.run([sys.executable, "-m", "myofiber.cli", "simulate", "isotonic", "--var", "load_pN=400",
                          "--replicates", "2", "--out", str(out)], capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": SRC}, timeout=900)
    assert run.returncode == 0, run.stderr
    with xr.open_dataset(out) as res:
        assert int(res["n_slipped"]) == 2 and res["slipped"].values.tolist() == [1, 1]
        assert np.isfinite(res["t_slip"].values).all()


# ---- finding 5: units by dimension ----------------------------------------------------------
PHASE = "  - {name: s, duration_ms: 10, control: {mode: length}}\n"


@pytest.mark.parametrize("text, needle", [
    ("variables: {period_ms: 0.04}\nphases:\n  - {name: a, duration_ms: 50, control: {mode: excitation}, "
     "stimulus: {train: {frequency_hz: $period_ms}}}\n" + PHASE,
     "frequency_hz: variable period_ms is in ms, not convertible to Hz (a different dimension)"),
    ("variables: {gap_ms: 10}\nphases:\n  - {name: a, duration_ms: 50, control: {mode: excitation}, "
     "stimulus: {train: {frequency_hz: $gap_ms}}}\n" + PHASE, "variable gap_ms is in ms, not convertible to Hz"),
    ("phases:\n  - {name: s, duration_ms: 10, control: {mode: length, sine: {amplitude_nm: 1, frequency_hz: 5, "
     "phase_deg: $gamma}}}\n", "parameter gamma is in 1, not convertible to degree (an angle needs an angle unit)"),
    ("phases:\n  - {name: s, duration_ms: $record_dt, control: {mode: length}}\n", None),  # s -> ms: 1 ms
])
def test_units_convert_only_within_one_dimension(text, needle):
    from myofiber.protocols import schedule

    spec = schedule.load_text("name: u\n" + text, "u.yaml")
    if needle is None:
        c = schedule.compile_protocol(spec, P.resolve())
        assert c.duration_ms == pytest.approx(1.0)
        return
    with pytest.raises(schedule.ProtocolError, match=re_escape(needle)):
        schedule.compile_protocol(spec, P.resolve())


def re_escape(text):
    import re

    return re.escape(text)


# ---- finding 8: control values outside what the model represents ------------------------------
TRAIN = ("  - {name: pre, duration_ms: 50, control: {mode: length}, stimulus: {train: {frequency_hz: 100}}}\n")


@pytest.mark.parametrize("control, needle", [
    ("{mode: length, sine: {amplitude_nm: 1.0e+9, frequency_hz: 5}}", "sine (2 pi f A): the loaded end would move at"),
    ("{mode: length, sine: {amplitude_nm: 2000, frequency_hz: 0.5}}", "sine_amplitude_nm 2000: the loaded end would reach"),
    ("{mode: length, velocity_nm_per_s: 1.0e+12}", "velocity_nm_per_s: the loaded end would move at 1e+12 nm/s"),
    ("{mode: length, sine: {amplitude_nm: 1, frequency_hz: 1.0e+9}}", "frequency_hz 1e+09 Hz is above 1000 Hz"),
    ("{mode: length, step_nm: -4000}", "step_nm -4000: the loaded end would reach -4000 nm, outside [-1207, 1087]"),
    ("{mode: length, step_nm: 2000}", "step_nm 2000: the loaded end would reach 2000 nm"),
    ("{mode: length, step_nm: 5000}", "step_nm 5000"),
    ("{mode: force, load_pN: 100, ramp_pN_per_s: 0}", "ramp_pN_per_s must be > 0, got 0 (omit it for a force step)"),
])
def test_control_values_outside_the_model_exit_2_naming_key_and_bound(tmp_path, capsys, control, needle):
    path = _proto(tmp_path, "name: out\nrecord_ms: 1\nphases:\n" + TRAIN
                  + f"  - {{name: s, duration_ms: 20, control: {control}, stimulus: {{continue: true}}}}\n")
    line = _fails(capsys, ["simulate", str(path), "--replicates", "1", "--out", str(tmp_path / "x.nc")],
                  needle, tmp_path)
    assert "phase 2 (s), control" in line


def test_the_excursion_bound_is_the_filaments_overlap(tmp_path):
    """Steps just inside the overlap compile, just outside they do not, and
    the bounds follow the geometry's parameters."""
    from myofiber.protocols import schedule

    ps = P.resolve()
    lo, hi = schedule.excursion_bounds(ps)
    assert lo == pytest.approx(ps["lm"] - (ps["N_sites"] - 1) * ps["la"]) and hi == pytest.approx(ps["Nm"] * ps["lm"])
    for step, ok in ((lo + 1, True), (lo - 1, False), (hi - 1, True), (hi + 1, False)):
        spec = schedule.load_text(f"name: s\nphases:\n{TRAIN}  - {{name: s, duration_ms: 5, control: "
                                  f"{{mode: length, step_nm: {step}}}}}\n", "s.yaml")
        if ok:
            schedule.compile_protocol(spec, ps)
        else:
            with pytest.raises(schedule.ProtocolError, match="the filaments' overlap"):
                schedule.compile_protocol(spec, ps)
    # two length phases add up: each within, together beyond
    spec = schedule.load_text(f"name: s\nphases:\n{TRAIN}  - {{name: a, duration_ms: 5, control: {{mode: length, "
                              f"step_nm: {lo / 2 - 1}}}}}\n  - {{name: b, duration_ms: 5, control: {{mode: length, "
                              f"step_nm: {lo / 2 - 1}}}}}\n", "s.yaml")
    with pytest.raises(schedule.ProtocolError, match=r"phase 3 \(b\), control"):
        schedule.compile_protocol(spec, ps)
    shorter = P.resolve("paper", (), ["N_sites=100"])
    assert schedule.excursion_bounds(shorter)[0] > lo


# ---- finding 9: parsing is bounded ----------------------------------------------------------
def _bomb(levels=9):
    lines = ["a0: &a0 [0, 0, 0, 0, 0, 0, 0, 0, 0, 0]"]
    lines += [f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 10) + "]" for i in range(1, levels + 1)]
    return ("name: bomb\nx:\n" + "".join(f"  {ln}\n" for ln in lines)
            + f"phases:\n  - {{name: s, duration_ms: 10, control: {{mode: length}}, stimulus: {{spikes_ms: *a{levels}}}}}\n")


@pytest.mark.parametrize("case", ["alias-bomb", "fifo", "directory"])
def test_protocol_parsing_is_bounded_and_reads_only_regular_files(tmp_path, case):
    if case == "alias-bomb":
        path, needle = _proto(tmp_path, _bomb()), "the document's aliases expand it beyond 100000 nodes"
    elif case == "fifo":
        path, needle = tmp_path / "p.yaml", "not a regular file"
        os.mkfifo(path)
    else:
        path, needle = tmp_path / "d.yaml", "not a regular file"
        path.mkdir()
    # a subprocess, so that a parser that blocks fails the test instead of hanging it
    run = subprocess.run([sys.executable, "-m", "myofiber.cli", "simulate", str(path), "--replicates", "1",
                          "--out", str(tmp_path / "x.nc")], capture_output=True, text=True,
                         env={**os.environ, "PYTHONPATH": SRC}, timeout=120)
    assert run.returncode == 2 and needle in run.stderr and len(run.stderr.strip().splitlines()) == 1, run.stderr
    assert not (tmp_path / "x.nc").exists()


def test_aliases_within_the_budget_still_load():
    doc = yamlio.loads_strict(_bomb(levels=3))
    assert len(doc["phases"][0]["stimulus"]["spikes_ms"]) == 10
    with pytest.raises(yamlio.YAMLInputError, match="beyond 100000 nodes"):
        yamlio.loads_strict(_bomb(levels=5))


# ---- finding 7: aggregate checks units and parameter values ----------------------------------
def _units(name, unit):
    def edit(ds):
        ds[name].attrs["units"] = unit
    return edit


@pytest.mark.parametrize("edit, attrs, needle", [
    (_units("velocity", "furlong/fortnight"), {}, "velocity has units 'furlong/fortnight', expected 'nm/s'"),
    (_units("velocity_mean", "um/s"), {}, "velocity_mean has units 'um/s', expected 'nm/s'"),
    (_units("load", "N"), {}, "load has units 'N', expected 'pN'"),
    (None, {"parameters": '{"gamma": "abc"}'}, "attribute 'parameters': parameter 'gamma' needs a number, got 'abc'"),
    (None, {"parameters": '{"gamma": -1}'}, "parameter 'gamma' must be"),
    (None, {"parameters": '{"nosuch": 1}'}, "'nosuch' is not a parameter of this version"),
    (None, {"parameters": '[1, 2]'}, "the parameter values are not a mapping"),
])
def test_aggregate_checks_units_and_parameter_values(tmp_path, capsys, files, edit, attrs, needle):
    bad = _copy(files["iso"], tmp_path / "bad.nc", edit, **attrs)
    _fails(capsys, ["aggregate", "fv", str(bad), "--out", str(tmp_path / "fv.nc")], needle, tmp_path)


def test_aggregate_accepts_the_same_unit_spelt_otherwise(tmp_path, files):
    ok = _copy(files["iso"], tmp_path / "ok.nc", _units("P_out", "aW"))
    ok = _copy(ok, tmp_path / "ok2.nc", _units("velocity", "nm s-1"))
    assert cli.main(["aggregate", "fv", str(ok), "--out", str(tmp_path / "fv.nc")]) == 0


# ---- findings 6 and 13: the API checks its arguments as the CLI does ---------------------------
@pytest.mark.parametrize("call, needle", [
    (lambda mf: mf.twitch(replicates="2"), "replicates must be an integer, got '2' (str)"),
    (lambda mf: mf.twitch(replicates=0), "replicates must be in [1, 10000]"),
    (lambda mf: mf.twitch(replicates=2, jobs=16), "jobs must be in [1, "),
    (lambda mf: mf.twitch(replicates=2, seed=-1), "seed must be >= 0"),
    (lambda mf: mf.twitch("paper"), "ps must be a ParamSet"),
    (lambda mf: mf.twitch(replicates=1, stimulate="no"), "stimulate must be True or False"),
    (lambda mf: mf.twitch(replicates=1, out=42), "out must be a path"),
    (lambda mf: mf.force_velocity(loads="123"), "loads must be a sequence of loads in pN, got '123' (str)"),
    (lambda mf: mf.force_velocity(loads=100), "loads must be a sequence of loads in pN, got 100 (int)"),
    (lambda mf: mf.force_velocity(loads=[100, "x"]), "loads values must be a number, got 'x'"),
    (lambda mf: mf.force_velocity(loads=[100, 100]), "loads lists a load twice"),
    (lambda mf: mf.force_velocity(frequency=1e9, loads=[100]), "frequency 1e+09 Hz is above 1000 Hz"),
    (lambda mf: mf.isometric(frequency="40"), "frequency must be a number"),
    (lambda mf: mf.excitation_trace(sample_ms=0), "sample_ms must be > 0"),
    (lambda mf: mf.excitation_trace(duration_ms=5, sample_ms=10), "sample_ms 10 exceeds duration_ms 5"),
    (lambda mf: mf.simulate("twitch", variables={"x_ms": "1"}), "variables['x_ms'] must be a number"),
    (lambda mf: mf.figures.fig2(42), "fig2: ds must be an xarray Dataset"),
    (lambda mf: mf.figures.fig2_data([], 20.0), "fig2: paths: no input files"),
    (lambda mf: mf.figures.fig2_data([42], 20.0), "paths: an input is a file path or an xarray Dataset, got int"),
    (lambda mf: mf.figures.fig3(None), "fig3: ds must be an xarray Dataset"),
])
def test_api_errors_name_the_argument(call, needle):
    import myofiber as mf

    with pytest.raises(ValueError) as err:
        call(mf)
    assert needle in str(err.value) and "\n" not in str(err.value), str(err.value)


def test_numbas_blas_probe_skips_the_scipy_linalg_package_which_a_later_import_still_gets_whole():
    # the probe is answered, scipy.linalg's package is not run for it, and a
    # later import gets the package with the very same extension module
    code = "\n".join([
        "import sys",
        "import myofiber.jit",
        "import numba.np.arraymath as am",
        "assert am._HAVE_BLAS",
        "assert 'scipy.linalg' not in sys.modules and 'scipy.linalg.cython_blas' not in sys.modules",
        "import numpy as np, scipy.linalg, scipy.linalg.cython_blas as cb",
        "assert scipy.linalg.cython_blas is cb and scipy.linalg.lu_factor(np.eye(3) + 1)[0].shape == (3, 3)",
        "from numba import njit",
        "f = njit(lambda a: np.dot(a, a))",  # Numba's own BLAS call still links
        "assert f(np.eye(2) * 2.0)[0, 0] == 4.0",
    ])
    out = subprocess.run([sys.executable, "-c", code], env=dict(os.environ, PYTHONPATH=SRC), capture_output=True,
                         text=True, timeout=120)
    assert out.returncode == 0, out.stderr
