#!/usr/bin/env python
"""N_c by drive protocol: the table of docs/thresholds.md, "The threshold and the drive".

    python scripts/protocol_thresholds.py                  # runs (or resumes) the sweep into out/protocols_nc
    python scripts/protocol_thresholds.py --out DIR        # another folder

Runs ``configs/protocols/critical_n_mu0.25.yaml`` (``drumsweep run``, resumable: finished runs
are read back) and prints, per wall friction and protocol: N_c with its 95 % interval, the
ramp rate (quasi_static: the rate it reached, and N_c at each rate it ran), N_c read with the
co-rotation criterion from the same runs, the undecided runs, and beside them eq. n_c of the
paper (mu = 0) and the paper's Fig. 6b values of its mu = 0.25 series; then the wall time.
"""
from __future__ import annotations

import argparse
import math
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "configs" / "protocols" / "critical_n_mu0.25.yaml"
#: The paper's Fig. 6b, mu = 0.25 series, at these wall frictions (its N_c with the one-particle
#: bar: the values docs/paper-comparison.md digitises, as ranges).
PAPER = {0.3: "24–25", 0.5: "11–12"}


def cell(value) -> str:
    return "NA" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{int(value)}"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=ROOT / "out" / "protocols_nc")
    parser.add_argument("-j", "--jobs", type=int, default=2)
    args = parser.parse_args(argv)
    from drumsweep import analytic
    from drumsweep.config import load_config
    from drumsweep.sweep import execute

    began = time.perf_counter()
    result = execute(load_config(CONFIG), args.out, jobs=args.jobs, progress=False)
    summary = pd.read_csv(args.out / "summary.csv")
    print(f"`python scripts/protocol_thresholds.py` ({result.runs_total} runs, {result.runs_done} computed now, "
          f"{time.perf_counter() - began:.0f} s): D/d = 10, Omega = 50 rad/s, mu = 0.25, 8 seeds, the ring criterion, "
          "15 s after each ramp.\n")
    print("| μ_w | protocol | ramp rate [rad/s²] | N_c [95 % interval] | N_c at each rate | co-rotation N_c [interval] "
          "| undecided | eq. n_c (μ = 0) | paper |")
    print("|---|---|---|---|---|---|---|---|---|")
    for _, row in summary.sort_values(["wall_friction"], kind="stable").iterrows():
        rate = "–" if math.isnan(row["ramp_rate"]) else f"{row['ramp_rate']:g}"
        rates = row.get("rates")
        rates = "–" if not isinstance(rates, str) or not rates else rates.replace(";", "; ")
        mu_w = float(row["wall_friction"])
        ring = f"{cell(row['n_c'])} [{cell(row['n_c_low'])}, {cell(row['n_c_high'])}]"
        co = (f"{cell(row['n_c_co_rotating'])} [{cell(row['n_c_co_rotating_low'])}, "
              f"{cell(row['n_c_co_rotating_high'])}]")
        print(f"| {mu_w:g} | {row['protocol']} | {rate} | {ring} | {rates} | {co} | {int(row['undecided'])} | "
              f"{analytic.critical_count(mu_w, 0.1, 0.01)} | {PAPER.get(round(mu_w, 3), '–')} |")
    quasi = summary[summary["protocol"] == "quasi_static"]
    for _, row in quasi.iterrows():
        print(f"\nquasi_static, μ_w = {row['wall_friction']:g}: {row['notes']}")
    fractions = summary[["protocol", "wall_friction", "fractions"]]
    print("\nCentrifugal fraction per N evaluated:")
    for _, row in fractions.iterrows():
        print(f"- {row['protocol']}, μ_w = {row['wall_friction']:g}: {row['fractions']}")
    return 0 if np.isfinite(summary["n_c"].astype(float)).all() else 1


if __name__ == "__main__":
    sys.exit(main())
