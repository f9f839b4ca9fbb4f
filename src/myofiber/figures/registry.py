"""The one table of figures: what each figure is called, where it goes in
the report, which builder and plotter make it and which simulation files
of a figure set it is built from, and its caption.  The CLI's `aggregate`
and `figure`, the workflow's figure rules and the report captions all
read it.

This module imports neither matplotlib nor xarray (the workflow reads it
while it builds the DAG): builders and plotters are named as
"module:function" of this package and imported when first called."""

from __future__ import annotations

import importlib
import re
import warnings
from dataclasses import dataclass, field
from typing import Callable

MAIN, SUPP, PROTO, VALID = "Main figures", "Supplementary", "Protocols", "Validation"
# where a figure's caption lives, relative to the workflow's Snakefile
CAPTION_DIR = "workflow/report"
# the caption file of the figures whose record holds the caption's text: it
# prints the plot rule's `params.caption`
TEXT_CAPTION = "figure.rst"
_CAPTION_FILE = re.compile(r"[A-Za-z0-9_.-]+\.rst")


def is_caption_file(caption: str) -> bool:
    """Whether a record's caption names a file of CAPTION_DIR (else it is
    the caption's reST text)."""
    return bool(_CAPTION_FILE.fullmatch(caption))


@dataclass(frozen=True)
class Input:
    """One simulation file a figure reads, named by what it is, not where it
    lies: the workflow maps `kind` to its file-name function and calls it
    with (condition, *args).  kinds: "excitation" (frequency), "fv"
    (frequency), "series" (protocol), "study" (a protocol study's config
    key, then its grid values in the grid's order: docs/protocols.md)."""
    kind: str
    condition: str
    args: tuple


@dataclass(frozen=True)
class Need:
    """What one figure of one figure set is built from: its inputs and the
    builder's options (JSON-able)."""
    inputs: tuple
    options: dict
    panels: str | None = None  # where the panels follow the config (default: the figure's)


@dataclass(frozen=True)
class Figure:
    """One registered figure.  `needs(config, set, roles)` -> {figure name:
    Need} gives the figures it makes for one figure set of the workflow's
    config (none: the set does not have it; several: a family drawn under
    configured names, as the parameter scans).  `scope`: "set" (per figure
    set), "sets" (all sets at once: the audit), "run" (per protocol run)."""
    name: str
    label: str
    category: str
    panels: str
    caption: str                  # reST text, or a file name in workflow/report/ (Jinja on the config)
    builder: str                  # "module:function" of this package
    plotter: str
    needs: Callable | None = field(default=None, repr=False, compare=False)
    scope: str = "set"

    @property
    def caption_file(self) -> str:
        """The caption file the report renders for this figure (in CAPTION_DIR)."""
        return self.caption if is_caption_file(self.caption) else TEXT_CAPTION

    @property
    def report_params(self) -> dict:
        """The plot rule's params that its caption file reads: the text of a
        text caption (a param, so editing it reruns the plot; a file caption
        is read by the report only)."""
        return {} if is_caption_file(self.caption) else {"caption": self.caption}

    def _load(self, ref: str):
        module, fn = ref.split(":")
        return getattr(importlib.import_module(f"{__package__}.{module}"), fn)

    @property
    def build(self) -> Callable:
        """The data builder: (paths, **options) -> xarray.Dataset."""
        return self._load(self.builder)

    @property
    def draw(self) -> Callable:
        """The plotter: (dataset, outs=None, style=None) -> written paths, or
        the matplotlib Figure when `outs` is None."""
        return self._load(self.plotter)

    def __iter__(self):
        """`builder, plotter = FIGURES[name]`, as when the table held pairs."""
        warnings.warn("FIGURES[name] is a Figure record now: use its .build and .draw",
                      DeprecationWarning, stacklevel=2)
        return iter((self.build, self.draw))

    def __getitem__(self, i):
        return tuple(self)[i]


@dataclass(frozen=True)
class Job:
    """One figure of one figure set as the workflow builds it: the output
    name, the registered figure that makes it, its inputs and options."""
    name: str
    figure: Figure
    inputs: tuple
    options: dict
    panels: str

    @property
    def label(self) -> str:
        return label_of(self.name)

    @property
    def category(self) -> str:
        return self.figure.category

    @property
    def caption(self) -> str:
        return self.figure.caption

    @property
    def builder_options(self) -> dict:
        """The options as `myofiber aggregate <figure.name> --options` takes
        them: a family member drawn under its own name says which."""
        opts = dict(self.options)
        if self.figure.name != self.name:
            opts["figure"] = self.name
        return opts


def label_of(name: str) -> str:
    return name.replace("fig", "Fig. ")


# ---- what each figure of a figure set is built from -------------------------------------
def _union(*lists):
    return sorted({float(x) for lst in lists for x in lst})


def _freqs(cfg):
    return cfg["studies"]["frequency"]["frequencies"]


def _panels(n: int) -> str:
    return f"a-{'abcdefghijklmnopqrstuvwxyz'[n - 1]}"


def _fv(cond, freqs):
    return tuple(Input("fv", cond, (f,)) for f in freqs)


def _fig2(cfg, s, roles):
    exc = cfg["excitation"]
    return {"fig2": Need(tuple(Input("excitation", s, (f,)) for f in exc["frequencies"]),
                         {"window_ms": exc["saturation_window_ms"]})}


def _fig3(cfg, s, roles):
    return {"fig3": Need(_fv(s, _freqs(cfg)), {"condition": s, "frequencies": _freqs(cfg)})}


def _fig5(cfg, s, roles):
    return {"fig5": Need(_fv(s, _freqs(cfg)), {"condition": s, "frequencies": _freqs(cfg)})}


def _mu(cfg):
    mu = cfg["studies"]["motor_units"]
    return mu, dict(sizes=mu["sizes"], frequencies=mu["frequencies"],
                    reference_frequency=mu["t1_frequency"], reference_fibres=mu["t1_fibres"])


def _fig4(cfg, s, roles):
    mu, opts = _mu(cfg)
    return {"fig4": Need(_fv(s, _union(mu["frequencies"], [mu["t1_frequency"]])), dict(opts, condition=s),
                         _panels(3 * len(mu["frequencies"])))}


def _fig6(cfg, s, roles):
    mu, opts = _mu(cfg)
    P = roles["phosphate"]
    return {"fig6": Need(_fv(P, mu["frequencies"]) + _fv(s, [mu["t1_frequency"]]),
                         dict(opts, condition=P, reference_condition=s), _panels(3 * len(mu["frequencies"])))}


def _figS1(cfg, s, roles):
    return {"figS1": Need((Input("series", s, ("twitch",)), Input("series", s, ("tetanus",))), {})}


def _figS2(cfg, s, roles):
    fs = cfg["studies"]["frequency"]["error_bar_frequencies"]
    return {"figS2": Need(_fv(s, fs), {"condition": s, "frequencies": fs})}


def _figS6(cfg, s, roles):
    P, C = roles["phosphate"], roles["ca_precipitation"]
    f = cfg["studies"]["ca_precipitation"]["frequency"]
    return {"figS6": Need((Input("fv", P, (f,)), Input("fv", C, (f,)), Input("excitation", P, (f,)),
                           Input("excitation", C, (f,))), {"frequency": f, "parameter": "c_avail"})}


def fmt_num(x) -> str:
    """A number as it appears in names: no exponent, no trailing zeros."""
    text = f"{float(x):.6f}".rstrip("0").rstrip(".")
    return text or "0"


def scan_condition(s: str, parameter: str, scale) -> str:
    """The generated condition of figure set `s` with `parameter` scaled."""
    return f"{s}-{parameter}_x{fmt_num(scale)}"


def _scans(cfg, s, roles):
    sens = cfg["studies"]["sensitivity"]
    if s not in sens["sets"]:
        return {}
    out = {}
    for par, fig in sens["parameters"].items():
        conds = [s] + [scan_condition(s, par, x) for x in sens["scales"] if float(x) != 1.0]
        out[fig] = Need(tuple(i for c in conds for i in _fv(c, sens["frequencies"])),
                        {"parameter": par, "frequencies": sens["frequencies"]}, _panels(3 * len(sens["frequencies"])))
    return out


def _work_loop(cfg, s, roles):
    wl = cfg["studies"].get("work_loop")
    if wl is None or s not in wl["sets"]:
        return {}
    inputs = tuple(Input("study", s, ("work_loop", f, p)) for f in wl["frequencies"] for p in wl["phases"])
    return {"work_loop": Need(inputs, {"condition": s, "loop_frequencies": wl["loop_frequencies"],
                                       "loop_phase": wl["loop_phase"]})}


def _length_steps(cfg, s, roles):
    ls = cfg["studies"].get("length_steps")
    if ls is None or s not in ls["sets"]:
        return {}
    inputs = tuple(Input("study", s, ("length_steps", x)) for x in ls["steps_nm"])
    return {"length_steps": Need(inputs, {"condition": s})}


def _audit(cfg, s=None, roles=None):
    au = cfg["studies"]["audit"]
    inputs = tuple(i for c in au["sets"] for i in _fv(c, au["frequencies"]))
    inputs += tuple(Input("series", c, ("twitch",)) for c in au["sets"])
    return {"audit": Need(inputs, {"conditions": au["sets"], "frequencies": au["frequencies"]})}


def _fig(name, category, panels, module, needs, plotter=None, caption=None, builder=None, scope="set"):
    """A record; the caption defaults to the file `<name>.rst`."""
    return Figure(name=name, label=label_of(name), category=category, panels=panels,
                  caption=caption or f"{name}.rst", builder=f"{module}:{builder or name + '_data'}",
                  plotter=f"{module}:{plotter or name}", needs=needs, scope=scope)


_SCAN = dict(plotter="sensitivity_plot", caption="sensitivity.rst")
FIGURES: dict[str, Figure] = {f.name: f for f in (
    _fig("fig2", MAIN, "a-d", "excitation", _fig2),
    _fig("fig3", MAIN, "a-f", "force_velocity", _fig3),
    _fig("fig4", MAIN, "a-f", "motor_units", _fig4, plotter="motor_unit_plot"),
    _fig("fig5", MAIN, "a-c", "force_velocity", _fig5),
    _fig("fig6", MAIN, "a-f", "motor_units", _fig6, plotter="motor_unit_plot"),
    _fig("figS1", SUPP, "a-b", "series", _figS1),
    _fig("figS2", SUPP, "a-b", "force_velocity", _figS2),
    # the scans: figS3-S5 by their own builders, any configured name by `sensitivity`
    _fig("figS3", SUPP, "a-f", "parameter_scans", None, **_SCAN),
    _fig("figS4", SUPP, "a-f", "parameter_scans", None, **_SCAN),
    _fig("figS5", SUPP, "a-f", "parameter_scans", None, **_SCAN),
    _fig("sensitivity", SUPP, "a-f", "parameter_scans", _scans, builder="scan_data", **_SCAN),
    _fig("figS6", SUPP, "a-d", "force_velocity", _figS6),
    _fig("work_loop", PROTO, "a-d", "work_loop", _work_loop, plotter="work_loop_plot", caption=(
        "Work loops (Josephson's method): a sinusoidal length change of the loaded end with a burst of "
        "stimulation in every cycle (studies.work_loop). (a) mean force–length loops of the last cycle at three "
        "stimulation frequencies; (b) net work per cycle, (c) efficiency (net work / ATP × p0) and (d) ATP per "
        "cycle against the stimulation frequency, one curve per burst phase (mean ± sem). See docs/work-loop.md.")),
    _fig("length_steps", PROTO, "a-b", "length_steps", _length_steps, plotter="length_steps_plot", caption=(
        "Quick length steps on the isometric plateau (studies.length_steps), after Ford, Huxley & Simmons "
        "(1977): (a) mean force / T0 around each step; (b) T1 (the force at the step) and T2 (after the quick "
        "recovery) relative to the isometric force T0, against the step (mean ± sem). See docs/validation.md.")),
    _fig("audit", VALID, "a-d", "set_audit", _audit, plotter="audit", scope="sets"),
    _fig("protocol", PROTO, "traces", "protocols", None, builder="protocol_data", plotter="protocol_plot",
         scope="run"),
)}


def get(name: str) -> Figure:
    """The registered figure `name`; ValueError listing the known ones."""
    try:
        return FIGURES[name]
    except KeyError:
        raise ValueError(f"unknown figure {name!r}; known: {', '.join(sorted(FIGURES))}") from None


# ---- the workflow's table ------------------------------------------------------------
def check_config(cfg: dict) -> None:
    """The figure studies name figure sets that exist; ValueError naming
    the key otherwise."""
    st = cfg["studies"]
    for key in ("work_loop", "length_steps"):  # the studies whose figures this registry draws; either may be absent
        for s in st.get(key, {}).get("sets", []):
            if s not in cfg["figure_sets"]:
                raise ValueError(f"studies.{key}.sets names {s!r}, which is not a figure set")
    wl = st.get("work_loop")
    if wl is not None and wl["loop_phase"] not in wl["phases"]:
        raise ValueError(f"studies.work_loop.loop_phase {wl['loop_phase']} is not one of its phases {wl['phases']}")
    for s in cfg["protocols"]["sets"]:
        if s not in cfg["figure_sets"]:
            raise ValueError(f"protocols.sets names {s!r}, which is not a figure set")


def figure_table(cfg: dict) -> dict[str, dict[str, Job]]:
    """{figure set: {figure name: Job}} of the workflow's config: every
    figure of every figure set, in registry order.  ValueError on a config
    the figures cannot follow (check_config)."""
    check_config(cfg)
    table = {}
    for s, roles in cfg["figure_sets"].items():
        jobs = {}
        for f in FIGURES.values():
            if f.scope == "set" and f.needs is not None:
                for name, need in f.needs(cfg, s, roles).items():
                    if name in jobs:  # e.g. a scan configured under the name of another figure
                        raise ValueError(f"figure set {s}: figure {name!r} is made by both "
                                         f"{jobs[name].figure.name} and {f.name}")
                    jobs[name] = Job(name, f, need.inputs, need.options, need.panels or f.panels)
        table[s] = jobs
    return table


def audit_job(cfg: dict) -> Job:
    """The audit figure of the workflow's config: all its sets at once."""
    need = _audit(cfg)["audit"]
    return Job("audit", FIGURES["audit"], need.inputs, need.options, FIGURES["audit"].panels)


def figures_by_name(table: dict[str, dict[str, Job]]) -> dict[str, Job]:
    """One Job per figure name of a table (the report entry of a name is
    the same in every set)."""
    return {name: job for jobs in table.values() for name, job in jobs.items()}
