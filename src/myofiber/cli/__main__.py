"""`python -m myofiber.cli`: the `myofiber` command."""

import sys

from . import main

sys.exit(main())
