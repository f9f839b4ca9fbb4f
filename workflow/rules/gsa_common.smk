# Helpers of the global sensitivity study (workflow/rules/global_sensitivity.smk;
# issue 18): the sample points, their recipes and seeds, the file names.
# The design is drawn only when a point job is built (SALib is imported
# then, not on every parse); its size is known without it.

from myofiber import sensitivity as gsa_lib
from myofiber.params import load_spec
from myofiber.validation import load_targets

GSA = ST["global_sensitivity"]
GSA_N = GSA["trajectories"] * (len(GSA["factors"]) + 1)
GSA_POINTS = gsa_lib.point_names(GSA_N, GSA["repeats"])
GSA_FREQS = [fmt_num(f) for f in GSA["frequencies"]]


def _gsa_check(cfg):
    """Config mistakes of the study stop the DAG: unknown sets, parameters,
    overlays or outputs (cheap checks: no parameter set is resolved)."""
    try:
        gsa_lib.check_factors(GSA["factors"])
        targets = load_targets(CONFIG_DIR.parent / cfg["validation"]["targets"])
        _, clamp = gsa_lib.required_files(GSA["outputs"], targets, GSA["frequencies"])
    except ValueError as exc:
        config_error(f"studies.global_sensitivity: {exc}")
    for s in GSA["sets"]:
        if s not in cfg["figure_sets"]:
            config_error(
                f"studies.global_sensitivity.sets names {s!r}, which is not a figure set"
            )
    specs = load_spec(PARAMS_DIR)
    for f in GSA["factors"]:
        p = f.get("param")
        if p is not None and (p not in specs or specs[p].kind != "float"):
            config_error(
                f"studies.global_sensitivity.factors: {p!r} is not a real-valued parameter of paper.yaml"
            )
        o = f.get("overlay")
        if o is not None and not (PARAMS_DIR / "overlays" / f"{o}.yaml").is_file():
            config_error(f"studies.global_sensitivity.factors: unknown overlay {o!r}")
    return [fmt_num(f) for f in clamp]


GSA_CLAMP_FREQS = _gsa_check(config)
_GSA_RECIPES = {}


def gsa_recipe(point):
    """(base seed, {"overlays", "overrides"} added to the set's recipe) of one
    sample point (the repeats of the set's own point add nothing)."""
    if not _GSA_RECIPES:
        X = gsa_lib.design(
            GSA["factors"], GSA["trajectories"], GSA["levels"], config["seed"]
        )
        off = {
            f["overlay"]: gsa_lib.off_settings(f["overlay"], base_dir=PARAMS_DIR)
            for f in GSA["factors"]
            if "overlay" in f
        }
        for i, name in enumerate(GSA_POINTS):
            rec = (
                gsa_lib.point_recipe(GSA["factors"], X[i], off)
                if i < len(X)
                else {"overlays": [], "overrides": []}
            )
            _GSA_RECIPES[name] = (gsa_lib.point_seed(config["seed"], i), rec)
    try:
        return _GSA_RECIPES[point]
    except KeyError:
        raise WorkflowError(f"no sample point {point!r} in the design") from None


def gsa_args(w):
    c = condition(w.gset)
    rec = gsa_recipe(w.point)[1]
    pairs = [("--config-dir", os.path.relpath(CONFIG_DIR)), ("--set", c["set"])]
    pairs += [("--overlay", ov) for ov in c["overlays"] + rec["overlays"]]
    pairs += [("--param", o) for o in c["overrides"] + rec["overrides"]]
    return cli_args(*pairs)


def gsa_parameters(w):
    """The resolved values a point's jobs read (its set's condition plus the
    point's recipe): like every simulating rule's `parameters`, an edit of
    any of them reruns the point."""
    c = condition(w.gset)
    rec = gsa_recipe(w.point)[1]
    try:
        ps = resolve(
            c["set"],
            c["overlays"] + rec["overlays"],
            c["overrides"] + rec["overrides"],
            base_dir=PARAMS_DIR,
        )
    except ParameterError as exc:
        config_error(f"studies.global_sensitivity, point {w.point}: {exc}")
    return ps.canonical_json()


def gsa_loads(w):
    T0 = resolved(w.gset)["T0_ref"]
    return " ".join(fmt_num(round(tb * T0, 6)) for tb in GSA["loads_TB"])


def gsa_file(s, *parts):
    return out("sensitivity_global", s, *parts)


def gsa_point_files(s, point):
    """A point's F-V files and clamps."""
    return [gsa_file(s, "points", point, f"f{f}Hz.nc") for f in GSA_FREQS] + [
        gsa_file(s, "points", point, f"clamp_f{f}Hz.nc") for f in GSA_CLAMP_FREQS
    ]


def gsa_figures(s, ext):
    """The gather's figures: one mu*-sigma plane per output, the robustness."""
    outs = [o for o in GSA["outputs"] if o not in gsa_lib.DERIVED]
    return [
        gsa_file(s, "figures", f"{stem}.{ext}")
        for stem in gsa_lib.figure_names(outs + list(gsa_lib.DERIVED))
    ]


def gsa_outputs():
    return [gsa_file(s, "morris.json") for s in GSA["sets"]]
