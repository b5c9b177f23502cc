#!/usr/bin/env python
"""Stability stress test: ``drumsweep bench --only stability --out -``.

    python scripts/bench_stability.py [--quick] [--out FILE.md] [--figures DIR]

Without --out the markdown goes to stdout.  See ``drumsweep/bench/stability.py`` for the grid.
"""
import sys

from drumsweep.cli import main

if __name__ == "__main__":
    main(["bench", "--only", "stability", "--out", "-", *sys.argv[1:]], prog_name="drumsweep")
