#!/usr/bin/env python
"""Stability stress test (issue 5, part 2): ``python -m drumsweep.bench --only stability``.

    python scripts/bench_stability.py [--quick] [--out FILE.md] [--figures DIR]

Without --out the markdown goes to stdout.  See ``drumsweep/bench.py`` for the grid.
"""
import sys

from drumsweep.bench import main

if __name__ == "__main__":
    sys.exit(main(["--only", "stability", *sys.argv[1:]]))
