# What the rules ask of the study plan (myofiber.plan): it alone knows
# condition names, studies, frequencies and file names, and checks the
# config; here are only the functions of wildcards the rules call.  The
# Python layer (the `myofiber` CLI) receives roles through options.

import json
import os
from pathlib import Path

from snakemake.exceptions import WorkflowError

from myofiber import plan

try:
    PLAN = plan.Plan(config, workflow.basedir, workflow.configfiles)
except plan.PlanError as exc:
    raise WorkflowError(str(exc)) from None

C, FIG, GSA, STUDIES = PLAN.conditions, PLAN.figures, PLAN.morris, PLAN.studies
ENV = "../envs/myofiber.yaml"
PROVENANCE_ARGS = PLAN.provenance_args
EXC = config["excitation"]
FORMATS, FIG_STYLE = FIG.FORMATS, FIG.FIG_STYLE
out, log_file = PLAN.files.out, PLAN.files.log
cli_args, fmt_num, wildcards_json = plan.cli_args, plan.fmt_num, plan.wildcards_json


def job_parameters(w, groups=plan.ALL_GROUPS):
    """The resolved values a job reads: a change in any of them reruns it."""
    return C.param_subset(w.condition, groups)


def job_args(w, groups=plan.ALL_GROUPS):
    """The job's recipe as options (only the overrides `groups` read)."""
    return C.param_args(w.condition, groups)


def checked(w, kind, value):
    """`value` (a job's param), once the plan has made the checks the job's
    command makes before a run: a job that would refuse stops the DAG."""
    PLAN.check_job(kind, w.condition, float(w.freq) if "freq" in w.keys() else 0.0)
    return value


def figure_job(w):
    return FIG.job(w.figset, w.fig)


def calibrated_outputs(w):
    """The calibrated set's figures and report, once the fit has written its best point."""
    checkpoints.calibrate_fit.get()
    return PLAN.calibrated_outputs()
