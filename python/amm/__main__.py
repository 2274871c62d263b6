"""`python -m amm` runs the command line (same as the `amm` script)."""

import sys

from .cli import main

sys.exit(main())
