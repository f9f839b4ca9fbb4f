"""The old name of `myofiber.morris` (the Morris screening of the global
sensitivity study).  "Sensitivity" also named the one-parameter scans of
Figs. S3-S5; the module took the name of its method.  Every name still
resolves here, with a DeprecationWarning."""

import warnings

from . import morris as _morris


def __getattr__(name: str):
    warnings.warn("myofiber.sensitivity is myofiber.morris now", DeprecationWarning, stacklevel=2)
    return getattr(_morris, name)
