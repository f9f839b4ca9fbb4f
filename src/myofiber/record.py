"""A dataset as plain arrays: what a simulation job builds and writes.

Importing xarray brings pandas with it, about 0.3 s of each process; a job
that runs one replicate and writes one file spends more on that import than
on its simulation (benchmarks/startup.py).  So the paper's ensembles are
built as a `Record` (numpy arrays with their dimensions, CF attributes and
on-disk encoding) that `io.write_netcdf` writes with netCDF4 alone, and
that `to_dataset` turns into the xarray Dataset the API returns.  A Var
holds what an xarray Variable does (dimensions, data, attributes,
encoding), so the two hold the same; tests/test_cf.py checks that the
files written from each are the same, variable by variable."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

__all__ = ["Var", "Record"]


@dataclass
class Var:
    """One variable: its dimensions, values, attributes and on-disk
    encoding (xarray's `encoding`: a `dtype` and `_FillValue` to write it
    with)."""

    dims: tuple
    data: np.ndarray
    attrs: dict = field(default_factory=dict)
    encoding: dict = field(default_factory=dict)

    def __post_init__(self):
        self.dims = (self.dims,) if isinstance(self.dims, str) else tuple(self.dims)
        self.data = np.asarray(self.data)
        if self.data.ndim != len(self.dims):
            raise ValueError(f"{len(self.dims)} dimension name(s) {self.dims} for an array of shape "
                             f"{self.data.shape}")
        self.attrs = dict(self.attrs or {})

    @property
    def dtype(self) -> np.dtype:
        return self.data.dtype

    @property
    def ndim(self) -> int:
        return self.data.ndim


def _var(spec) -> Var:
    """A Var from a Var or from a (dims, values[, attrs]) tuple, as xarray takes them."""
    return spec if isinstance(spec, Var) else Var(*spec)


def _sizes(variables) -> dict[str, int]:
    out: dict[str, int] = {}
    for name, v in variables.items():
        for d, n in zip(v.dims, v.data.shape):
            if out.setdefault(d, n) != n:
                raise ValueError(f"dimension {d!r} has size {out[d]} and {n} (variable {name!r})")
    return out


class Record:
    """Variables (as `Var`) in the order they are written, of which those
    named in `coord_names` are coordinates, and global attributes.  As in
    `xarray.Dataset(data_vars, coords)`, the data variables come first."""

    def __init__(self, data_vars=None, coords=None, attrs=None):
        self.variables: dict[str, Var] = {}
        self.coord_names: set[str] = set()
        self.attrs: dict = dict(attrs or {})
        for k, v in (data_vars or {}).items():
            self[k] = v
        for k, v in (coords or {}).items():
            self.set_coord(k, v)

    @property
    def coords(self) -> dict[str, Var]:
        return {k: v for k, v in self.variables.items() if k in self.coord_names}

    def __contains__(self, name) -> bool:
        return name in self.variables

    def __getitem__(self, name) -> Var:
        return self.variables[name]

    def __setitem__(self, name, spec) -> None:
        """A data variable (a coordinate of that name stays one)."""
        v = _var(spec)
        _sizes({**self.variables, name: v})  # a dimension of two sizes is refused here, not at the write
        self.variables[name] = v

    def set_coord(self, name, spec) -> None:
        self[name] = spec
        self.coord_names.add(name)

    # the Dataset methods the shared code calls (ensemble, io), with their meaning
    def copy(self, deep: bool = False) -> "Record":
        """A shallow copy: new dicts of the same variables (deep=True is not
        needed by any caller, so not offered)."""
        if deep:
            raise NotImplementedError("Record.copy(deep=True)")
        out = Record(attrs=self.attrs)
        out.variables, out.coord_names = dict(self.variables), set(self.coord_names)
        return out

    def assign_coords(self, **coords) -> "Record":
        """A copy with these coordinates added (as Dataset.assign_coords)."""
        out = self.copy()
        for name, spec in coords.items():
            out.set_coord(name, spec)
        return out

    def update(self, variables) -> "Record":
        """Add or replace data variables in place (as Dataset.update)."""
        for name, spec in variables.items():
            self[name] = spec
        return self

    def to_dataset(self):
        """The xarray Dataset, its variables in the Record's order (imports xarray)."""
        import xarray as xr

        ds = xr.Dataset({k: (v.dims, v.data, v.attrs, v.encoding) for k, v in self.variables.items()},
                        attrs=self.attrs)
        return ds.set_coords([k for k in self.variables if k in self.coord_names])
