"""`python -m myofiber.cli`: the `myofiber` command."""

from . import run

run()
