"""The table of figures: per figure set, each figure's builder, inputs,
options and place in the report (moved unchanged from the workflow's
common.smk; the figures package's registry is to take it over)."""

from __future__ import annotations

import json

from .conditions import sensitivity_name
from .names import PlanError, union

MAIN, SUPP, PROTO = "Main figures", "Supplementary", "Protocols"


class FigureTable:
    """FIGURES = {figure set: {figure: spec}} and what the rules read from it."""

    def __init__(self, config, files):
        self.files = F = files
        ST = config["studies"]
        MU, SENS, EXC = ST["motor_units"], ST["sensitivity"], config["excitation"]
        WL, LS = ST["work_loop"], ST["length_steps"]
        self.FORMATS = list(config["figures"]["formats"])
        self.FIG_STYLE = json.dumps(config["figures"]["style"], sort_keys=True)

        def figure_set(s, roles):
            """{figure: spec} of one figure set: the builder, its inputs, its options
            (roles, frequencies, sizes) and where it goes in the report."""
            P, C = roles["phosphate"], roles["ca_precipitation"]
            freqs = ST["frequency"]["frequencies"]
            mu = dict(sizes=MU["sizes"], frequencies=MU["frequencies"])
            t1 = dict(reference_frequency=MU["t1_frequency"], reference_fibres=MU["t1_fibres"])
            fs = ST["ca_precipitation"]["frequency"]
            figs = {
                "fig2": (MAIN, "a-c", [F.excitation(s, f) for f in EXC["frequencies"]],
                         {"window_ms": EXC["saturation_window_ms"]}),
                "fig3": (MAIN, "a-f", [F.fv(s, f) for f in freqs], {"condition": s, "frequencies": freqs}),
                "fig4": (MAIN, "a-f", [F.fv(s, f) for f in union(MU["frequencies"], [MU["t1_frequency"]])],
                         dict(mu, condition=s, **t1)),
                "fig5": (MAIN, "a-d", [F.fv(s, f) for f in freqs], {"condition": s, "frequencies": freqs}),
                "fig6": (MAIN, "a-f", [F.fv(P, f) for f in MU["frequencies"]] + [F.fv(s, MU["t1_frequency"])],
                         dict(mu, condition=P, reference_condition=s, **t1)),
                "figS1": (SUPP, "a-b", [F.series(s, "twitch"), F.series(s, "tetanus")], {}),
                "figS2": (SUPP, "a-d", [F.fv(s, f) for f in ST["frequency"]["error_bar_frequencies"]],
                          {"condition": s, "frequencies": ST["frequency"]["error_bar_frequencies"]}),
                "figS6": (SUPP, "a-d", [F.fv(P, fs), F.fv(C, fs), F.excitation(P, fs), F.excitation(C, fs)],
                          {"frequency": fs, "parameter": "c_avail"}),
            }
            if s in WL["sets"]:
                figs["work_loop"] = (
                    PROTO, "a-d", [F.work_loop(s, f, p) for f in WL["frequencies"] for p in WL["phases"]],
                    {"condition": s, "loop_frequencies": WL["loop_frequencies"], "loop_phase": WL["loop_phase"]})
            if s in LS["sets"]:
                figs["length_steps"] = (PROTO, "a-b", [F.length_step(s, x) for x in LS["steps_nm"]], {"condition": s})
            if s in SENS["sets"]:
                for par, fig in SENS["parameters"].items():
                    conds = [s] + [sensitivity_name(s, par, x) for x in SENS["scales"] if float(x) != 1.0]
                    figs[fig] = (SUPP, "a-d", [F.fv(c, f) for c in conds for f in SENS["frequencies"]],
                                 {"parameter": par, "frequencies": SENS["frequencies"]})
            return {
                fig: {"builder": "sensitivity" if fig in SENS["parameters"].values() else fig, "category": cat,
                      "panels": panels, "inputs": inputs, "options": options}
                for fig, (cat, panels, inputs, options) in figs.items()
            }

        self.FIGURES = {s: figure_set(s, roles) for s, roles in config["figure_sets"].items()}
        self.FIGURE_NAMES = sorted({fig for figs in self.FIGURES.values() for fig in figs})
        specs = [(fig, spec) for figs in self.FIGURES.values() for fig, spec in figs.items()]
        self.FIGURE_CATEGORY = {fig: spec["category"] for fig, spec in specs}
        self.FIGURE_PANELS = {fig: spec["panels"] for fig, spec in specs}
        self.FIGURE_BUILDER = {fig: spec["builder"] for fig, spec in specs}
        self.FIGURE_LABEL = {fig: fig.replace("fig", "Fig. ") for fig in self.FIGURE_NAMES}
        audit = ST["audit"]
        self.AUDIT_INPUTS = [F.fv(s, f) for s in audit["sets"] for f in audit["frequencies"]] + [
            F.series(s, "twitch") for s in audit["sets"]]
        self.AUDIT_OPTIONS = json.dumps({"conditions": audit["sets"], "frequencies": audit["frequencies"]},
                                        sort_keys=True)

    def figure_spec(self, figset, fig):
        try:
            return self.FIGURES[figset][fig]
        except KeyError:
            raise PlanError(f"figure set {figset!r} has no figure {fig!r}") from None

    def figure_options(self, figset, fig):
        spec = self.figure_spec(figset, fig)
        opts = dict(spec["options"])
        if spec["builder"] != fig:
            opts["figure"] = fig
        return json.dumps(opts, sort_keys=True)

    def figure_outputs(self):
        return [self.files.out("figures", s, f"{fig}.{ext}")
                for s, figs in self.FIGURES.items() for fig in figs for ext in self.FORMATS]
