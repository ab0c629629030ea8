"""`python -m d3po.sweep SPEC.toml`: see `d3po.sweep.cli`."""

import sys

from .cli import main

sys.exit(main())
