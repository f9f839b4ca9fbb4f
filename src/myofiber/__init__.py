"""myofiber: energetics of a single skeletal muscle fibre (Xu & Chen 2026).

The binding model specification is MODEL.md (see docs/model.md for where each
section lives in the code).
"""

__version__ = "0.1.0"
