#!/usr/bin/env python
"""Run time against error: ``drumsweep bench --only work-precision --out -``.

    python scripts/bench_work_precision.py [--quick] [--out FILE.md] [--figures DIR]

Without --out the markdown goes to stdout.  See ``drumsweep/bench/work_precision.py`` for the measures.
"""
import sys

from drumsweep.cli import main

if __name__ == "__main__":
    main(["bench", "--only", "work-precision", "--out", "-", *sys.argv[1:]], prog_name="drumsweep")
