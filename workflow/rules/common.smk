# Helpers shared by the rules: the conditions (parameter recipes), the
# resolved parameter subsets that go into each job's `params:`, and the file
# lists of every study.

import json
import os
import shlex
from pathlib import Path

# the CLI jobs (--config-dir) and the DAG read the parameter files of this
# workflow's config/; one thread per job: Snakemake runs the jobs side by side
CONFIG_DIR = Path(workflow.basedir) / "config"
for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

from myofiber.params import ParameterError, resolve

EXCITATION_GROUPS = ("excitation", "excitation_numerics")
ALL_GROUPS = None  # mechanical jobs read every group


def fmt_num(x):
    return f"{float(x):g}"


def _conditions():
    """Configured conditions plus the sensitivity study's scaled ones, each
    with the global overrides in front of its own."""
    conds = {k: dict(v) for k, v in config["conditions"].items()}
    sens = config["studies"]["sensitivity"]
    base = conds[sens["base"]]
    for par in sens["parameters"]:
        for scale in sens["scales"]:
            if float(scale) == 1.0:
                continue
            conds[f"{par}_x{fmt_num(scale)}"] = dict(
                base, overrides=list(base.get("overrides", [])) + [f"{par}*={fmt_num(scale)}"])
    for c in conds.values():
        c["overrides"] = list(config.get("overrides", [])) + list(c.get("overrides", []))
    return conds


CONDITIONS = _conditions()


def sensitivity_condition(par, scale):
    return config["studies"]["sensitivity"]["base"] if float(scale) == 1.0 else f"{par}_x{fmt_num(scale)}"


def condition(name):
    try:
        return CONDITIONS[name]
    except KeyError:
        raise ValueError(f"unknown condition {name!r}; defined: {sorted(CONDITIONS)}") from None


_RESOLVED = {}


def resolved(name, overrides=None):
    c = condition(name)
    ov = tuple(c.get("overrides", []) if overrides is None else overrides)
    key = (name, ov)
    if key not in _RESOLVED:
        try:
            _RESOLVED[key] = resolve(c.get("set", "paper"), c.get("overlays", []), ov,
                                     base_dir=CONFIG_DIR / "params")
        except ParameterError as exc:
            raise ValueError(f"condition {name!r}: {exc}") from None
    return _RESOLVED[key]


def param_subset(name, groups):
    """The resolved values a job reads: a change in any of them reruns it."""
    ps = resolved(name)
    return ps.canonical_json(groups) if groups else ps.canonical_json()


def relevant_overrides(name, groups):
    """The condition's overrides that change a value in `groups` (directly or
    through a derived parameter): a job is run with these only, so an edit of
    a parameter it does not read changes neither its command nor its params."""
    overrides = list(condition(name).get("overrides", []))
    if groups is None:
        return overrides
    full = resolved(name).subset(groups)
    return [o for i, o in enumerate(overrides)
            if resolved(name, overrides[:i] + overrides[i + 1:]).subset(groups) != full]


def param_args(name, groups=None):
    c = condition(name)
    args = ["--config-dir", os.path.relpath(CONFIG_DIR), "--set", c.get("set", "paper")]
    for ov in c.get("overlays", []):
        args += ["--overlay", ov]
    for o in relevant_overrides(name, groups):
        args += ["--param", o]
    return " ".join(shlex.quote(a) for a in args)


def replicates_of(name):
    reps = config["replicates"]
    if name == config["studies"]["audit"]["condition"]:
        return reps["reference"]
    sens = config["studies"]["sensitivity"]
    if any(name == f"{p}_x{fmt_num(s)}" for p in sens["parameters"] for s in sens["scales"]):
        return reps["sensitivity"]
    return reps["isotonic"]


def loads_pN(name):
    T0 = resolved(name)["T0_ref"]
    return [fmt_num(round(tb * T0, 6)) for tb in config["loads_TB"]]


def wildcards_json(w):
    return shlex.quote(json.dumps(dict(w.items()), sort_keys=True))


def fv_file(cond, f):
    return f"results/fv/{cond}/f{fmt_num(f)}Hz.nc"


# validate every condition up front: a bad overlay or override stops the DAG
for _name in CONDITIONS:
    resolved(_name)
