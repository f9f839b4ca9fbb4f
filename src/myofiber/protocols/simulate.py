"""Run any protocol file as a replicate ensemble: one CF-clean Dataset with,
per replicate and record time, the force, the loaded end's position,
R_active, the attached motors and the cumulative ATP; their summaries over
replicates; the slip flags; the protocol's text, hash and values in the
provenance; and the observables of the protocol's `analysis`, if it names
one (registry.ANALYSES)."""

from __future__ import annotations

from functools import partial

import numpy as np

from .. import ensemble as ens
from . import registry, schedule

__all__ = ["simulate", "TRACES", "MAX_BYTES", "check_size"]

# per record time: name -> (PhaseResult field, units, long name)
TRACES = {
    "force": ("force", "pN", "thin-filament force (sum of the attached motors' forces)"),
    "x_load": ("x_load", "nm", "displacement of the loaded end of the thin filament (+x lengthens)"),
    "R_active": ("R_active", "1", "fraction of active regulatory units"),
    "n_attached": ("n_attached", "1", "number of attached motors"),
    "atp_cum": ("atp_cum", "1", "cumulative ATP hydrolyses since the start of the mechanical part"),
}
# the traces of every replicate live in memory until the file is written
MAX_BYTES = 4 * 2**30


def check_size(c: schedule.Compiled, replicates: int) -> None:
    """Refuse an ensemble whose records will not fit (before running it)."""
    nbytes = replicates * c.record_ms.size * (len(TRACES) + 3) * 8
    if nbytes > MAX_BYTES:
        raise schedule.ProtocolError(
            f"protocol {c.spec.origin}: {replicates} replicates x {c.record_ms.size} records need about "
            f"{nbytes / 2**30:.1f} GiB, above the limit of {MAX_BYTES / 2**30:.0f} GiB")


def _one(seed, c, ps, y0):
    res, retries = schedule.run_replicate(c, ps, seed, y0)
    row = {name: getattr(res, field) for name, (field, _, _) in TRACES.items()}
    row.update(slipped=res.slipped, t_slip=res.t_slip, retries=retries, n_events=res.diagnostics["n_events"],
               d2_clamps=res.diagnostics["d2_clamps"])
    return row


def traces_dataset(rows, c: schedule.Compiled):
    """The per-replicate traces and run flags of `rows` on the record grid."""
    import xarray as xr

    data = {name: (("replicate", "time"), np.stack([r[name] for r in rows]), {"units": u, "long_name": ln})
            for name, (_, u, ln) in TRACES.items()}
    for name, ln, dt in (("slipped", "run slipped (1) or not", np.int8),
                         ("retries", "early-slip retries (docs/model/engine.md)", np.int64),
                         ("n_events", "stochastic motor events", np.int64),
                         ("d2_clamps", "D2 clamps of the regulatory-unit update", np.int64)):
        data[name] = (("replicate",), np.array([r[name] for r in rows], dt), {"units": "1", "long_name": ln})
    data["t_slip"] = (("replicate",), np.array([r["t_slip"] for r in rows], float),
                      {"units": "s", "long_name": "time of the slip from the start of the mechanical part "
                                                  "(NaN: none)"})
    origin = next(ph.name for ph in c.phases if ph.t_start_ms == c.origin_ms)
    coords = {"time": ("time", c.time_ms, {"units": "ms", "long_name": f"time from the start of phase {origin}"}),
              "replicate": ens._replicate_coord(len(rows))}
    return xr.Dataset(data, coords=coords)


def protocol_attr(c: schedule.Compiled, replicates: int, **extra) -> dict:
    """The `protocol` attribute of a file made from a compiled protocol
    (beside its kind, which ensemble._attrs adds)."""
    return dict(replicates=replicates, variables=dict(c.variables), sha256=c.spec.sha256,
                origin=c.spec.origin, **extra)


def simulate(protocol, ps, replicates: int, base_seed: int = 0, jobs: int = 1, variables: dict | None = None,
             progress=None):
    """Replicates of a protocol (a path, a built-in's name, a ProtocolSpec or
    a Compiled schedule)."""
    ens._check_replicates(replicates)
    if isinstance(protocol, schedule.Compiled):
        c = protocol
    else:
        spec = protocol if isinstance(protocol, schedule.ProtocolSpec) else schedule.load(protocol)
        c = schedule.compile_protocol(spec, ps, variables)
    check_size(c, replicates)
    kind = c.spec.doc.get("analysis", {}).get("kind")
    analyse = None
    if kind is not None:
        try:
            analyse = registry.analysis(kind)
        except KeyError:
            raise schedule.ProtocolError(f"protocol {c.spec.origin}: analysis.kind {kind!r} is not one of "
                                         f"{sorted(registry.ANALYSES)}") from None
    y0 = schedule.prefix_state(c, ps)
    label = c.seed_label
    seeds = [ens.replicate_seed(base_seed, label, r) for r in range(replicates)]
    rows = ens._map(partial(_one, c=c, ps=ps, y0=y0), seeds, jobs, c.name, progress)
    ds = traces_dataset(rows, c)
    ens.summarize(ds, list(TRACES))
    ds["n_slipped"] = ds["slipped"].sum("replicate").astype(np.int32).assign_attrs(
        units="1", long_name="replicates that slipped")
    if analyse is not None:
        opts = {k: v for k, v in c.spec.doc["analysis"].items() if k != "kind"}
        ds = analyse(ds, c, ps, opts)
    ds.attrs.update(ens._attrs(c.name, base_seed, [label], protocol_attr(c, replicates)))
    ds.attrs["protocol_text"] = c.spec.text
    ds.attrs["protocol_sha256"] = c.spec.sha256
    return ds
