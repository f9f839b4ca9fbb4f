# Helpers shared by the rules.  This is the only place that knows condition
# names, studies and frequencies: it builds one table of conditions and one
# of figures from the config, and every rule's file list derives from them.
# The Python layer (the `myofiber` CLI) receives roles through options.

import json
import os
import shlex
from pathlib import Path

from snakemake.exceptions import WorkflowError

from myofiber import limits
from myofiber.figures import registry as figure_registry
from myofiber.params import ParameterError, overlay_info, resolve
from myofiber.protocols import registry as protocol_registry
from myofiber.protocols import run_size
from myofiber.yamlio import YAMLInputError, load_strict

# the workflow's own config/ (a copy of the project reads its own)
CONFIG_DIR = Path(workflow.basedir) / "config"
PARAMS_DIR = CONFIG_DIR / "params"
OUT = config["output_root"]
EXCITATION_GROUPS = ("excitation", "excitation_numerics")
ALL_GROUPS = None  # mechanical jobs read every group
NUMBER = r"[0-9]+(\.[0-9]+)?"
CONDITION = r"[A-Za-z0-9_][A-Za-z0-9_.-]*"


def config_error(msg):
    """A config mistake stops the DAG before any job runs."""
    raise WorkflowError(f"config: {msg}")


# a duplicate key in a config file would otherwise silently keep the last one
for _cf in workflow.configfiles:
    try:
        load_strict(_cf)
    except YAMLInputError as exc:
        config_error(str(exc))


def fmt_num(x):
    """A number as it appears in file names: no exponent, no trailing zeros."""
    text = f"{float(x):.6f}".rstrip("0").rstrip(".")
    return text or "0"


def cli_args(*pairs):
    """Shell-quoted options from (flag, value) pairs."""
    return " ".join(shlex.quote(str(a)) for pair in pairs for a in pair)


# ---- the table of conditions ---------------------------------------------------
def _build_conditions(cfg):
    """Configured conditions plus the ones the sensitivity and attribution
    studies generate, each with its recipe (global overrides first), its
    replicate counts and its load grid.  A generated name may not collide
    with another."""
    table = {}

    def add(name, recipe, origin, replicates, loads_TB):
        if name in table:
            config_error(
                f"condition {name!r} of {origin} collides with the one of {table[name]['origin']}"
            )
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
            config_error(
                f"{where} names condition {name!r}, which is not defined; defined: {sorted(table)}"
            )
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
            config_error(
                f"studies.sensitivity.sets names {s!r}, which is not a figure set"
            )
        base = table[s]
        reps = dict(base["replicates"], isotonic=sens["replicates"])
        for par in sens["parameters"]:
            for scale in sens["scales"]:
                if float(scale) != 1.0:
                    rec = dict(
                        base, overrides=base["overrides"] + [f"{par}*={fmt_num(scale)}"]
                    )
                    add(
                        f"{s}-{par}_x{fmt_num(scale)}",
                        rec,
                        "studies.sensitivity",
                        reps,
                        base["loads_TB"],
                    )

    att = cfg["studies"]["attribution"]
    paper = need(att["paper"], "studies.attribution.paper")
    need(att["reference"], "studies.attribution.reference")
    reps, loads = att["replicates"], att["loads_TB"]
    add("attr-paper", paper, "studies.attribution", reps, loads)
    # the composition of every factor on the paper condition (checked below to
    # be the reference condition), so that a what-if override of the paper
    # condition moves every variant alike
    composed = dict(paper, overlays=paper["overlays"] + list(att["factors"]))
    add("attr-reference", composed, "studies.attribution", reps, loads)
    for f in att["factors"]:
        add(
            f"attr-in-{f}",
            dict(paper, overlays=paper["overlays"] + [f]),
            "studies.attribution",
            reps,
            loads,
        )
        others = [g for g in att["factors"] if g != f]
        add(
            f"attr-out-{f}",
            dict(paper, overlays=paper["overlays"] + others),
            "studies.attribution",
            reps,
            loads,
        )
    return table


def _check_audit_sets(cfg):
    for s in cfg["studies"]["audit"]["sets"]:
        if s not in cfg["figure_sets"]:
            config_error(f"studies.audit.sets names {s!r}, which is not a figure set")


CONDITIONS = _build_conditions(config)
_check_audit_sets(config)


def condition(name):
    try:
        return CONDITIONS[name]
    except KeyError:
        raise WorkflowError(
            f"unknown condition {name!r}; defined: {sorted(CONDITIONS)}"
        ) from None


_RESOLVED = {}


def resolved(name, overrides=None):
    c = condition(name)
    ov = tuple(c["overrides"] if overrides is None else overrides)
    key = (name, ov)
    if key not in _RESOLVED:
        try:
            _RESOLVED[key] = resolve(c["set"], c["overlays"], ov, base_dir=PARAMS_DIR)
        except ParameterError as exc:
            config_error(f"condition {name!r}: {exc}")
    return _RESOLVED[key]


def param_subset(name, groups):
    """The resolved values a job reads: a change in any of them reruns it."""
    ps = resolved(name)
    return ps.canonical_json(groups) if groups else ps.canonical_json()


def relevant_overrides(name, groups):
    """The condition's overrides that change a value in `groups` (directly or
    through a derived parameter): a job is run with these only, so an edit of
    a parameter it does not read changes neither its command nor its params."""
    overrides = condition(name)["overrides"]
    if groups is None:
        return overrides
    full = resolved(name).subset(groups)
    return [
        o
        for i, o in enumerate(overrides)
        if resolved(name, overrides[:i] + overrides[i + 1 :]).subset(groups) != full
    ]


def param_args(name, groups=None):
    c = condition(name)
    pairs = [("--config-dir", os.path.relpath(CONFIG_DIR)), ("--set", c["set"])]
    pairs += [("--overlay", ov) for ov in c["overlays"]]
    pairs += [("--param", o) for o in relevant_overrides(name, groups)]
    return cli_args(*pairs)


def replicates_of(name, kind):
    return condition(name)["replicates"][kind]


def checked(w, kind, value):
    """`value` (a job's param), after the checks its command makes before a
    run, from the same functions (myofiber.limits, protocols.run_size): a
    job that would refuse its values stops the DAG instead."""
    ps = resolved(w.condition)
    f = float(w.freq) if "freq" in w.keys() else 0.0
    clamp = kind in ("excitation", "isotonic", "isometric")
    run = kind if clamp else kind.removesuffix("_control")  # a series protocol
    try:
        if f > 0:
            limits.check_frequency(f, ps["h_ap"])
        if kind == "excitation":
            limits.check_records(EXC["duration_ms"], EXC["sample_ms"])
        else:
            limits.check_replicates(
                replicates_of(w.condition, kind if clamp else "series")
            )
        limits.check_run_size(
            *run_size(
                run,
                ps,
                frequency_hz=f,
                duration_ms=EXC["duration_ms"],
                sample_ms=EXC["sample_ms"],
            )
        )
    except ValueError as exc:
        at = f" at {f:g} Hz" if f else ""
        config_error(f"condition {w.condition!r}, {kind}{at}: {exc}")
    return value


def loads_pN(name):
    T0 = resolved(name)["T0_ref"]
    return [fmt_num(round(tb * T0, 6)) for tb in condition(name)["loads_TB"]]


def wildcards_json(w):
    return shlex.quote(json.dumps(dict(w.items()), sort_keys=True))


# the attribution's reference variant must be the composition of its factors
def _check_attribution_factors(cfg):
    """The factors, applied to the paper condition's set and overlays, must
    give exactly the reference condition's set and overlays (overrides are
    left out on both sides: the variants all carry the paper condition's)."""
    att = cfg["studies"]["attribution"]
    paper, ref = condition(att["paper"]), condition(att["reference"])
    try:
        full = resolve(
            paper["set"], paper["overlays"] + list(att["factors"]), base_dir=PARAMS_DIR
        )
        want = resolve(ref["set"], ref["overlays"], base_dir=PARAMS_DIR)
    except ParameterError as exc:
        config_error(f"studies.attribution: {exc}")
    if full.canonical_json() != want.canonical_json():
        diff = sorted(k for k in full.values if full[k] != want[k])
        config_error(
            f"studies.attribution.factors do not compose condition {att['reference']!r}: they differ in {diff}"
        )


for _name in CONDITIONS:
    resolved(_name)
_check_attribution_factors(config)


# ---- file names -------------------------------------------------------------------
def out(*parts):
    return "/".join([OUT, *map(str, parts)])


def excitation_file(cond, f):
    return out("excitation", cond, f"f{fmt_num(f)}Hz.nc")


def fv_file(cond, f):
    return out("fv", cond, f"f{fmt_num(f)}Hz.nc")


def isometric_file(cond, f):
    return out("isometric", cond, f"f{fmt_num(f)}Hz.nc")


def series_file(cond, protocol):
    return out("series", cond, f"{protocol}.nc")


def work_loop_file(cond, f, phase):
    return out("work_loop", cond, f"f{fmt_num(f)}Hz_p{fmt_signed(phase)}.nc")


def length_step_file(cond, step):
    return out("length_steps", cond, f"step{fmt_signed(step)}nm.nc")


def fmt_signed(x):
    return ("-" if float(x) < 0 else "") + fmt_num(abs(float(x)))


def log_file(*parts):
    return out("logs", *parts)


def _union(*lists):
    return sorted({float(x) for lst in lists for x in lst})


# ---- the table of figures (myofiber.figures.registry) -------------------------------
ST = config["studies"]
MU = ST["motor_units"]
EXC = config["excitation"]
WL, LS, PR = ST["work_loop"], ST["length_steps"], config["protocols"]
FORMATS = list(config["figures"]["formats"])
FIG_STYLE = json.dumps(config["figures"]["style"], sort_keys=True)
# the registry's inputs are named by kind; these are their file names
INPUT_FILES = {
    "excitation": excitation_file,
    "fv": fv_file,
    "series": series_file,
    "work_loop": work_loop_file,
    "length_step": length_step_file,
}


def figure_inputs(job):
    return [INPUT_FILES[i.kind](i.condition, *i.args) for i in job.inputs]


try:
    FIGURE_TABLE = figure_registry.figure_table(config)
    AUDIT = figure_registry.audit_job(config)
except ValueError as exc:
    config_error(str(exc))
FIGURE_JOBS = figure_registry.figures_by_name(FIGURE_TABLE)
FIGURE_NAMES = sorted(FIGURE_JOBS)
AUDIT_INPUTS = figure_inputs(AUDIT)
AUDIT_OPTIONS = json.dumps(AUDIT.builder_options, sort_keys=True)


def figure_job(w):
    try:
        return FIGURE_TABLE[w.figset][w.fig]
    except KeyError:
        raise WorkflowError(
            f"figure set {w.figset!r} has no figure {w.fig!r}"
        ) from None


def figure_options(w):
    return json.dumps(figure_job(w).builder_options, sort_keys=True)


def figure_outputs():
    return [
        out("figures", s, f"{fig}.{ext}")
        for s, jobs in FIGURE_TABLE.items()
        for fig in jobs
        for ext in FORMATS
    ]


# ---- validation and attribution ------------------------------------------------------
def _validation_files(s, roles):
    """A figure set's simulations that the validation targets read: the
    F-V curves of its three roles, its clamps and series."""
    freqs = _union(
        ST["frequency"]["frequencies"], MU["frequencies"], [MU["t1_frequency"]]
    )
    files = [fv_file(s, f) for f in freqs] + [
        fv_file(roles["phosphate"], f) for f in MU["frequencies"]
    ]
    files.append(
        fv_file(roles["ca_precipitation"], ST["ca_precipitation"]["frequency"])
    )
    files += [isometric_file(s, f) for f in ST["isometric"]["frequencies"]]
    return files + [series_file(s, p) for p in ST["series"]["protocols"]]


VALIDATION_INPUTS = [
    p for s, roles in config["figure_sets"].items() for p in _validation_files(s, roles)
]
VALIDATION_COLUMNS = json.dumps(
    {
        s: {
            "base": s,
            "phosphate": r["phosphate"],
            "ca_precipitation": r["ca_precipitation"],
        }
        for s, r in config["figure_sets"].items()
    },
    sort_keys=True,
)

ATT = ST["attribution"]
ATT_VARIANTS = {
    "paper": "attr-paper",
    "reference": "attr-reference",
    "one_in": {f: f"attr-in-{f}" for f in ATT["factors"]},
    "one_out": {f: f"attr-out-{f}" for f in ATT["factors"]},
}
ATT_CONDITIONS = ["attr-paper", "attr-reference"] + [
    f"attr-{k}-{f}" for f in ATT["factors"] for k in ("in", "out")
]
ATTRIBUTION_INPUTS = (
    [fv_file(c, f) for c in ATT_CONDITIONS for f in ATT["frequencies"]]
    + [isometric_file(c, f) for c in ATT_CONDITIONS for f in ATT["clamp_frequencies"]]
    + [series_file(c, "twitch") for c in ATT_CONDITIONS]
)


def attribution_factors():
    info = {}
    for f in ATT["factors"]:
        try:
            o = overlay_info(f, base_dir=PARAMS_DIR)
        except ParameterError as exc:
            config_error(f"studies.attribution.factors: {exc}")
        info[f] = {"settings": o["resolved"], "description": o["description"]}
    return json.dumps(info, sort_keys=True)


# ---- what the rules pass on -------------------------------------------------------
ENV = "../envs/myofiber.yaml"
# provenance: the git state of the workflow's own directory, not of wherever
# the package happens to be installed
PROVENANCE_ARGS = cli_args(("--workdir-git", os.path.relpath(workflow.basedir)))
SERIES = protocol_registry.SERIES


# ---- protocol files and the two protocol studies -------------------------------------
def _protocol_files(cfg):
    """{stem: path} of the configured protocol files, each checked now: a
    bad file stops the DAG before any job runs."""
    from myofiber.protocols import schedule

    files = {}
    for f in cfg["protocols"]["files"]:
        path = Path(workflow.basedir) / f
        stem = Path(f).stem
        if stem in files:
            config_error(f"protocols.files: two files named {stem!r}")
        try:
            spec = schedule.load(path)
            for s in cfg["protocols"]["sets"]:
                schedule.compile_protocol(spec, resolved(s))
        except schedule.ProtocolError as exc:
            config_error(str(exc))
        files[stem] = f
    return files


PROTOCOL_FILES = _protocol_files(config)
PROTOCOL_OUTPUTS = [
    out("protocols", s, f"{stem}.png") for s in PR["sets"] for stem in PROTOCOL_FILES
]


def work_loop_vars(w):
    """The work-loop protocol's variables for a (frequency, phase): the
    workflow turns the study's fractions of a cycle into times."""
    period = 1000.0 / float(WL["cycle_hz"])
    start = (float(w.phase) % 1.0) * period
    pairs = {
        "frequency_hz": w.freq,
        "cycle_hz": WL["cycle_hz"],
        "period_ms": period,
        "amplitude_nm": WL["amplitude_nm"],
        "burst_start_ms": start,
        "burst_stop_ms": start + float(WL["duty"]) * period,
        "loops_ms": WL["cycles"] * period,
    }
    return cli_args(*(("--var", f"{k}={v}") for k, v in pairs.items()))
