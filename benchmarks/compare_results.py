"""Two results trees, file by file: does a change that should change no
number (a redesign, an exact speed-up) leave every output as it was?

    python benchmarks/compare_results.py OLD_RESULTS NEW_RESULTS

Every NetCDF file present in both is compared with netCDF4 (no decoding):
its dimensions, its global attributes bar the provenance that names the
run (times, commit, paths, command line, software versions), and per
variable, in order, the dtype, dimensions, filters, chunking, attributes
and bytes. Other files are compared by bytes and listed when they differ
(figures and timing tables embed times; JSON reports their provenance).
Exit 0 when every NetCDF file agrees, 1 when one differs.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import netCDF4
import numpy as np

# the global attributes that say which run made a file, not what is in it
RUN_ATTRS = {"created", "date_created", "history", "myofiber_location", "git_commit", "git_dirty",
             "git_diff_sha256", "git_workdir", "command", "software_versions", "host"}


def layout(path, ignore=RUN_ATTRS) -> tuple:
    """(dimensions, global attributes bar `ignore`, variables) of a NetCDF file, raw."""
    with netCDF4.Dataset(path) as d:
        d.set_auto_maskandscale(False)
        glob = [(k, d.getncattr(k)) for k in d.ncattrs() if k not in ignore]
        variables = []
        for name, v in d.variables.items():
            v.set_auto_chartostring(False)
            variables.append((name, str(v.dtype), v.dimensions, str(v.filters()), str(v.chunking()),
                              [(k, v.getncattr(k)) for k in v.ncattrs()], v[...].tobytes()))
        return [(k, len(x)) for k, x in d.dimensions.items()], glob, variables


def _eq(a, b) -> bool:
    if isinstance(a, (list, tuple)):
        return isinstance(b, (list, tuple)) and len(a) == len(b) and all(_eq(x, y) for x, y in zip(a, b))
    if isinstance(a, float) and a != a:
        return isinstance(b, float) and b != b
    return type(a) is type(b) and bool(np.all(a == b))


FIELDS = ("dtype", "dimensions", "filters", "chunking", "attributes", "data")


def compare_nc(a, b, ignore=RUN_ATTRS) -> list[str]:
    """What differs between two NetCDF files, one line each ([] if nothing);
    the global attributes in `ignore` are left out."""
    (da, ga, va), (db, gb, vb) = layout(a, ignore), layout(b, ignore)
    out = []
    if not _eq(da, db):
        out.append(f"dimensions {da} != {db}")
    ka, kb = dict(ga), dict(gb)
    for k in sorted(set(ka) | set(kb)):
        if not _eq([ka.get(k)], [kb.get(k)]):
            out.append(f"global attribute {k}")
    if [v[0] for v in va] != [v[0] for v in vb]:
        out.append(f"variables {[v[0] for v in va]} != {[v[0] for v in vb]}")
    by = {v[0]: v for v in vb}
    for v in va:
        w = by.get(v[0])
        if w is not None:
            out += [f"{v[0]}: {f}" for i, f in enumerate(FIELDS, 1) if not _eq([v[i]], [w[i]])]
    return out


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("old", type=Path)
    ap.add_argument("new", type=Path)
    args = ap.parse_args(argv)
    for d in (args.old, args.new):
        if not d.is_dir():
            ap.error(f"{d}: not a directory")
    fa = {p.relative_to(args.old) for p in args.old.rglob("*") if p.is_file()}
    fb = {p.relative_to(args.new) for p in args.new.rglob("*") if p.is_file()}
    for side, only in (("old", fa - fb), ("new", fb - fa)):
        if only:
            print(f"only in {side}: {len(only)} file(s), e.g. {', '.join(map(str, sorted(only)[:5]))}")
    n_nc, bad, other = 0, 0, []
    for rel in sorted(fa & fb):
        if rel.suffix == ".nc":
            n_nc += 1
            diffs = compare_nc(args.old / rel, args.new / rel)
            bad += bool(diffs)
            for line in diffs[:10]:
                print(f"{rel}: {line}")
        elif (args.old / rel).read_bytes() != (args.new / rel).read_bytes():
            other.append(str(rel))
    print(f"{n_nc} NetCDF files in both, {bad} differ")
    print(f"{len(other)} other files differ by bytes" + (f", e.g. {', '.join(other[:8])}" if other else ""))
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
