"""Figures: one data builder (simulation files or Datasets in, one Dataset
with exactly the numbers drawn out; xarray only) and one plotter (that
Dataset in, figure files or a matplotlib Figure out) per figure, in one
module per family, and `FIGURES`, the registry of them all
(figures.registry).

    >>> from myofiber import figures
    >>> ds = figures.fig2_data(runs, window_ms=100)
    >>> figures.fig2(ds, ["fig2.png"])
    >>> figures.FIGURES["fig3"].build(paths, condition="paper")

Importing the package is light (no matplotlib, no xarray): a name is
imported from its family module when first used."""

from __future__ import annotations

import importlib

from .registry import FIGURES, Figure, Input, Job, Need, audit_job, figure_table, get

# public name -> family module (the names of the former single module stay)
_NAMES = {
    "excitation": ("fig2_data", "fig2", "saturated_r_active"),
    "force_velocity": ("fig3_data", "fig3", "fig5_data", "fig5", "figS2_data", "figS2", "figS6_data", "figS6"),
    "motor_units": ("motor_unit_data", "fig4_data", "fig6_data", "motor_unit_plot"),
    "series": ("figS1_data", "figS1"),
    "parameter_scans": ("recipe_scale", "sensitivity_data", "sensitivity_plot", "figS3_data", "figS4_data",
                        "figS5_data", "PARAMETER_LABELS"),
    "set_audit": ("audit_data", "audit"),
    "protocols": ("protocol_data", "protocol_plot"),
    "work_loop": ("work_loop_data", "work_loop_plot", "burst_phase"),
    "length_steps": ("length_steps_data", "length_steps_plot"),
    "style": ("DEFAULT_STYLE", "check_style"),
    "data": ("UNSTEADY_FRACTION", "UNSTEADY_SEMS"),
}
_WHERE = {name: module for module, names in _NAMES.items() for name in names}
# modules the package holds, importable as attributes (figures.axes, ...)
_MODULES = ("attribution", "axes", "data", "excitation", "force_velocity", "length_steps", "morris",
            "motor_units", "parameter_scans", "protocols", "registry", "save", "series", "set_audit", "style", "work_loop")

__all__ = ["FIGURES", "Figure", "Input", "Job", "Need", "audit_job", "figure_table", "get", *_WHERE]


def __getattr__(name: str):
    if name in _WHERE:
        return getattr(importlib.import_module(f".{_WHERE[name]}", __name__), name)
    if name in _MODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_WHERE) | set(_MODULES))
