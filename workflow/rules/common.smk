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


def param_args(name):
    c = condition(name)
    args = ["--set", c.get("set", "paper")]
    for ov in c.get("overlays", []):
        args += ["--overlay", ov]
    for o in c.get("overrides", []):
        args += ["--param", o]
    return " ".join(shlex.quote(a) for a in args)


def fmt_num(x):
    return f"{x:g}"


# validate every condition up front: a bad overlay or override stops the DAG
for _name in config["conditions"]:
    resolved(_name)
