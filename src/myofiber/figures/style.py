"""The figure style (`--style`, the workflow's figures.style): defaults,
the check against schemas/style.schema.yaml, and the colours."""

from __future__ import annotations

from importlib import resources

import matplotlib

matplotlib.use("Agg")  # files, not windows: the CLI and the workflow run headless
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

DEFAULT_STYLE = {"dpi": 150, "width_in": 10.0, "height_in": 7.5, "font_size": 9, "cmap": "viridis",
                 "palette": "tab10"}


def check_style(style) -> dict:
    """`style` against schemas/style.schema.yaml, and its colormap names
    against matplotlib's; ValueError naming the key."""
    import jsonschema

    from ..yamlio import loads_strict

    schema = loads_strict(resources.files("myofiber").joinpath("schemas", "style.schema.yaml").read_text())
    try:
        jsonschema.validate(style, schema)
    except jsonschema.ValidationError as exc:
        where = "/".join(str(p) for p in exc.absolute_path)
        raise ValueError(f"--style{' ' + where if where else ''}: {exc.message}") from None
    for key in ("cmap", "palette"):
        if key in style and style[key] not in matplotlib.colormaps:
            raise ValueError(f"--style {key}: unknown colormap {style[key]!r}")
    return style


def resolve(style: dict | None) -> dict:
    """The defaults updated by `style`."""
    s = dict(DEFAULT_STYLE)
    s.update(style or {})
    return s


def colors(n: int, cmap: str):
    """n colours of an ordered quantity (a sequential colormap)."""
    cm = plt.get_cmap(cmap)
    return [cm(x) for x in np.linspace(0.0, 0.9, max(n, 1))]


def palette(n: int, s: dict):
    """n distinct colours of a categorical quantity (frequencies, conditions):
    a qualitative palette, cycled only beyond its size."""
    cm = plt.get_cmap(s["palette"])
    cols = list(getattr(cm, "colors", []))
    if not cols or len(cols) > 20:  # not a qualitative (listed) palette: sample it
        return colors(n, s["palette"])
    return [cols[i % len(cols)] for i in range(max(n, 1))]
