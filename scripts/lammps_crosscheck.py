"""drumsweep against LAMMPS: ``python scripts/lammps_crosscheck.py [--laws ...] [--write-docs]``.

The checks live in ``drumsweep.bench.lammps`` (tests/test_lammps_crosscheck.py runs them when
``lmp`` is on PATH); ``--write-docs`` rewrites docs/lammps-crosscheck.md.
"""
import sys

from drumsweep.bench.lammps import main

if __name__ == "__main__":
    sys.exit(main())
