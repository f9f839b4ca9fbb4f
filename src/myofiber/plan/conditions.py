"""The table of conditions: the configured ones plus the variants the
sensitivity scans and the attribution study generate, each resolved to its
parameter set, and the command-line recipe a job of it runs with."""

from __future__ import annotations

import os

from ..figures.registry import scan_condition as sensitivity_name
from ..params import ParameterError, overlay_info, overlay_is_path, resolve
from .names import PlanError, cli_args, fail, fmt_num

EXCITATION_GROUPS = ("excitation", "excitation_numerics")
ALL_GROUPS = None  # mechanical jobs read every group


def attribution_names(factors):
    """{"paper", "reference", "one_in": {factor: name}, "one_out": {...}}: the
    attribution study's variants."""
    return {
        "paper": "attr-paper",
        "reference": "attr-reference",
        "one_in": {f: f"attr-in-{f}" for f in factors},
        "one_out": {f: f"attr-out-{f}" for f in factors},
    }


def build_conditions(cfg):
    """Configured conditions plus the ones the sensitivity and attribution
    studies generate, each with its recipe (global overrides first), its
    replicate counts and its load grid.  A generated name may not collide
    with another."""
    table = {}

    def add(name, recipe, origin, replicates, loads_TB):
        if name in table:
            fail(f"condition {name!r} of {origin} collides with the one of {table[name]['origin']}")
        table[name] = {
            "set": recipe.get("set", "paper"),
            "overlays": list(recipe.get("overlays", [])),
            "overrides": list(recipe.get("overrides", [])),
            "origin": origin,
            "replicates": dict(replicates),
            "loads_TB": list(loads_TB),
        }

    def need(name, where):
        if name not in table:
            fail(f"{where} names condition {name!r}, which is not defined; defined: {sorted(table)}")
        return table[name]

    glob = list(cfg.get("overrides", []))
    for name, c in cfg["conditions"].items():
        rec = dict(c, overrides=glob + list(c.get("overrides", [])))
        add(name, rec, "conditions", cfg["replicates"], cfg["loads_TB"])
    for name, roles in cfg["figure_sets"].items():
        need(name, "figure_sets")
        for role, cond in roles.items():
            need(cond, f"figure_sets.{name}.{role}")

    sens = cfg["studies"]["sensitivity"]
    for s in sens["sets"]:
        if s not in cfg["figure_sets"]:
            fail(f"studies.sensitivity.sets names {s!r}, which is not a figure set")
        base = table[s]
        reps = dict(base["replicates"], isotonic=sens["replicates"])
        for par in sens["parameters"]:
            for scale in sens["scales"]:
                if float(scale) != 1.0:
                    rec = dict(base, overrides=base["overrides"] + [f"{par}*={fmt_num(scale)}"])
                    add(sensitivity_name(s, par, scale), rec, "studies.sensitivity", reps, base["loads_TB"])

    att = cfg["studies"]["attribution"]
    paper = need(att["paper"], "studies.attribution.paper")
    need(att["reference"], "studies.attribution.reference")
    reps, loads = att["replicates"], att["loads_TB"]
    names = attribution_names(att["factors"])
    add(names["paper"], paper, "studies.attribution", reps, loads)
    # the composition of every factor on the paper condition (checked to be
    # the reference condition), so that a what-if override of the paper
    # condition moves every variant alike
    composed = dict(paper, overlays=paper["overlays"] + list(att["factors"]))
    add(names["reference"], composed, "studies.attribution", reps, loads)
    for f in att["factors"]:
        add(names["one_in"][f], dict(paper, overlays=paper["overlays"] + [f]), "studies.attribution", reps, loads)
        others = [g for g in att["factors"] if g != f]
        add(names["one_out"][f], dict(paper, overlays=paper["overlays"] + others), "studies.attribution", reps,
            loads)
    return table


def check_sets(cfg, study_keys=()):
    """Every study's `sets` names figure sets (`study_keys`: the protocol studies')."""
    sets = [("studies.audit", cfg["studies"]["audit"]["sets"]), ("protocols", cfg["protocols"]["sets"])]
    sets += [(f"studies.{k}", cfg["studies"][k]["sets"]) for k in ("global_sensitivity", *study_keys)]
    for key, names in sets:
        for s in names:
            if s not in cfg["figure_sets"]:
                fail(f"{key}.sets names {s!r}, which is not a figure set")


class Conditions:
    """The resolved conditions and their jobs' recipes."""

    def __init__(self, cfg, params_dir):
        self.params_dir = params_dir
        self.table = build_conditions(cfg)
        self._resolved = {}
        for name in self.table:
            if not self.pending(name):
                self.resolved(name)
        self._check_attribution(cfg["studies"]["attribution"])

    def __getitem__(self, name):
        try:
            return self.table[name]
        except KeyError:
            raise PlanError(f"unknown condition {name!r}; defined: {sorted(self.table)}") from None

    def __iter__(self):
        return iter(self.table)

    def pending(self, name):
        """Whether the condition reads an overlay file a job of the workflow has
        yet to write (the calibration fit's best point): it is resolved when a
        job of it is planned, after that job."""
        return any(overlay_is_path(ov) and not os.path.isfile(ov) for ov in self[name]["overlays"])

    def resolved(self, name, overrides=None):
        c = self[name]
        ov = tuple(c["overrides"] if overrides is None else overrides)
        key = (name, ov)
        if key not in self._resolved:
            try:
                self._resolved[key] = resolve(c["set"], c["overlays"], ov, base_dir=self.params_dir)
            except ParameterError as exc:
                fail(f"condition {name!r}: {exc}")
        return self._resolved[key]

    def param_subset(self, name, groups=ALL_GROUPS):
        """The resolved values a job reads: a change in any of them reruns it."""
        ps = self.resolved(name)
        return ps.canonical_json(groups) if groups else ps.canonical_json()

    def relevant_overrides(self, name, groups):
        """The condition's overrides that change a value in `groups` (directly or
        through a derived parameter): a job is run with these only, so an edit of
        a parameter it does not read changes neither its command nor its params."""
        overrides = self[name]["overrides"]
        if groups is None:
            return overrides
        full = self.resolved(name).subset(groups)
        return [o for i, o in enumerate(overrides)
                if self.resolved(name, overrides[:i] + overrides[i + 1:]).subset(groups) != full]

    def recipe_args(self, set_name, overlays, overrides):
        pairs = [("--config-dir", os.path.relpath(self.params_dir.parent)), ("--set", set_name)]
        pairs += [("--overlay", ov) for ov in overlays]
        pairs += [("--param", o) for o in overrides]
        return cli_args(*pairs)

    def param_args(self, name, groups=ALL_GROUPS):
        c = self[name]
        return self.recipe_args(c["set"], c["overlays"], self.relevant_overrides(name, groups))

    def replicates(self, name, kind):
        return self[name]["replicates"][kind]

    def loads_pN(self, name, loads_TB=None):
        T0 = self.resolved(name)["T0_ref"]
        grid = self[name]["loads_TB"] if loads_TB is None else loads_TB
        return [fmt_num(round(tb * T0, 6)) for tb in grid]

    def _check_attribution(self, att):
        """The factors, applied to the paper condition's set and overlays, must
        give exactly the reference condition's set and overlays (overrides are
        left out on both sides: the variants all carry the paper condition's)."""
        paper, ref = self[att["paper"]], self[att["reference"]]
        try:
            full = resolve(paper["set"], paper["overlays"] + list(att["factors"]), base_dir=self.params_dir)
            want = resolve(ref["set"], ref["overlays"], base_dir=self.params_dir)
        except ParameterError as exc:
            fail(f"studies.attribution: {exc}")
        if full.canonical_json() != want.canonical_json():
            diff = sorted(k for k in full.values if full[k] != want[k])
            fail(f"studies.attribution.factors do not compose condition {att['reference']!r}: they differ in {diff}")

    def overlay_descriptions(self, factors):
        """{factor: {"settings", "description"}} of the attribution's factors."""
        info = {}
        for f in factors:
            try:
                o = overlay_info(f, base_dir=self.params_dir)
            except ParameterError as exc:
                fail(f"studies.attribution.factors: {exc}")
            info[f] = {"settings": o["resolved"], "description": o["description"]}
        return info
