"""A user's measurements as fit targets (docs/fitting.md, "Data targets"):
a force-velocity table at a stimulation frequency, or a force trace under a
protocol, read from a CSV file whose header gives each column's unit,
converted with cf-units, and scored by weighted least squares,
sum(((model - data) / sd)^2) over the rows.

Relative data are fitted as ratios, by the normalisation the spec names
per column (`normalise: {load: {by: T0_ref}}`):
  - `T0_ref`: the model's T0_ref at the point (the model's own TB = load / T0_ref);
  - `isometric_plateau`: the clamp force at the table's (or the given)
    frequency, by the validation statistic `clamp_force`;
  - `row`: data and model both divided by their value at a row of the table.
A dimensionless column (unit `1`, `P/P0`) is the ratio already; a column
in a unit of another dimension than the model's (kPa, L0/s) needs `row`."""

from __future__ import annotations

import csv
import hashlib
import math
import re
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

# the model's unit of each column, and the other dimension a relative column may have
MODEL_UNITS = {"load": "pN", "force": "pN", "velocity": "nm/s", "time": "ms"}
RELATIVE_UNITS = {"load": "kPa", "force": "kPa", "velocity": "1/s"}
COLUMNS = {"force_velocity": ("load", "velocity", "sd"), "force_trace": ("time", "force", "sd")}
MEASURED = {"force_velocity": "velocity", "force_trace": "force"}   # the column the sd belongs to
ARGUMENT = {"force_velocity": "load", "force_trace": "time"}
# header spellings of a ratio that UDUNITS does not parse
RATIO_SPELLINGS = {"P/P0": "1", "T/T0": "1", "F/F0": "1", "L0/s": "1/s"}
HEADER = re.compile(r"^\s*([A-Za-z_]\w*)\s*\[\s*([^\]]*?)\s*\]\s*$")


class DataError(ValueError):
    """A bad data file or data target: one line naming the file and the column or row."""


@dataclass
class Column:
    name: str
    unit: str          # as written in the header
    kind: str          # "absolute" | "relative" (another dimension: kPa, L0/s) | "ratio" (dimensionless)
    values: np.ndarray  # absolute: in the model's unit; otherwise as written (sd: in its column's unit)
    lines: list = field(default_factory=list)  # the file's line of each row


@dataclass
class DataTarget:
    kind: str                         # "force_velocity" | "force_trace"
    file: Path
    sha256: str
    x: np.ndarray                     # loads (pN or ratios) or times (ms)
    y: np.ndarray                     # the data, normalised where the spec says
    sd: np.ndarray                    # in the units of y
    columns: dict                     # name -> Column (as read)
    normalise: dict                   # column -> {"by", "row"?, "frequency"?}
    frequency: float | None = None    # force_velocity: the table's; a plateau's frequency
    protocol: str | None = None       # force_trace: a built-in name or a file
    time_ms: tuple = ()               # force_trace: the protocol's record range, at the set's parameters

    @property
    def n(self) -> int:
        return int(self.x.size)

    def label(self) -> str:
        if self.kind == "force_velocity":
            return f"F-V table {self.file.name} at {self.frequency:g} Hz ({self.n} loads)"
        return f"force trace {self.file.name} under {self.protocol} ({self.n} times)"


def _unit_factor(src: str, dst: str) -> float:
    """The linear factor src -> dst (schedule._factor: the protocols'
    conversion, which refuses reciprocals, offsets and angles)."""
    from ..protocols.schedule import _factor

    return _factor(src, dst)


def _dimension(unit: str, column: str) -> tuple[str, float | None]:
    """(kind, factor) of a header unit: absolute (the factor to the model's
    unit), relative (another dimension, kPa or L0/s: None, kept as written)
    or ratio (the factor to 1)."""
    import cf_units

    u = RATIO_SPELLINGS.get(unit, unit)
    try:
        cf_units.Unit(u)
    except ValueError:
        raise ValueError(f"unit [{unit}] is not a unit cf-units reads") from None
    try:
        return "absolute", _unit_factor(u, MODEL_UNITS[column])
    except ValueError:
        pass
    if column in RELATIVE_UNITS:
        try:
            _unit_factor(u, RELATIVE_UNITS[column])
            return "relative", None
        except ValueError:
            pass
        try:  # a ratio, as a fraction (a % column is read / 100)
            return "ratio", _unit_factor(u, "1")
        except ValueError:
            pass
    want = [MODEL_UNITS[column]] + ([RELATIVE_UNITS[column], "1"] if column in RELATIVE_UNITS else [])
    raise ValueError(f"unit [{unit}] has the wrong dimension (expected one of {', '.join(want)})")


def read_table(path, kind: str) -> tuple[dict, str]:
    """{column: Column} of a data file, each value checked finite, and the
    file's sha256; DataError naming the file and the line and column.
    Lines starting with '#' and blank lines are skipped."""
    path = Path(path)
    try:
        raw = path.read_bytes()
        text = raw.decode()
    except (OSError, UnicodeDecodeError) as exc:
        raise DataError(f"{path}: cannot read it ({getattr(exc, 'strerror', None) or exc})") from None
    lines = [(i + 1, ln) for i, ln in enumerate(text.splitlines()) if ln.strip() and not ln.lstrip().startswith("#")]
    if not lines:
        raise DataError(f"{path}: empty (no header, no rows)")
    hline, header = lines[0]
    cells = next(csv.reader([header]))
    names, units = [], []
    for j, cell in enumerate(cells):
        m = HEADER.match(cell)
        if not m or not m.group(2):
            raise DataError(f"{path}: line {hline}, column {j + 1} {cell.strip()!r}: a header needs its unit, "
                            f"as 'name [unit]'")
        names.append(m.group(1))
        units.append(m.group(2))
    want = COLUMNS[kind]
    for j, n in enumerate(names):
        if n not in want:
            raise DataError(f"{path}: line {hline}, column {n!r}: not a column of a {kind} table "
                            f"(columns: {', '.join(want)})")
        if names.count(n) > 1:
            raise DataError(f"{path}: line {hline}, column {n!r}: given twice")
    missing = [n for n in want if n not in names]
    if missing:
        raise DataError(f"{path}: line {hline}: lacks the column(s) {', '.join(missing)}")
    rows = lines[1:]
    if not rows:
        raise DataError(f"{path}: an empty table (a header and no rows)")
    values = {n: [] for n in names}
    for lineno, ln in rows:
        r = next(csv.reader([ln]))
        if len(r) != len(names):
            raise DataError(f"{path}: line {lineno}: {len(r)} cells, the header has {len(names)}")
        for n, cell in zip(names, r):
            try:
                v = float(cell)
            except ValueError:
                raise DataError(f"{path}: line {lineno}, column {n!r}: {cell.strip()!r} is not a number") from None
            if not math.isfinite(v):
                raise DataError(f"{path}: line {lineno}, column {n!r}: {cell.strip()!r} is not finite")
            values[n].append(v)
    lineno = [ln for ln, _ in rows]
    out = {}
    measured = MEASURED[kind]
    for n, u in zip(names, units):
        col = measured if n == "sd" else n
        try:
            k, f = _dimension(u, col)
        except ValueError as exc:
            raise DataError(f"{path}: line {hline}, column {n!r}: {exc}") from None
        out[n] = Column(n, u, k, np.asarray(values[n], float) * (f if f is not None else 1.0), lineno)
    sd = out["sd"]
    bad = np.flatnonzero(~(sd.values > 0))
    if bad.size:
        raise DataError(f"{path}: line {lineno[bad[0]]}, column 'sd': must be > 0, got {values['sd'][bad[0]]!r}")
    # the sd in its column's unit: an absolute or ratio column and its sd are converted alike,
    # a relative one's sd into the column's unit as written
    m = out[measured]
    if sd.kind != m.kind:
        raise DataError(f"{path}: line {hline}, column 'sd': unit [{sd.unit}] is not of the dimension of "
                        f"{measured} [{m.unit}]")
    if m.kind == "relative":
        sd.values = sd.values * _unit_factor(RATIO_SPELLINGS.get(sd.unit, sd.unit),
                                             RATIO_SPELLINGS.get(m.unit, m.unit))
    return out, hashlib.sha256(raw).hexdigest()


def _normaliser(e: dict, column: str, col: Column, kind: str, where: str, n_rows: int) -> dict | None:
    """The checked normalisation of a column, or None (absolute data)."""
    def bad(key, msg):
        raise DataError(f"{where}.normalise.{key} ({e['file']}): {msg}")

    norm = e.get("normalise", {}).get(column)
    if norm is None:
        if col.kind != "absolute":
            what = "a ratio" if col.kind == "ratio" else f"relative (in {col.unit})"
            if column == "load":
                hint = "{by: T0_ref} or {by: isometric_plateau}"
            elif col.kind == "relative" or column == "velocity":
                hint = "{by: row, row: N}"
            else:
                hint = "{by: T0_ref}, {by: isometric_plateau, frequency: F} or {by: row, row: N}"
            bad(column, f"the column {column!r} is {what}: name its normalisation ({hint})")
        return None
    by = norm["by"]
    if by == "row":
        if column == "load":
            bad("load", "the loads are imposed, not measured: normalise them by T0_ref or isometric_plateau")
        if "row" not in norm:
            bad(column, "'by: row' needs 'row' (0 = the first data row)")
        if not 0 <= norm["row"] < n_rows:
            bad(f"{column}.row", f"{norm['row']} is not a row of the table (0 to {n_rows - 1})")
    else:
        if "row" in norm:
            bad(f"{column}.row", "only 'by: row' takes a row")
        if col.kind != "ratio":
            bad(column, f"{by} normalises a ratio (unit 1 or P/P0), but {column!r} is in [{col.unit}]"
                + (": use {by: row, row: N}" if column != "load" else ""))
        if column == "velocity":
            bad("velocity", f"a velocity is normalised by a row, not {by}")
    if by == "isometric_plateau" and kind == "force_trace" and "frequency" not in norm:
        bad(column, "isometric_plateau needs the clamp's 'frequency' for a trace")
    if by != "isometric_plateau" and "frequency" in norm:
        bad(f"{column}.frequency", "only isometric_plateau takes a frequency")
    return dict(norm)


def load_target(e: dict, spec_path: Path, where: str, ps) -> DataTarget:
    """A data target of the spec (entry `e` at `where`), its file read and
    checked against the model at the set's parameters `ps`."""
    from .. import checks

    kind = e["data"]
    # a relative path: beside the spec (a spec and its data travel together), else from the working directory
    f = Path(e["file"])
    if not f.is_absolute() and (spec_path.parent / f).is_file():
        f = spec_path.parent / f
    if not f.is_file():
        raise DataError(f"{where}.file: {e['file']}: no such file (a relative path is read beside the spec, "
                        "else from the working directory)")
    cols, sha = read_table(f, kind)
    e = dict(e, file=str(f))
    n_rows = cols["sd"].values.size
    norm = {}
    for c in COLUMNS[kind][:2]:
        got = _normaliser(e, c, cols[c], kind, where, n_rows)
        if got is not None:
            norm[c] = got
    extra_norm = sorted(set(e.get("normalise", {})) - set(COLUMNS[kind][:2]))
    if extra_norm:
        raise DataError(f"{where}.normalise.{extra_norm[0]} ({f}): not a column of a {kind} table")
    arg, meas = ARGUMENT[kind], MEASURED[kind]
    x, y, sd = cols[arg].values, cols[meas].values.copy(), cols["sd"].values.copy()
    if meas in norm and norm[meas]["by"] == "row":
        k = norm[meas]["row"]
        if not y[k] != 0:
            raise DataError(f"{f}: line {cols[meas].lines[k]}, column {meas!r}: the normalising row is 0")
        y, sd = y / y[k], sd / abs(y[k])
    for c in norm.values():
        if "frequency" in c:
            try:
                checks.frequency(c["frequency"], ps, "frequency")
            except ValueError as exc:
                raise DataError(f"{where}.normalise ({f}): {exc}") from None
    dt = DataTarget(kind, f, sha, x, y, sd, cols, norm)
    if kind == "force_velocity":
        if "frequency" not in e:
            raise DataError(f"{where}.frequency ({f}): a force_velocity table needs its stimulation frequency (Hz)")
        try:
            dt.frequency = checks.frequency(e["frequency"], ps, "frequency")
        except ValueError as exc:
            raise DataError(f"{where}.frequency ({f}): {exc}") from None
        if "protocol" in e:
            raise DataError(f"{where}.protocol ({f}): a force_velocity table runs the paper's isotonic protocol")
        try:  # the loads: what an isotonic run takes (> 0, none twice)
            checks.loads(list(x), "load")
        except ValueError as exc:
            i = _bad_row(x)
            raise DataError(f"{f}: line {cols['load'].lines[i]}, column 'load': {exc}") from None
        if "load" in norm and norm["load"]["by"] == "isometric_plateau":
            norm["load"].setdefault("frequency", dt.frequency)
    else:
        from ..protocols import schedule

        if "protocol" not in e:
            raise DataError(f"{where}.protocol ({f}): a force_trace needs its protocol (a built-in name or a file)")
        if "frequency" in e:
            raise DataError(f"{where}.frequency ({f}): a trace's stimulation is its protocol's")
        proto = e["protocol"]
        p = Path(proto)
        if not p.is_absolute() and (spec_path.parent / p).is_file():
            proto = str(spec_path.parent / p)
        try:
            c = schedule.compile_protocol(schedule.load(proto), ps, {})
        except (schedule.ProtocolError, ValueError) as exc:
            raise DataError(f"{where}.protocol ({f}): {exc}") from None
        dt.protocol = proto
        t0, t1 = float(c.time_ms[0]), float(c.time_ms[-1])
        dt.time_ms = (t0, t1)
        out = np.flatnonzero((x < t0) | (x > t1))
        if out.size:
            i = out[0]
            raise DataError(f"{f}: line {cols['time'].lines[i]}, column 'time': {x[i]:g} ms is outside the "
                            f"protocol {c.name}'s record, {t0:g} to {t1:g} ms")
        if np.any(np.diff(x) <= 0):
            i = int(np.flatnonzero(np.diff(x) <= 0)[0]) + 1
            raise DataError(f"{f}: line {cols['time'].lines[i]}, column 'time': times must increase")
    return dt


def _bad_row(x) -> int:
    """The first row checks.loads refuses: not > 0, or a load an earlier row gave."""
    for i, v in enumerate(x):
        if not v > 0 or v in list(x[:i]):
            return i
    return 0


def plateau_target(frequency: float) -> dict:
    """The validation target whose statistic gives an isometric plateau."""
    from .. import validation as val

    return val.spec_from_id(f"clamp_force_f{frequency:g}")


def simulations(dt: DataTarget) -> list:
    """The ensembles a data target's normalisers need beyond its own run
    (morris.simulations of the clamp_force target at the plateau's frequency)."""
    from ..morris import simulations as sims

    out = []
    for c in dt.normalise.values():
        if c["by"] == "isometric_plateau":
            out += [s for s in sims(plateau_target(c["frequency"]), []) if s not in out]
    return out


def _norm_value(c: dict, ps, roles, rng) -> float:
    from .. import validation as val

    if c["by"] == "T0_ref":
        return float(ps["T0_ref"])
    e = val.estimate(val.prepare(plateau_target(c["frequency"]), roles), rng, 0)
    return float(e["value"])


def run(dt: DataTarget, ps, roles: dict, replicates: int, seed: int, rng):
    """The model's counterpart of each row: (mean, sem) arrays in the
    data's units after normalisation, and the loads (pN) it ran."""
    if dt.kind == "force_velocity":
        from ..protocols import paper as ens

        loads = dt.x.copy()
        if "load" in dt.normalise:
            loads = loads * _norm_value(dt.normalise["load"], ps, roles, rng)
            if not np.all(np.isfinite(loads) & (loads > 0)):  # no plateau at this point (every clamp slipped)
                nan = np.full(dt.n, np.nan)
                return nan, nan, loads, 0
        ds = ens.isotonic_ensemble(ps, dt.frequency, [round(float(v), 6) for v in loads], replicates, seed)
        v = ds["velocity"].values  # (load, replicate), nm/s
    else:
        from ..protocols import simulate as sim

        ds = sim.simulate(dt.protocol, ps, replicates, seed)
        t, f = ds["time"].values, ds["force"].values  # (replicate, time), pN
        v = np.stack([np.interp(dt.x, t, row) for row in f], axis=1)  # (row, replicate)
        loads = None
    with np.errstate(invalid="ignore", divide="ignore"):
        n = np.sum(np.isfinite(v), axis=1)
        mean = np.nanmean(np.where(n[:, None] > 0, v, 0.0), axis=1)
        mean[n == 0] = np.nan
        sem = np.nanstd(v, axis=1, ddof=1) / np.sqrt(n) if v.shape[1] > 1 else np.zeros(len(mean))
    meas = MEASURED[dt.kind]
    c = dt.normalise.get(meas)
    if c is not None:
        d = mean[c["row"]] if c["by"] == "row" else _norm_value(c, ps, roles, rng)
        mean, sem = mean / d, sem / abs(d)
    return mean, sem, loads, int(v.shape[1])


def score(dt: DataTarget, mean, sem) -> dict:
    """Weighted least squares: chi2 = sum(((model - data) / sd)^2); the
    target's score is sqrt(chi2) (the objective adds weight x chi2); met when
    every row is within Z_MET sd of the data."""
    from .evaluate import UNDEFINED_SCORE, Z_MET

    r = (mean - dt.y) / dt.sd
    rows = [{"x": float(x), "data": float(y), "sd": float(s), "model": float(m), "sem": float(e),
             "residual": float(z)} for x, y, s, m, e, z in zip(dt.x, dt.y, dt.sd, mean, sem, r)]
    if not np.all(np.isfinite(r)):
        return {"value": math.nan, "sem": math.nan, "n": dt.n, "bound": "", "score": UNDEFINED_SCORE * math.sqrt(dt.n),
                "met": False, "rows": rows}
    chi2 = float(np.sum(r ** 2))
    return {"value": chi2, "sem": None, "n": dt.n, "bound": "", "score": math.sqrt(chi2),
            "met": bool(np.all(np.abs(r) <= Z_MET)), "rows": rows}
