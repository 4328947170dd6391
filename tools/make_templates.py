"""Block templates of the rectangular ice blocks (multisphere clumps) for the decks.

Entry point only: the code and its options are in analysis/setup/templates.py, the geometry in
analysis/setup/geometry.py (the package `iceshear`). Run it with the project environment's interpreter:

    .venv/bin/python tools/make_templates.py --help
"""
import sys

from analysis.setup.templates import main

if __name__ == "__main__":
    sys.exit(main())
