"""The study plan: the workflow's config turned into conditions, jobs and
file lists (the Snakemake rules only ask it).

`Plan(config, basedir)` checks the config (a `PlanError`, one line naming
the key, for a mistake) and holds the conditions with their generated
variants, the figure table, the validation inputs derived from the targets
file, the attribution variants, the protocol files, the protocol studies
and the Morris sample points.  Building it imports neither the engine nor
Numba's kernels, xarray or matplotlib: the checks that need the engine (a
job's run size, a protocol's compilation) run when a job is planned
(`check_job`, `protocol_replicates`, `study_variables`)."""

from __future__ import annotations

import json
import os
from pathlib import Path

from ..protocols import registry
from ..validation import load_targets
from ..yamlio import YAMLInputError, load_strict
from . import calibrated, inputs, jobs, protocols
from .conditions import ALL_GROUPS, EXCITATION_GROUPS, Conditions, check_sets
from .figures import FigureTable
from .morris import MorrisPlan
from .names import CONDITION, NUMBER, Files, PlanError, cli_args, fail, fmt_num, wildcards_json

__all__ = ["Plan", "PlanError", "ALL_GROUPS", "EXCITATION_GROUPS", "CONDITION", "NUMBER", "SERIES", "cli_args",
           "fmt_num", "wildcards_json"]

SERIES = registry.SERIES


def check_config_files(paths):
    """A duplicate key in a config file would otherwise silently keep the last one."""
    for p in paths:
        try:
            load_strict(p)
        except YAMLInputError as exc:
            fail(str(exc))


def drop_null_sets(config):
    """Leave out, in place, the figure sets given as null (a merged config
    cannot delete a key, so it sets it to null); the rules and the report's
    captions read the same dict."""
    sets = config["figure_sets"]
    for name in [k for k, v in sets.items() if v is None]:
        del sets[name]
    if not sets:
        fail("figure_sets: every figure set is null; at least one is needed")
    return config


class Plan:
    """The plan of config `config` for the workflow in `basedir` (its
    config/ holds the parameter sets, overlays, targets and protocol files)."""

    def __init__(self, config, basedir, configfiles=()):
        check_config_files(configfiles)
        drop_null_sets(config)
        self.config = config
        self.basedir = Path(basedir)
        self.studies = protocols.ProtocolStudies(config, self.basedir / "workflow" / "schemas" / "config.schema.yaml")
        self.files = Files(config["output_root"], self.studies)
        self.excitation = config["excitation"]
        check_sets(config, self.studies.studies)
        # the calibrated figure set's conditions and figures are planned beside
        # the others (its jobs resolve their parameters once the fit has run),
        # but `all` keeps to the configured figure sets
        extended, self.calibrated = calibrated.extend(config, self.files, self.basedir)
        self.conditions = Conditions(extended, self.basedir / "config" / "params")
        self.figures = FigureTable(extended, self.files, in_all=config["figure_sets"])
        self.targets = self._targets()
        self.validation_inputs = inputs.validation_inputs(config, self.targets, self.files)
        self.validation_columns = inputs.validation_columns(config)
        # the report with the calibrated set's column beside the others' (the
        # same report when the config names no calibrated set)
        if self.calibrated is None:
            self.calibrated_validation_inputs, self.calibrated_validation_columns = \
                self.validation_inputs, self.validation_columns
        else:
            self.calibrated_validation_inputs = inputs.validation_inputs(extended, self.targets, self.files)
            self.calibrated_validation_columns = inputs.validation_columns(extended)
        att = config["studies"]["attribution"]
        self.attribution_variants = json.dumps(inputs.attribution_names(att["factors"]), sort_keys=True)
        self.attribution_inputs = inputs.attribution_inputs(att, self.files)
        self._attribution_conditions = frozenset(inputs.attribution_conditions(att["factors"]))
        self.attribution_factors = json.dumps(self.conditions.overlay_descriptions(att["factors"]), sort_keys=True)
        self.protocol_files = protocols.protocol_files(config)
        self.protocol_outputs = [self.files.out("protocols", s, f"{stem}.png")
                                 for s in config["protocols"]["sets"] for stem in self.protocol_files]
        self.study_outputs = self.studies.outputs(self.files)
        self.morris = MorrisPlan(config, self.targets, self.conditions, self.files)

    def _targets(self):
        try:
            return load_targets(self.basedir / self.config["validation"]["targets"])
        except ValueError as exc:
            fail(f"validation.targets: {exc}")

    def calibrated_outputs(self):
        """What `snakemake calibrated` builds: the calibrated set's figures and
        the validation report with its column (none without a calibrated set)."""
        if self.calibrated is None:
            return []
        return self.figures.figure_outputs([self.calibrated]) + [
            self.files.out("validation", f"report_calibrated.{ext}") for ext in ("md", "json")]

    def priority(self, wildcards) -> int:
        """A simulation job's scheduling priority (Snakemake's `priority`): 1
        for the attribution's, else 0.  The attribution is the longest single
        job (about 2 min of a full run) and reads 66 simulations; run first,
        they let it run beside the rest instead of alone at the end with one
        core idle.  (`--prioritize attribution` in a profile would add the
        attribution to every DAG, `global_sensitivity`'s too.)"""
        return 1 if wildcards.get("condition") in self._attribution_conditions else 0

    @property
    def provenance_args(self):
        """The git state of the workflow's own directory, not of wherever the package is installed."""
        return cli_args(("--workdir-git", os.path.relpath(self.basedir)))

    def check_job(self, kind, condition, frequency_hz=0.0):
        """PlanError if the job would refuse its values (the CLI's pre-run checks)."""
        jobs.check_job(self.conditions, self.excitation, kind, condition, frequency_hz)

    def checked(self, value, kind, condition, frequency_hz=0.0):
        """`value` (a job's param) once the job is checked: a rule's params ask through it."""
        self.check_job(kind, condition, frequency_hz)
        return value

    def protocol_replicates(self, stem, condition):
        """The replicates of a protocol-file job, its file checked for the condition first."""
        try:
            path = self.basedir / self.protocol_files[stem]
        except KeyError:
            raise PlanError(f"no protocol file named {stem!r}; configured: {sorted(self.protocol_files)}") from None
        protocols.check_protocol(path, self.conditions.resolved(condition))
        return self.config["protocols"]["replicates"]

    def study_variables(self, key, condition, point):
        """The --var options of a protocol-study job, once its protocol
        compiles with them for the condition."""
        variables = self.studies.variables(key, point)
        protocols.check_protocol(self.studies.protocol(key), self.conditions.resolved(condition), variables,
                                 f"studies.{key} at {point} for {condition!r}")
        return self.studies.variable_args(key, point)
