"""The figures the workflow builds: the figure registry's table of the
config (myofiber.figures.registry: per figure set, each figure's inputs,
options and place in the report) with the inputs as file names."""

from __future__ import annotations

import json

from ..figures import registry
from .names import PlanError


class FigureTable:
    """The config's figure jobs and what the rules read from them."""

    def __init__(self, config, files, in_all=None):
        self.files = files
        self.in_all = list(config["figure_sets"] if in_all is None else in_all)
        self.FORMATS = list(config["figures"]["formats"])
        self.FIG_STYLE = json.dumps(config["figures"]["style"], sort_keys=True)
        try:
            self.table = registry.figure_table(config)
            self.audit = registry.audit_job(config)
        except ValueError as exc:
            raise PlanError(f"config: {exc}") from None
        self.jobs = registry.figures_by_name(self.table)
        self.FIGURE_NAMES = sorted(self.jobs)
        self.AUDIT_INPUTS = self.inputs(self.audit)
        self.AUDIT_OPTIONS = json.dumps(self.audit.builder_options, sort_keys=True)

    def inputs(self, job):
        """The simulation files of a job (the registry names them by kind)."""
        return [getattr(self.files, i.kind)(i.condition, *i.args) for i in job.inputs]

    def job(self, figset, fig):
        try:
            return self.table[figset][fig]
        except KeyError:
            raise PlanError(f"figure set {figset!r} has no figure {fig!r}") from None

    def figure_inputs(self, figset, fig):
        return self.inputs(self.job(figset, fig))

    def figure_options(self, figset, fig):
        return json.dumps(self.job(figset, fig).builder_options, sort_keys=True)

    def figure_outputs(self, sets=None):
        """The figure files of `sets` (default: the figure sets `all` builds)."""
        sets = self.in_all if sets is None else sets
        return [self.files.out("figures", s, f"{fig}.{ext}")
                for s in sets for fig in self.table[s] for ext in self.FORMATS]
