"""File names and command-line text of the study plan: how a number, a
condition and a frequency appear in a path, and options quoted for a shell."""

from __future__ import annotations

import json
import shlex

from ..figures.registry import fmt_num  # one spelling of a number in every name

NUMBER = r"[0-9]+(\.[0-9]+)?"
CONDITION = r"[A-Za-z0-9_][A-Za-z0-9_.-]*"


# the output root's folders of everything but the protocol studies (a study's key names its folder)
FOLDERS = ("attribution", "benchmarks", "excitation", "figures", "fv", "isometric", "logs", "protocols",
           "sensitivity_global", "series", "validation")


class PlanError(ValueError):
    """A config mistake: one line naming the key (the DAG stops before any job runs)."""


def fail(msg):
    raise PlanError(f"config: {msg}")


def fmt_signed(x):
    return ("-" if float(x) < 0 else "") + fmt_num(abs(float(x)))


def cli_args(*pairs):
    """Shell-quoted options from (flag, value) pairs."""
    return " ".join(shlex.quote(str(a)) for pair in pairs for a in pair)


def wildcards_json(wildcards):
    """A job's wildcards as the quoted JSON of its --wildcards option."""
    return shlex.quote(json.dumps(dict(wildcards.items()), sort_keys=True))


def union(*lists):
    return sorted({float(x) for lst in lists for x in lst})


class Files:
    """The paths of every output under the output root."""

    def __init__(self, root, studies=None):
        self.root = root
        self.studies = studies  # the protocol studies (their file names)

    def out(self, *parts):
        return "/".join([self.root, *map(str, parts)])

    def log(self, *parts):
        return self.out("logs", *parts)

    def excitation(self, cond, f):
        return self.out("excitation", cond, f"f{fmt_num(f)}Hz.nc")

    def fv(self, cond, f):
        return self.out("fv", cond, f"f{fmt_num(f)}Hz.nc")

    def isometric(self, cond, f):
        return self.out("isometric", cond, f"f{fmt_num(f)}Hz.nc")

    def series(self, cond, protocol):
        return self.out("series", cond, f"{protocol}.nc")

    def study(self, cond, key, *values):
        """A protocol study's job at grid values `values` (in the grid's order)."""
        return self.out(key, cond, self.studies.point_name(key, *values) + ".nc")
