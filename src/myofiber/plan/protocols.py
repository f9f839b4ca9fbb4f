"""Protocol files run for figure sets, and the protocol studies: a
built-in protocol swept over a grid (its registry entry's `Study`), one
job per (figure set, grid point) with the variables it passes to
`myofiber simulate`."""

from __future__ import annotations

import importlib
import itertools
import json
import re
import shlex
from pathlib import Path

from ..protocols import registry
from ..yamlio import loads_strict
from .names import FOLDERS, cli_args, fail, fmt_signed

SIGNED = r"-?[0-9]+(?:\.[0-9]+)?"


def protocol_files(cfg):
    """{stem: path as configured} of the protocol files (a stem names a job)."""
    files = {}
    for f in cfg["protocols"]["files"]:
        stem = Path(f).stem
        if stem in files:
            fail(f"protocols.files: two files named {stem!r}")
        files[stem] = f
    return files


def check_protocol(source, ps, variables=None, where=None):
    """Load the protocol (a file or a built-in's name) and compile it for
    parameter set `ps` with `variables` as the CLI reads them: a bad file or
    a value it refuses stops the DAG before its jobs run (the protocol
    package, with the engine, is imported here, not when the plan is built).
    `where`: the config key the values come from, named first."""
    from ..protocols import schedule

    try:
        schedule.compile_protocol(schedule.load(source), ps, {k: float(v) for k, v in (variables or {}).items()})
    except schedule.ProtocolError as exc:
        fail(f"{where}: {exc}" if where else str(exc))


class ProtocolStudies:
    """The config's protocol studies: `studies.<key>` blocks that are not
    one of the schema's own studies, each a built-in protocol's `Study`
    (by its default key, or by `protocol: <name>`), checked against the
    study's schema."""

    def __init__(self, config, schema_path):
        schema = loads_strict(Path(schema_path).read_text(), str(schema_path))
        own = schema["properties"]["studies"]["properties"]
        by_key, by_name = registry.studies(), {e.name: e for e in registry.REGISTRY if e.study}
        self.studies = {}  # key -> (Entry, config block)
        for key, block in config["studies"].items():
            if key in own:
                continue
            name = block.get("protocol") if isinstance(block, dict) else None
            entry = by_name.get(name) if name is not None else by_key.get(key)
            if entry is None:
                fail(f"studies.{key}: not a study; known: {sorted(own)}, or a protocol study of "
                     f"{sorted(by_name)} (by its key {sorted(by_key)} or `protocol:`)")
            if key in FOLDERS or not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]*", key):
                fail(f"studies.{key}: a protocol study's key names its folder: letters, digits and _, "
                     f"none of {list(FOLDERS)}")
            _validate(f"studies.{key}", block, study_schema(entry, schema["$defs"]))
            self.studies[key] = (entry, block)

    def study(self, key):
        return self.studies[key][1]

    def keys_regex(self):
        return "|".join(map(re.escape, self.studies)) or "(?!)"

    def point_regex(self):
        return "|".join(sorted({_pattern(e.study) for e, _ in self.studies.values()})) or "(?!)"

    def points(self, key):
        """[{field: value as named}] of the study's grid, in loop order."""
        e, block = self.studies[key]
        axes = [[fmt_signed(v) for v in block[k]] for k in e.study.grid.values()]
        return [dict(zip(e.study.grid, vals)) for vals in itertools.product(*axes)]

    def point_name(self, key, *values):
        e = self.studies[key][0]
        return e.study.point.format(**{f: fmt_signed(v) for f, v in zip(e.study.grid, values)})

    def outputs(self, files):
        """Every job's file (the protocol studies are part of `all`)."""
        return [files.out(key, s, e.study.point.format(**p) + ".nc")
                for key, (e, block) in self.studies.items() for s in block["sets"] for p in self.points(key)]

    def parse(self, key, point):
        """{field: value as named} of a job's file name."""
        e = self.studies[key][0]
        m = re.fullmatch(_pattern(e.study, named=True), point)
        if m is None:
            fail(f"studies.{key}: {point!r} is not a point name of the form {e.study.point!r}")
        return m.groupdict()

    def protocol(self, key):
        return self.studies[key][0].name

    def replicates(self, key):
        return self.study(key)["replicates"]

    def variables(self, key, point):
        """{protocol variable: value} of one job."""
        e, block = self.studies[key]
        fields = self.parse(key, point)
        spec = e.study.variables
        if isinstance(spec, str):
            mod, fn = spec.split(":")
            return getattr(importlib.import_module(f"myofiber.protocols.{mod}"), fn)(block, fields)
        return {var: fields[src] if src in fields else block[src] for var, src in spec.items()}

    def variable_args(self, key, point):
        return cli_args(*(("--var", f"{k}={v}") for k, v in self.variables(key, point).items()))

    def wildcards(self, key, condition, point):
        """The job's --wildcards: its condition and grid values, by field."""
        return shlex.quote(json.dumps({"condition": condition, **self.parse(key, point)}, sort_keys=True))


def study_schema(entry, defs):
    """The JSON schema of a protocol study's config block."""
    own = entry.study.schema
    return {"type": "object", "additionalProperties": False, "$defs": defs,
            "required": ["sets", "replicates", *own["required"]],
            "properties": {"sets": {"$ref": "#/$defs/set_list"}, "protocol": {"const": entry.name},
                           "replicates": {"$ref": "#/$defs/replicate_count"}, **own["properties"]}}


def _validate(key, block, schema):
    import jsonschema

    err = jsonschema.exceptions.best_match(jsonschema.Draft202012Validator(schema).iter_errors(block))
    if err is not None:
        where = ".".join([key, *map(str, err.absolute_path)])
        fail(f"{where}: {err.message}")


def _pattern(study, named=False):
    parts = re.split(r"\{(\w+)\}", study.point)
    return "".join(re.escape(p) if i % 2 == 0 else (f"(?P<{p}>{SIGNED})" if named else f"(?:{SIGNED})")
                   for i, p in enumerate(parts))
