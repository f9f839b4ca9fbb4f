# Helpers shared by the rules: parameter recipes of the conditions, and the
# resolved parameter subsets that go into each job's `params:`.

import json
import os
import shlex
from pathlib import Path

# the CLI jobs and the DAG read the parameter files of this workflow's config/
os.environ["MYOFIBER_CONFIG"] = str(Path(workflow.basedir) / "config")

from myofiber.params import ParameterError, resolve

EXCITATION_GROUPS = ("excitation", "excitation_numerics")


def condition(name):
    try:
        return config["conditions"][name]
    except KeyError:
        raise ValueError(f"unknown condition {name!r}; defined: {sorted(config['conditions'])}")


def resolved(name):
    c = condition(name)
    try:
        return resolve(c.get("set", "paper"), c.get("overlays", []), c.get("overrides", []))
    except ParameterError as exc:
        raise ValueError(f"condition {name!r}: {exc}") from None


def param_subset(name, groups):
    """The resolved values a job reads: a change in any of them reruns it."""
    return json.dumps(resolved(name).subset(groups), sort_keys=True)


def relevant_overrides(name, groups):
    """The condition's overrides that change a value in `groups` (directly or
    through a derived parameter): a job is run with these only, so an edit of
    a parameter it does not read changes neither its command nor its params."""
    c = condition(name)
    overrides = list(c.get("overrides", []))
    if groups is None:
        return overrides
    full = resolved(name).subset(groups)
    keep = []
    for i, o in enumerate(overrides):
        rest = overrides[:i] + overrides[i + 1:]
        if resolve(c.get("set", "paper"), c.get("overlays", []), rest).subset(groups) != full:
            keep.append(o)
    return keep


def param_args(name, groups=None):
    c = condition(name)
    args = ["--set", c.get("set", "paper")]
    for ov in c.get("overlays", []):
        args += ["--overlay", ov]
    for o in relevant_overrides(name, groups):
        args += ["--param", o]
    return " ".join(shlex.quote(a) for a in args)


def fmt_num(x):
    return f"{x:g}"


# validate every condition up front: a bad overlay or override stops the DAG
for _name in config["conditions"]:
    resolved(_name)
