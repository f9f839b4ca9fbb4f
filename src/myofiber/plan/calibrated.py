"""The calibrated figure set: a figure set of the config (`calibrate.figure_set.like`)
with the calibration fit's best point on each of its conditions.

The fit writes its best point as an overlay file (`<output_root>/calibrate/best.yaml`);
each condition of the set is the `like` set's condition with that file added right
after the base condition's own overlays, so a role's overlays (pi20, ...) still come
last, as they do at every point of the fit.  The set's jobs are planned from the
start, but their parameters can be resolved only once the fit has written the file:
the workflow builds the set through a checkpoint (`snakemake calibrated`), never as
part of `all`."""

from __future__ import annotations

import copy

from ..yamlio import YAMLInputError, load_strict
from .names import fail


def best_overlay(files):
    """The fit's best point as an overlay file, relative to the workflow."""
    return files.out("calibrate", "best.yaml")


def _spec_recipe(basedir, spec_path):
    try:
        spec = load_strict(basedir / spec_path)
    except (OSError, YAMLInputError) as exc:
        fail(f"calibrate.spec: {exc}")
    if not isinstance(spec, dict) or "set" not in spec:
        # `set` is required of a fit spec (its schema): the fit would refuse it
        fail(f"calibrate.spec: {spec_path} is not a fit spec naming its `set`")
    return spec["set"], list(spec.get("overlays", []))


def extend(cfg, files, basedir):
    """(config with the calibrated set's conditions and figure set added, the
    set's name), or (cfg, None) when the config names no calibrated set."""
    cal = cfg.get("calibrate", {})
    fs = cal.get("figure_set")
    if not fs:
        return cfg, None
    name, like = fs["name"], fs["like"]
    if like not in cfg["figure_sets"]:
        fail(f"calibrate.figure_set.like names {like!r}, which is not a figure set; "
             f"figure sets: {sorted(cfg['figure_sets'])}")
    if any(c not in cfg["conditions"] for c in (like, *cfg["figure_sets"][like].values())):
        return cfg, None  # an undefined condition: the conditions' own check names it
    base = cfg["conditions"][like]
    set_name, overlays = base.get("set", "paper"), list(base.get("overlays", []))
    spec_set, spec_overlays = _spec_recipe(basedir, cal["spec"])
    if (set_name, overlays) != (spec_set, spec_overlays):
        fail(f"calibrate.figure_set.like {like!r} runs set {set_name!r} with overlays {overlays}, "
             f"but the fit ({cal['spec']}) fits set {spec_set!r} with overlays {spec_overlays}")
    best = best_overlay(files)

    def renamed(cond):
        return name + cond[len(like):] if cond.startswith(like) else f"{name}_{cond}"

    def variant(cond):
        c = cfg["conditions"][cond]
        own = list(c.get("overlays", []))
        if c.get("set", "paper") != set_name or own[:len(overlays)] != overlays:
            fail(f"calibrate.figure_set: condition {cond!r} of figure set {like!r} is not its base "
                 f"condition with more overlays, so the fit's point cannot be put on it")
        return dict(copy.deepcopy(c), overlays=overlays + [best] + own[len(overlays):])

    new = copy.deepcopy(cfg)
    roles = {role: renamed(cond) for role, cond in cfg["figure_sets"][like].items()}
    for cond, new_name in [(like, name), *((c, roles[r]) for r, c in cfg["figure_sets"][like].items())]:
        if new_name in cfg["conditions"] or new_name in cfg["figure_sets"]:
            fail(f"calibrate.figure_set.name {name!r}: condition {new_name!r} is already defined")
        new["conditions"][new_name] = variant(cond)
    new["figure_sets"][name] = roles
    return new, name
