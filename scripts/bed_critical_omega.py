"""Whole-bed critical speed against the filling degree, and its power law in (1 - fill).

    python scripts/bed_critical_omega.py [OUTDIR]

Runs configs/beds/critical_omega_fill.yaml (critical_omega with a fill axis: D/d = 20, rotating
spheres, mu = 0.5, mu_w = 0.9; centrifugal = the whole bed centrifuging) into OUTDIR
(default /tmp/drumsweep_bed_critical_omega; a rerun resumes), prints Omega_c per fill and the
exponent n of the least-squares fit Omega_c ~ (1 - fill)^n, to compare with the -1/4 of
Juarez, Chen & Lueptow (2011).  docs/beds.md quotes its output.
"""
from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pandas as pd

from drumsweep.config import load_config
from drumsweep.sweep import execute

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "beds" / "critical_omega_fill.yaml"


def fitted_exponent(fill: np.ndarray, omega_c: np.ndarray) -> float:
    """n of the least-squares line log Omega_c = a + n log(1 - fill)."""
    return float(np.polyfit(np.log(1.0 - fill), np.log(omega_c), 1)[0])


def main() -> None:
    outdir = Path(sys.argv[1]) if len(sys.argv) > 1 else Path("/tmp/drumsweep_bed_critical_omega")
    execute(load_config(CONFIG), outdir, jobs=1, progress=False)
    summary = pd.read_csv(outdir / "summary.csv")
    columns = ["wall_friction", "fill", "count", "omega_c", "omega_low", "froude_c", "runs"]
    print(summary[columns].to_string(index=False))
    found = summary[np.isfinite(summary["omega_c"])]
    if len(found) >= 2:
        n = fitted_exponent(found["fill"].to_numpy(float), found["omega_c"].to_numpy(float))
        print(f"fitted exponent of Omega_c ~ (1 - fill)^n: n = {n:.3f} (Juarez, Chen & Lueptow 2011: -0.25)")


if __name__ == "__main__":
    main()
