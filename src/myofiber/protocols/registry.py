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

__all__ = ["Entry", "REGISTRY", "entry", "kind_of", "names", "ANALYSES", "analysis", "SERIES", "VALIDATION_NEEDS"]


@dataclass(frozen=True)
class Entry:
    name: str          # the built-in file builtin/<name>.yaml, the file's protocol `kind`
    title: str         # the NetCDF title's words
    help: str          # one line of CLI help
    needs: tuple = ()  # variables the validation reads from a file of this kind (none: not read)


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
    Entry("work_loop", "work-loop ensemble", "sinusoidal length change with a phased burst per cycle"),
    Entry("length_step", "length-step ensemble", "quick length step on the isometric plateau (T1, T2)"),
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
