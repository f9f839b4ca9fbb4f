"""The Python API: one call per common task, each returning the xarray
Dataset the matching CLI command writes, provenance included.

    import myofiber as mf
    ps = mf.load_params("paper", gamma=0.17)
    tw = mf.twitch(ps, replicates=8)
    fv = mf.force_velocity(ps, frequency=40, loads=[50, 100, 150], replicates=8)

The checks are the CLI's (a bad value raises ValueError naming it); `out=`
also writes the Dataset as the CLI would (NetCDF, CF 1.10, atomically).
The first simulation in a fresh install compiles the Numba kernels (about a
minute, said once on stderr); later calls and processes reuse the cache.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import xarray as xr

from . import checks, io, limits
from .protocols import paper
from .params import ParamSet, resolve

__all__ = ["load_params", "excitation_trace", "twitch", "tetanus", "isometric", "force_velocity", "simulate"]


def load_params(set: str = "paper", overlays: Sequence[str] = (), *, scale: Mapping[str, float] | None = None,
                config_dir: str | Path | None = None, **overrides: float | int | bool | str) -> ParamSet:
    """Resolve a parameter set (docs/model/parameters.md).

    Args:
        set: `"paper"` (the paper's text) or `"reference"` (the authors' program).
        overlays: names of overlays (`config/params/overlays/NAME.yaml`), applied in order.
        scale: factors, `{"gamma": 0.9}` is the CLI's `--param 'gamma*=0.9'`.
        config_dir: a configuration directory holding `params/` (default: the
            parameter files installed with the package).
        **overrides: values in each parameter's declared unit, e.g. `k10=500`;
            a string may carry the unit, `k10="500[1/s]"`.

    Returns:
        The immutable, hashed parameter set (`ps["k10"]`, `ps.hash()`).

    Raises:
        ParameterError: an unknown name, a wrong type or unit, a value out of range.
    """
    base = None if config_dir is None else Path(config_dir) / "params"
    texts = [f"{k}={str(v).lower() if isinstance(v, bool) else v}" for k, v in overrides.items()]
    texts += [f"{k}*={v}" for k, v in (scale or {}).items()]
    return resolve(set, tuple(overlays), texts, base_dir=base)


def _ps(ps: ParamSet | None) -> ParamSet:
    if ps is None:
        return resolve()
    if not isinstance(ps, ParamSet):
        raise ValueError(f"ps must be a ParamSet (from myofiber.load_params) or None, got {type(ps).__name__}")
    return ps


def _outputs(out, inputs=(), size: float = 0.0) -> None:
    """The CLI's output rule (io.check_outputs) for `out=`, before computing."""
    if out is not None:
        if not isinstance(out, (str, Path)):
            raise ValueError(f"out must be a path (str or Path) or None, got {type(out).__name__}")
        io.check_outputs([("out", out)], inputs=inputs, size=size)


def _finish(ds: xr.Dataset, ps: ParamSet, call: str, out: str | Path | None) -> xr.Dataset:
    extra = {"protocol": ds.attrs["protocol"]}
    if "seeds" in ds.attrs:
        extra["seeds"] = ds.attrs["seeds"]
    ds.attrs.update(io.provenance(ps, f"myofiber.{call}", **extra))
    if out is not None:
        io.write_netcdf(ds, out, command=[f"myofiber.{call}"])
    return ds


def excitation_trace(ps: ParamSet | None = None, frequency: float = 40.0, duration_ms: float = 500.0,
               sample_ms: float = 0.1, t_off_ms: float | None = None, *,
               out: str | Path | None = None) -> xr.Dataset:
    """The excitation ODE alone (docs/model/excitation.md): V, the RyR open
    fraction, Ca²⁺ in every compartment, the regulatory units, R_active.
    (Not `excitation`: that name is the model's module, `myofiber.excitation`.)

    Args:
        ps: parameter set (default: `paper`).
        frequency: stimulation frequency (Hz); 0 for rest.
        duration_ms: length of the run (ms).
        sample_ms: sampling interval of the records (ms).
        t_off_ms: end of the train (ms; default: no end).
        out: also write the Dataset to this NetCDF file.

    Returns:
        The Dataset of `myofiber excitation`, time in ms.
    """
    ps = _ps(ps)
    checks.frequency(frequency, ps, "frequency", allow_zero=True)
    checks.records(duration_ms, sample_ms, ("duration_ms", "sample_ms"))
    if t_off_ms is not None and checks.number(t_off_ms, "t_off_ms") < 0:
        raise ValueError(f"t_off_ms must be >= 0, got {t_off_ms!r}")
    records = checks.run_size("excitation", ps, frequency_hz=frequency, duration_ms=duration_ms,
                              sample_ms=sample_ms, t_off_ms=t_off_ms)
    _outputs(out, size=limits.NETCDF_OVERHEAD + records * limits.VARIABLE_BYTES * 40)
    ds = paper.excitation_trace(ps, frequency, duration_ms, sample_ms, t_off_ms)
    checks.finite_results(ds, list(ds.data_vars), "excitation")
    return _finish(ds, ps, f"excitation_trace(frequency={frequency:g}, duration_ms={duration_ms:g})", out)


def _ensemble_checks(kind, ps, replicates, seed, jobs, loads, out, compiled=None, inputs=(), **kw):
    """The CLI's checks of an ensemble (`_ensemble_checks` there), naming
    the keyword arguments; `loads`: the number of loads (1 but for F-V)."""
    checks.replicates(replicates, "replicates")
    checks.seed(seed, "seed")
    checks.jobs(jobs, replicates * loads, "jobs")
    records = checks.run_size(kind, ps, compiled, **kw)
    _outputs(out, inputs, limits.ensemble_bytes(kind, records, replicates * loads))


def _series(kind: str, ps, replicates, seed, jobs, stimulate, out):
    ps = _ps(ps)
    if not isinstance(stimulate, bool):
        raise ValueError(f"stimulate must be True or False, got {stimulate!r}")
    _ensemble_checks(kind, ps, replicates, seed, jobs, 1, out)
    ds = paper.series_ensemble(kind, ps, replicates, seed, jobs, stimulate=stimulate)
    checks.finite_results(ds, ["force"], kind)
    return _finish(ds, ps, f"{kind}(replicates={replicates}, seed={seed})", out)


def twitch(ps: ParamSet | None = None, replicates: int = 8, seed: int = 0, jobs: int = 1, *,
           stimulate: bool = True, out: str | Path | None = None) -> xr.Dataset:
    """Twitch (docs/model/protocols.md): pre-stimulation, one action
    potential, force(t) per replicate.

    Args:
        ps: parameter set (default: `paper`).
        replicates: number of independent runs.
        seed: base seed; replicate r's seed derives from (seed, protocol, r).
        jobs: worker processes.
        stimulate: False gives the paired control without the spike.
        out: also write the Dataset to this NetCDF file.

    Returns:
        The Dataset of `myofiber twitch`: `force` (replicate, time), its
        summaries, time in ms from the spike onset.
    """
    return _series("twitch", ps, replicates, seed, jobs, stimulate, out)


def tetanus(ps: ParamSet | None = None, replicates: int = 8, seed: int = 0, jobs: int = 1, *,
            stimulate: bool = True, out: str | Path | None = None) -> xr.Dataset:
    """Tetanus (docs/model/protocols.md): a 200 Hz train for 0.15 s after
    the pre-stimulation phase; the arguments and the Dataset as `twitch`."""
    return _series("tetanus", ps, replicates, seed, jobs, stimulate, out)


def isometric(ps: ParamSet | None = None, frequency: float = 40.0, replicates: int = 8, seed: int = 0,
              jobs: int = 1, *, out: str | Path | None = None) -> xr.Dataset:
    """Isometric steady state (length clamp) at one frequency
    (docs/model/protocols.md).

    Returns:
        The Dataset of `myofiber isometric`: `isometric_force` per replicate
        (mean of the last 0.3 s), `force` (replicate, time) and summaries.
    """
    ps = _ps(ps)
    checks.frequency(frequency, ps, "frequency")
    _ensemble_checks("isometric", ps, replicates, seed, jobs, 1, out, frequency_hz=frequency)
    ds = paper.isometric_ensemble(ps, frequency, replicates, seed, jobs)
    checks.finite_results(ds, ["isometric_force", "force"], "isometric")
    return _finish(ds, ps, f"isometric(frequency={frequency:g}, replicates={replicates}, seed={seed})", out)


def force_velocity(ps: ParamSet | None = None, frequency: float = 40.0,
                   loads: Sequence[float] = (50.0, 100.0, 150.0, 200.0), replicates: int = 8, seed: int = 0,
                   jobs: int = 1, *, out: str | Path | None = None) -> xr.Dataset:
    """Force–velocity curve at one frequency: isotonic runs at every load
    (docs/model/protocols.md), with velocity, power, efficiency and the
    stroke statistics of docs/model/observables.md.

    Args:
        ps: parameter set (default: `paper`).
        frequency: stimulation frequency (Hz).
        loads: loads (pN), each > 0, none twice.
        replicates: runs per load.
        seed: base seed.
        jobs: worker processes.
        out: also write the Dataset to this NetCDF file.

    Returns:
        The Dataset of `myofiber isotonic`: every observable per (load,
        replicate), `<name>_mean`, `_sd`, `_sem`, `_n` per load, `slipped`.
    """
    ps = _ps(ps)
    checks.frequency(frequency, ps, "frequency")
    loads = checks.loads(loads, "loads")
    _ensemble_checks("isotonic", ps, replicates, seed, jobs, len(loads), out, frequency_hz=frequency)
    ds = paper.isotonic_ensemble(ps, frequency, loads, replicates, seed, jobs)
    checks.finite_results(ds, ["velocity"], "isotonic")
    return _finish(ds, ps, f"force_velocity(frequency={frequency:g}, loads={loads}, replicates={replicates}, "
                           f"seed={seed})", out)


def simulate(protocol: str | Path, ps: ParamSet | None = None, replicates: int = 8, seed: int = 0, jobs: int = 1, *,
             variables: Mapping[str, float] | None = None, out: str | Path | None = None) -> xr.Dataset:
    """Any protocol file (docs/protocols.md), as `myofiber simulate`.

    Args:
        protocol: a protocol file (.yaml) or the name of a built-in protocol
            (`isotonic`, `twitch`, `work_loop`, `length_step`, ...).
        ps: parameter set (default: `paper`).
        replicates: independent stochastic replicates.
        seed: base seed (replicate seeds derive from it and the protocol's
            seed label).
        jobs: worker processes.
        variables: the file's variables, in the unit of each name's suffix
            (the CLI's `--var`).
        out: also write the Dataset to this NetCDF file.

    Returns:
        Per replicate and record time the force, the loaded end's position,
        R_active, the attached motors and the cumulative ATP, their summaries,
        the observables of the file's analysis, and the protocol's text and
        hash in the attributes.

    Raises:
        ProtocolError: a bad file (naming the file, the phase and the key).
    """
    from .protocols import schedule
    from .protocols import simulate as sim

    ps = _ps(ps)
    if not isinstance(protocol, (str, Path)):
        raise ValueError(f"protocol must be a file path or a built-in's name, got {type(protocol).__name__}")
    if variables is not None and not isinstance(variables, Mapping):
        raise ValueError(f"variables must be a mapping of names to numbers, got {type(variables).__name__}")
    vals = {k: checks.number(v, f"variables[{k!r}]") for k, v in (variables or {}).items()}
    c = schedule.compile_protocol(schedule.load(protocol), ps, vals)
    inputs = [protocol] if Path(protocol).is_file() else []
    _ensemble_checks("simulate", ps, replicates, seed, jobs, 1, out, compiled=c, inputs=inputs)
    sim.check_size(c, replicates)
    ds = sim.simulate(c, ps, replicates, seed, jobs)
    checks.finite_results(ds, ["force"], f"protocol {c.name}")
    return _finish(ds, ps, f"simulate({c.name!r}, replicates={replicates}, seed={seed})", out)
