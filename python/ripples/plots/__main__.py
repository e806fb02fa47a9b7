"""python3 -m ripples.plots NAME DIR [...] [-o OUT]: see ripples.plots.cli."""
import sys

from .cli import main

sys.exit(main())
