"""myofiber: energetics of a single skeletal muscle fibre (Xu & Chen 2026).

The model is described in docs/model/ (equations, state diagram, algorithm,
parameters); docs/model.md says where each part lives in the code.
"""

__version__ = "0.3.0"


# ---- the Python API (myofiber.api), imported on first use -----------------------
# `import myofiber` stays light (no Numba, xarray or matplotlib) for the CLI
# and the workflow; `myofiber.twitch(...)` loads the API when first named.
_API = ("load_params", "excitation_trace", "twitch", "tetanus", "isometric", "force_velocity", "simulate")
_SUBMODULES = ("api", "figures", "io", "params", "observables", "ensemble", "protocols", "validation")
__all__ = ["__version__", *_API]


def __getattr__(name: str):
    import importlib

    if name in _API:
        return getattr(importlib.import_module(".api", __name__), name)
    if name in _SUBMODULES:
        return importlib.import_module(f".{name}", __name__)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")


def __dir__():
    return sorted(set(globals()) | set(_API) | set(_SUBMODULES))
