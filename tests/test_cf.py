"""Every NetCDF kind the CLI writes follows CF 1.10 (issue 11): UDUNITS
units (checked with cf-units), a long_name on every variable, CF
cell_methods only, summaries linked by ancillary_variables, integer counts,
scalar frequency/condition coordinates, global title/history/references/
date_created, zlib level 4.  Small, short runs."""

import json
import re
import shlex
import sys
from pathlib import Path

import netCDF4
import numpy as np
import pytest
import xarray as xr

cf_units = pytest.importorskip("cf_units")

from myofiber import cli  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
from compare_results import compare_nc  # noqa: E402

# one short protocol for every run, so that the files of a condition share one parameter set
SHORT = ["--param", "activation_duration=0.1", "--param", "loading_duration=0.2", "--param", "t_pre=0.06",
         "--param", "twitch_after=0.05", "--param", "tetanus_duration=0.02", "--param", "tetanus_after=0.02"]
SERIES = SHORT
CELL_METHOD = re.compile(r"^(\w+: (mean|standard_deviation|maximum|minimum|sum|median|point|variance))"
                         r"( \w+: (mean|standard_deviation|maximum|minimum|sum|median|point|variance))*$")


def _run(argv):
    assert cli.main(argv) == 0, argv


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    d = tmp_path_factory.mktemp("cf")
    out = {}
    for f in (40, 100):
        out[f"iso{f}"] = d / f"iso{f}.nc"
        _run(["isotonic", "--frequency", str(f), "--load-pN", "30", "150", "--replicates", "2", "--seed", "3",
              "--condition", "base", *SHORT, "--out", str(out[f"iso{f}"])])
        out[f"exc{f}"] = d / f"exc{f}.nc"
        _run(["excitation", "--frequency", str(f), "--duration-ms", "20", "--sample-ms", "1",
              "--out", str(out[f"exc{f}"])])
    # one load per file, as the pipeline runs them, then the aggregate
    for x in ("30", "150"):
        _run(["isotonic", "--frequency", "40", "--load-pN", x, "--replicates", "2", "--condition", "base",
              *SHORT, "--out", str(d / f"load{x}.nc")])
    out["fv"] = d / "fv.nc"
    _run(["aggregate", "fv", str(d / "load30.nc"), str(d / "load150.nc"), "--out", str(out["fv"])])
    out["isometric"] = d / "isometric.nc"
    _run(["isometric", "--frequency", "40", "--replicates", "2", "--condition", "base", *SHORT,
          "--param", "isometric_duration=0.1", "--param", "isometric_average=0.05", "--out", str(out["isometric"])])
    for kind in ("twitch", "tetanus"):
        out[kind] = d / f"{kind}.nc"
        _run([kind, "--replicates", "2", "--condition", "base", *SERIES, "--out", str(out[kind])])
    out["twitch_control"] = d / "twitch0.nc"
    _run(["twitch", "--no-stimulus", "--replicates", "2", "--condition", "base", *SERIES,
          "--out", str(out["twitch_control"])])
    fv = [str(out["iso40"]), str(out["iso100"])]
    iso = ["--load-pN", "30", "150", "--replicates", "2", "--seed", "3", *SHORT]
    extra = {}  # the other conditions of Figs. 6, S3-S6 and the audit
    for name, setting in (("pi", ["--overlay", "pi20"]), ("ref", ["--set", "reference"]),
                          ("g08", ["--param", "gamma*=0.8"])):
        for f in (40, 100):
            extra[f"{name}{f}"] = str(d / f"{name}{f}.nc")
            _run(["isotonic", "--frequency", str(f), *iso, *setting, "--condition", name, "--out", extra[f"{name}{f}"]])
    extra["pica100"] = str(d / "pica100.nc")
    _run(["isotonic", "--frequency", "100", *iso, "--overlay", "pi20", "--overlay", "ca_precipitation",
          "--condition", "pica", "--out", extra["pica100"]])
    for name, setting in (("pi", ["--overlay", "pi20"]), ("pica", ["--overlay", "pi20", "--overlay", "ca_precipitation"])):
        extra[f"exc_{name}"] = str(d / f"exc_{name}.nc")
        _run(["excitation", "--frequency", "100", "--duration-ms", "20", "--sample-ms", "1", *setting, *SHORT,
              "--out", extra[f"exc_{name}"]])
    extra["ref_twitch"] = str(d / "ref_twitch.nc")
    _run(["twitch", "--set", "reference", "--replicates", "2", "--condition", "ref", *SERIES,
          "--out", extra["ref_twitch"]])
    base_tw = d / "base_tw.nc"  # the audit's own twitch of the base condition (seed 3 as the F-V files)
    _run(["twitch", "--replicates", "2", "--condition", "base", *SERIES, "--out", str(base_tw)])
    figs = {
        "fig2": ([str(out["exc40"]), str(out["exc100"])], {}, ["--window-ms", "5"]),
        "fig3": (fv, {"condition": "base", "frequencies": [40, 100]}, []),
        "fig4": (fv, {"condition": "base", "frequencies": [40, 100], "sizes": [50, 100],
                      "reference_frequency": 100}, []),
        "fig5": (fv, {"condition": "base", "frequencies": [40, 100]}, []),
        "figS1": ([str(out["twitch"]), str(out["tetanus"])], {}, []),
        "figS2": (fv, {"condition": "base", "frequencies": [40, 100]}, []),
        "fig6": ([extra["pi40"], extra["pi100"], str(out["iso100"])],
                 {"condition": "pi", "reference_condition": "base", "frequencies": [40, 100], "sizes": [50, 100],
                  "reference_frequency": 100}, []),
        "figS3": (fv + [extra["g0840"], extra["g08100"]], {"parameter": "gamma", "frequencies": [40, 100]}, []),
        "figS6": ([extra["pi100"], extra["pica100"], extra["exc_pi"], extra["exc_pica"]],
                  {"frequency": 100, "parameter": "c_avail"}, []),
        "audit": (fv + [extra["ref40"], extra["ref100"], str(base_tw), extra["ref_twitch"]],
                  {"conditions": ["base", "ref"], "frequencies": [40, 100]}, []),
    }
    # protocol files (issue 16): a generic one, two work loops and two length steps, and their figures
    wl = ["--var", "loops_ms=400", "--var", "burst_start_ms=150", "--var", "burst_stop_ms=230"]
    for f in (40, 100):
        out[f"work_loop{f}"] = d / f"wl{f}.nc"
        _run(["simulate", "work_loop", "--var", f"frequency_hz={f}", *wl, "--replicates", "2", "--condition", "base",
              *SHORT, "--out", str(out[f"work_loop{f}"])])
    for x in (-4, 2):
        out[f"length_step{x}"] = d / f"ls{x}.nc"
        _run(["simulate", "length_step", "--var", f"step_nm={x}", "--var", "plateau_ms=40", "--replicates", "2",
              "--condition", "base", *SHORT, "--out", str(out[f"length_step{x}"])])
    out["protocol_run"] = d / "ramp.nc"
    ramp = d / "ramp.yaml"
    ramp.write_text("name: ramp\nphases:\n  - {duration_ms: 30, control: {mode: length}}\n"
                    "  - {duration_ms: 20, control: {mode: length, velocity_nm_per_s: -300},"
                    " stimulus: {train: {frequency_hz: 100}}}\n")
    _run(["simulate", str(ramp), "--replicates", "2", "--condition", "base", "--out", str(out["protocol_run"])])
    figs["protocol"] = ([str(out["protocol_run"])], {}, [])
    figs["work_loop"] = ([str(out["work_loop40"]), str(out["work_loop100"])],
                         {"condition": "base", "loop_frequencies": [40, 100], "loop_phase": -0.25}, [])
    figs["length_steps"] = ([str(out["length_step-4"]), str(out["length_step2"])], {"condition": "base"}, [])
    for name, (inputs, opts, extra) in figs.items():
        out[name] = d / f"{name}.nc"
        _run(["aggregate", name, *inputs, "--options", json.dumps(opts), *extra, "--out", str(out[name])])
    return out


KINDS = ["iso40", "exc40", "fv", "isometric", "twitch", "tetanus", "twitch_control",
         "fig2", "fig3", "fig4", "fig5", "fig6", "figS1", "figS2", "figS3", "figS6", "audit",
         "work_loop40", "length_step-4", "protocol_run", "protocol", "work_loop", "length_steps"]


def _open(path):
    ds = xr.open_dataset(path)
    ds.load()
    ds.close()
    return ds


@pytest.mark.parametrize("kind", KINDS)
def test_units_long_names_and_cell_methods(files, kind):
    ds = _open(files[kind])
    for name, v in ds.variables.items():
        if v.dtype.kind in "biuf":
            assert "units" in v.attrs, f"{kind}: {name} has no units"
        if "units" in v.attrs:
            try:
                cf_units.Unit(v.attrs["units"])
            except ValueError as exc:
                pytest.fail(f"{kind}: {name} units {v.attrs['units']!r} not UDUNITS: {exc}")
        assert v.attrs.get("long_name"), f"{kind}: {name} has no long_name"
        if "cell_methods" in v.attrs:
            assert CELL_METHOD.match(v.attrs["cell_methods"]), f"{kind}: {name}: {v.attrs['cell_methods']!r}"
        if "ancillary_variables" in v.attrs:
            for a in v.attrs["ancillary_variables"].split():
                assert a in ds.variables, f"{kind}: {name} points at missing {a}"


@pytest.mark.parametrize("kind", KINDS)
def test_summaries_are_explicit_and_counts_integer(files, kind):
    ds = _open(files[kind])
    means = [n[:-5] for n in ds.data_vars if n.endswith("_mean") and f"{n[:-5]}_sd" in ds]
    for base in means:
        m, sd, sem, n = (ds[f"{base}_{s}"] for s in ("mean", "sd", "sem", "n"))
        assert m.attrs["cell_methods"].endswith("realization: mean")
        assert sd.attrs["cell_methods"].endswith("realization: standard_deviation")
        assert "standard error" in sem.attrs["long_name"] and "cell_methods" not in sem.attrs
        assert set(m.attrs["ancillary_variables"].split()) >= {f"{base}_sd", f"{base}_sem"}
        assert n.dtype.kind in "iu", f"{kind}: {base}_n is {n.dtype}"
        assert m.attrs["long_name"] != sd.attrs["long_name"] != sem.attrs["long_name"]
    for name in ("n_slipped", "n_events", "d2_clamps", "retries"):
        if name in ds:
            assert ds[name].dtype.kind in "iu", f"{kind}: {name} is {ds[name].dtype}"
    if "n_cycles" in ds:  # NaN for a slipped run, so an integer on disk with a fill value
        with netCDF4.Dataset(files[kind]) as raw:
            assert raw["n_cycles"].dtype.kind == "i" and raw["n_cycles"]._FillValue == -1


@pytest.mark.parametrize("kind", KINDS)
def test_globals_and_compression(files, kind):
    path = files[kind]
    ds = _open(path)
    assert ds.attrs["Conventions"] == "CF-1.10"
    assert ds.attrs["title"].startswith("myofiber")
    assert "Xu & Chen" in ds.attrs["references"] and "Biophysical Journal" in ds.attrs["references"]
    assert ds.attrs["date_created"] == ds.attrs["created"]
    when, cmd = ds.attrs["history"].split(": ", 1)
    argv = shlex.split(cmd)  # shell-quoted: splits back into the command line
    assert argv[-1] == str(path) and argv[-2] == "--out"
    for key in ("git_commit", "software_versions"):  # the provenance attributes stay
        assert key in ds.attrs
    with xr.open_dataset(path) as raw:
        for name, v in raw.variables.items():
            if v.ndim and v.dtype.kind in "biuf":
                assert v.encoding.get("zlib") and v.encoding.get("complevel") == 4, f"{kind}: {name}"


def test_isotonic_coordinates_and_combination(files):
    a, b = _open(files["iso40"]), _open(files["iso100"])
    for ds, f in ((a, 40.0), (b, 100.0)):
        assert "frequency" in ds.coords and ds["frequency"].ndim == 0 and float(ds["frequency"]) == f
        assert "condition" in ds.coords and str(ds["condition"].values) == "base"
        assert ds["TB"].dims == ("load",) and "TB" in ds.coords
        np.testing.assert_allclose(ds["TB"].values, ds["load"].values / 250.0)
        assert ds["velocity"].dims == ("load", "replicate") and "replicate" in ds.dims
    both = xr.combine_by_coords([d.expand_dims("frequency") for d in (b, a)], combine_attrs="drop_conflicts")
    assert both["frequency"].values.tolist() == [40.0, 100.0]
    np.testing.assert_array_equal(both["velocity_mean"].sel(frequency=100).values, b["velocity_mean"].values)
    fv = _open(files["fv"])
    assert float(fv["frequency"]) == 40.0 and fv["load"].values.tolist() == [30.0, 150.0]
    assert "python" not in fv.attrs["history"] or "aggregate" in fv.attrs["history"]
    assert "aggregate" in fv.attrs["history"]


def test_no_stimulus_control_pairs_with_the_twitch(files):
    tw, ctl = _open(files["twitch"]), _open(files["twitch_control"])
    assert json.loads(ctl.attrs["protocol"])["stimulated"] is False
    assert json.loads(tw.attrs["protocol"])["stimulated"] is True
    assert json.loads(ctl.attrs["seeds"]) == json.loads(tw.attrs["seeds"])
    np.testing.assert_array_equal(tw["time"].values, ctl["time"].values)
    pre = tw["time"].values < 0
    # same seeds, same pre-stimulation phase: identical until the spike
    np.testing.assert_array_equal(tw["force"].values[:, pre], ctl["force"].values[:, pre])
    assert not np.array_equal(tw["R_active"].values[:, ~pre], ctl["R_active"].values[:, ~pre])


@pytest.mark.parametrize("kind", KINDS)
def test_every_mean_says_what_it_averages(files, kind):
    """A variable named *_mean points at its spread (a summary over
    replicates) or says what it averages (cell_methods; issue 16: the F-V
    file's per-replicate time means had neither)."""
    ds = _open(files[kind])
    for name, v in ds.variables.items():
        if name.endswith("_mean"):
            assert "ancillary_variables" in v.attrs or "cell_methods" in v.attrs, f"{kind}: {name}"


# ---- the Record writer (netCDF4 alone) against xarray's ----------------------------
@pytest.fixture(scope="module")
def records():
    from myofiber import params
    from myofiber.protocols import paper

    ps = params.resolve("paper", overrides={"activation_duration": 0.1, "loading_duration": 0.2, "t_pre": 0.06,
                                            "twitch_after": 0.05, "isometric_duration": 0.1,
                                            "isometric_average": 0.05})
    iso = paper.isotonic_record(ps, 40.0, [30.0, 150.0], 2, base_seed=3)
    # a slipped replicate, as the engine leaves it: NaN observables, the count's fill value on disk
    for name in ("velocity", "n_cycles", "efficiency"):
        iso[name].data[1, 0] = np.nan
    iso.attrs.update(condition="base", created="2026-12-24T00:00:00+00:00")
    out = {"isotonic": iso, "isometric": paper.isometric_record(ps, 40.0, 2, base_seed=3),
           "twitch": paper.series_record("twitch", ps, 2, base_seed=3)}
    out["twitch"].attrs["condition"] = "ré"  # a scalar string coordinate of two bytes for one character
    return out


@pytest.mark.parametrize("kind", ["isotonic", "isometric", "twitch"])
def test_a_record_writes_the_file_xarray_writes(records, kind, tmp_path):
    from myofiber import io

    rec = records[kind]
    io.write_netcdf(rec, tmp_path / "record.nc", command=["myofiber", kind])
    io.write_netcdf(rec.to_dataset(), tmp_path / "xarray.nc", command=["myofiber", kind])
    # the same dimensions, global attributes (bar the write times), variables
    # in the same order, each with its dtype, filters, chunking, attributes and bytes
    assert compare_nc(tmp_path / "record.nc", tmp_path / "xarray.nc", ignore={"history", "date_created"}) == []
    # and read back, the same Dataset, the fill values decoded to NaN
    ds = xr.open_dataset(tmp_path / "record.nc").load()
    assert ds.identical(xr.open_dataset(tmp_path / "xarray.nc").load())
    if kind == "isotonic":
        assert np.isnan(ds["n_cycles"].values[1, 0]) and ds["n_cycles"].encoding["dtype"] == np.int32
        assert str(ds["condition"].values) == "base"


def test_a_record_refuses_a_dimension_of_two_sizes_or_a_type_it_does_not_write(tmp_path):
    from myofiber import io
    from myofiber.record import Record

    rec = Record({"a": (("x",), np.zeros(3))})
    with pytest.raises(ValueError, match="dimension 'x' has size 3 and 2"):
        rec["b"] = (("x",), np.zeros(2))
    assert "b" not in rec
    rec["flag"] = (("x",), np.ones(3, bool))
    with pytest.raises(TypeError, match="variable 'flag'.*not bool"):
        io.write_netcdf(rec, tmp_path / "b.nc")
    assert list(tmp_path.iterdir()) == []  # nothing half-written
