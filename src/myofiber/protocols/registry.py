"""The one list of protocols.  CLI help, NetCDF titles, the variables the
validation reads, and the workflow schema's enums all derive from it (a
test checks the schema against it).

A built-in protocol is a YAML file in `builtin/` plus its entry here.  A new
protocol that uses existing modes needs neither: `myofiber simulate
FILE.yaml` runs any file.  A new kind of analysis (observables computed
from the recorded traces) is one module with an `analyse(ds, compiled, ps,
options)` function, registered in ANALYSES."""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Entry", "Study", "REGISTRY", "studies", "entry", "kind_of", "names", "ANALYSES", "analysis", "SERIES",
           "VALIDATION_NEEDS"]


@dataclass(frozen=True)
class Study:
    """How the workflow sweeps a built-in protocol over a grid (a "protocol
    study", docs/protocols.md): the config's `studies.<key>` (`key` by
    default, any other key with `protocol: <name>`) gives `sets`,
    `replicates`, the grid and the study's own keys; each (set, grid point)
    is one job writing `<key>/<set>/<point>.nc`."""
    key: str          # the default config key and folder
    point: str        # a job's file name, a {field} per grid axis: "step{step}nm"
    grid: dict        # field -> the study's key listing its values (loop order: the first outermost)
    # {protocol variable: a field or a study key}, or "module:function" of this package:
    # (the study's config, {field: value as the file name writes it}) -> {variable: value}
    variables: object
    schema: dict      # JSON schema (properties, required) of the keys beside sets and replicates


@dataclass(frozen=True)
class Entry:
    name: str          # the built-in file builtin/<name>.yaml, the file's protocol `kind`
    title: str         # the NetCDF title's words
    help: str          # one line of CLI help
    needs: tuple = ()  # variables the validation reads from a file of this kind (none: not read)
    study: Study | None = None  # the workflow's sweep of it, if any


ISOTONIC_NEEDS = ("load", "velocity", "VB", "TB", "efficiency", "P_out", "P_in", "R_f", "slipped")
SERIES_NEEDS = ("time", "force")

REGISTRY = (
    Entry("isotonic", "isotonic (force-velocity) ensemble", "force-velocity run: activation, then a load ramp",
          ISOTONIC_NEEDS),
    Entry("isometric", "isometric length-clamp ensemble", "activation, then a length clamp",
          ("isometric_force",)),
    Entry("twitch", "twitch ensemble", "single twitch from rest (Fig. S1a)", SERIES_NEEDS),
    Entry("twitch_control", "twitch ensemble, no-stimulus control",
          "the twitch's paired control: same seeds, no spike", SERIES_NEEDS),
    Entry("tetanus", "tetanus ensemble", "tetanus from rest (Fig. S1b)", SERIES_NEEDS),
    Entry("work_loop", "work-loop ensemble", "sinusoidal length change with a phased burst per cycle",
          study=Study("work_loop", "f{freq}Hz_p{phase}", {"freq": "frequencies", "phase": "phases"},
                      "work_loop:study_variables", {
              "description": "work loops (built-in protocol work_loop): a sinusoidal length change with a burst "
                             "per cycle",
              "required": ["cycle_hz", "amplitude_nm", "duty", "phases", "frequencies", "cycles",
                           "loop_frequencies", "loop_phase"],
              "properties": {
                  "cycle_hz": {"$ref": "#/$defs/positive_number", "description": "cycle frequency, Hz (mouse "
                               "soleus gives its maximum power at 5 Hz, J Exp Biol 198:491, 1995)"},
                  "amplitude_nm": {"type": "number", "minimum": 0,
                                   "description": "sine amplitude of the loaded end per half-sarcomere, nm"},
                  "duty": {"type": "number", "exclusiveMinimum": 0, "exclusiveMaximum": 1,
                           "description": "burst length, fraction of a cycle"},
                  "phases": {"type": "array", "minItems": 1, "uniqueItems": True,
                             "items": {"type": "number", "exclusiveMinimum": -0.5, "maximum": 0.5},
                             "description": "burst onsets from the start of shortening, fractions of a cycle "
                                            "(negative: during the stretch)"},
                  "frequencies": {"$ref": "#/$defs/frequencies"},
                  "cycles": {"type": "integer", "minimum": 2, "description": "cycles run after the "
                             "pre-stimulation clamp (the built-in protocol's analysis leaves the first out)"},
                  "loop_frequencies": {"$ref": "#/$defs/frequencies",
                                       "description": "stimulation frequencies whose loops the figure draws"},
                  "loop_phase": {"type": "number",
                                 "description": "the burst phase whose loops the figure draws (one of phases)"}}})),
    Entry("length_step", "length-step ensemble", "quick length step on the isometric plateau (T1, T2)",
          study=Study("length_steps", "step{step}nm", {"step": "steps_nm"},
                      {"frequency_hz": "frequency", "step_nm": "step"}, {
              "description": "quick length steps on the isometric plateau (built-in protocol length_step): "
                             "T1 and T2 curves",
              "required": ["frequency", "steps_nm"],
              "properties": {
                  "frequency": {"$ref": "#/$defs/positive_number",
                                "description": "stimulation frequency of the plateau, Hz"},
                  "steps_nm": {"type": "array", "minItems": 1, "uniqueItems": True,
                               "items": {"type": "number", "not": {"const": 0}},
                               "description": "steps of the loaded end per half-sarcomere, nm (negative: "
                                              "releases)"}}})),
)
# the twitch-like protocols the `series` shortcut and the workflow's series rule run
SERIES = ("twitch", "twitch_control", "tetanus")


def names() -> tuple:
    return tuple(e.name for e in REGISTRY)


def kind_of(protocol: dict) -> str:
    """The kind of a file from its `protocol` attribute.  Files written
    before `twitch_control` was its own kind on disk say `twitch` with
    `stimulated: false`; they read as the control they are."""
    kind = protocol.get("kind", "") if isinstance(protocol, dict) else ""
    if kind == "twitch" and protocol.get("stimulated", True) is False:
        return "twitch_control"
    return kind


def entry(name: str) -> Entry | None:
    for e in REGISTRY:
        if e.name == name:
            return e
    return None


def studies() -> dict:
    """{default config key: Entry} of the protocols the workflow sweeps."""
    return {e.study.key: e for e in REGISTRY if e.study is not None}


VALIDATION_NEEDS = {e.name: e.needs for e in REGISTRY if e.needs}

# analysis kind -> module (in this package) with analyse(ds, compiled, ps, options)
ANALYSES = {"work_loop": "work_loop", "length_step": "length_step"}


def analysis(kind: str):
    """The analyse() function of an analysis kind."""
    import importlib

    try:
        mod = ANALYSES[kind]
    except KeyError:
        raise KeyError(kind) from None
    return importlib.import_module(f"{__package__}.{mod}").analyse
