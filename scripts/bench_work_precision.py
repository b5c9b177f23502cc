#!/usr/bin/env python
"""Run time against error (issue 5, part 1): ``python -m drumsweep.bench --only work-precision``.

    python scripts/bench_work_precision.py [--quick] [--out FILE.md] [--figures DIR]

Without --out the markdown goes to stdout.  See ``drumsweep/bench.py`` for the measures.
"""
import sys

from drumsweep.bench import main

if __name__ == "__main__":
    sys.exit(main(["--only", "work-precision", *sys.argv[1:]]))
