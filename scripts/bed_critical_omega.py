"""Whole-bed critical speed against the filling degree, and its power law in (1 - fill).

    python scripts/bed_critical_omega.py [--variant V] [--seeds K] [OUTDIR]

Runs configs/beds/critical_omega_fill.yaml (critical_omega with a fill axis: D/d = 20, rotating
spheres, mu = 0.5, mu_w = 0.9; centrifugal = the whole bed centrifuging) into OUTDIR
(default /tmp/drumsweep_bed_critical_omega[_VARIANT]; a rerun resumes), prints Omega_c per fill,
the bound sqrt(g / r_in) at which the innermost layer of a bed riding with the wall
(centres at r_in = R_drum sqrt(1 - fill) + r) can centrifuge, and the exponent n of the
least-squares fit Omega_c ~ (1 - fill)^n, to compare with the -1/4 of Juarez, Chen & Lueptow
(2011), and the runs' forms and centrifuged fractions.  ``--variant``: ``equal`` (the config
as it is), ``sizes`` (diameters uniform in [0.8, 1.2] cm, ``particles.size_distribution``),
``rolling`` (rolling resistance mu_r = 0.2, constant torque), ``spring`` (the tangential
spring with static friction), ``d40`` (d = 5 mm: D/d = 40, four times the particles, twice the
layers), ``down``, ``down_d40`` and ``down_sizes`` (those three from a centrifuged bed:
``SPIN_DOWN``).
``omega_stick`` is the innermost layer's sticking speed (``innermost_layer_sticking``).
``--seeds K`` runs the sweep for the placement seeds 1..K (``scene.seed``; the config's is
1; a variant with a size distribution draws its sizes with the same seed), each into
OUTDIR/seed_<s>, and prints Omega_c per fill and seed, their mean and standard error, each
seed's exponent, and whether the mean rises from fill to fill by more than twice the standard
error of the difference.  docs/beds.md quotes its output.
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
import pandas as pd

from drumsweep import analytic
from drumsweep.config import load_config, scene_with
from drumsweep.sweep import execute

CONFIG = Path(__file__).resolve().parents[1] / "configs" / "beds" / "critical_omega_fill.yaml"
#: A centrifuged start: the drum starts at 30 rad/s (every bed here centrifuges within a second),
#: slows linearly to Omega over 3 s and stays there; the window is the last 3 s of the 6.
SPIN_DOWN = {"drum.omega_start": 30.0, "drum.spin_up_time": 3.0, "time.end": 6.0}
#: Diameters uniform in [0.8, 1.2] d.
SIZES = {"particles.size_distribution": {"kind": "uniform", "spread": 0.2, "seed": 1}}
#: Scene changes of each variant.
VARIANTS = {
    "equal": {},
    "sizes": SIZES,
    "rolling": {"contact.rolling_friction": 0.2, "contact.rolling_model": "constant_torque"},
    "spring": {"contact.tangential": "spring"},
    "d40": {"particles.diameter": 0.005},
    "down": SPIN_DOWN,
    "down_d40": {**SPIN_DOWN, "particles.diameter": 0.005},
    "down_sizes": {**SPIN_DOWN, **SIZES},
}


def fitted_exponent(fill: np.ndarray, omega_c: np.ndarray) -> float:
    """n of the least-squares line log Omega_c = a + n log(1 - fill)."""
    return float(np.polyfit(np.log(1.0 - fill), np.log(omega_c), 1)[0])


def innermost_layer_bound(fill: float, drum_radius: float, radius: float, gravity: float) -> float:
    """sqrt(g / r_in) [rad/s]: the innermost centres of a bed riding with the wall, at
    R_drum sqrt(1 - fill) + r, stay up at the top from this speed on."""
    return math.sqrt(gravity / (drum_radius * math.sqrt(1.0 - fill) + radius))


def innermost_layer_sticking(fill: float, drum_radius: float, radius: float, gravity: float,
                             friction: float) -> float:
    """The speed [rad/s] from which the innermost layer of a bed turning rigidly with the wall
    sticks all the way round on the layer below (friction ``friction``):
    ``analytic.omega_stick_all_round`` at r_in, sqrt(g sqrt(1 + 1/mu^2) / r_in)."""
    inner = drum_radius * math.sqrt(1.0 - fill) + radius
    return analytic.omega_stick_all_round(friction, inner, inner, gravity)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--variant", choices=tuple(VARIANTS), default="equal")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--seeds", type=int, default=0, help="placement seeds 1..K, one sweep each")
    parser.add_argument("outdir", nargs="?")
    args = parser.parse_args()
    suffix = "" if args.variant == "equal" else f"_{args.variant}"
    outdir = Path(args.outdir or f"/tmp/drumsweep_bed_critical_omega{suffix}")
    config = load_config(CONFIG)
    config = config.model_copy(update={"scene": scene_with(config.scene, VARIANTS[args.variant])})
    if args.seeds:
        over_seeds(config, outdir, args.seeds, args.jobs)
        return
    execute(config, outdir, jobs=args.jobs, progress=False)
    summary = pd.read_csv(outdir / "summary.csv")
    scene = config.scene
    geometry = (0.5 * scene.drum.diameter, 0.5 * scene.particles.diameter, scene.gravity)
    summary["omega_inner"] = [innermost_layer_bound(f, *geometry) for f in summary["fill"]]
    summary["omega_stick"] = [innermost_layer_sticking(f, *geometry, scene.contact.friction) for f in summary["fill"]]
    columns = ["wall_friction", "fill", "count", "omega_c", "omega_low", "froude_c", "omega_inner", "omega_stick",
               "runs"]
    print(f"variant {args.variant}: {VARIANTS[args.variant] or 'the config as it is'}")
    print(summary[columns].to_string(index=False))
    runs = pd.read_csv(outdir / "results.csv").sort_values(["fill", "omega"])
    print("\nthe runs: Omega [rad/s], form of motion, centrifuged fraction")
    for fill, group in runs.groupby("fill"):
        print(f"fill {fill:g}: " + ", ".join(f"{row.omega:g} {row.form_of_motion} {row.centrifuged_fraction:.2f}"
                                             for row in group.itertuples()))
    found = summary[np.isfinite(summary["omega_c"])]
    if len(found) >= 2:
        n = fitted_exponent(found["fill"].to_numpy(float), found["omega_c"].to_numpy(float))
        print(f"fitted exponent of Omega_c ~ (1 - fill)^n: n = {n:.3f} (Juarez, Chen & Lueptow 2011: -0.25)")


def over_seeds(config, outdir: Path, seeds: int, jobs: int) -> None:
    """The sweep for placement seeds 1..``seeds``: Omega_c per fill and seed, mean +- standard
    error per fill, and whether it rises from fill to fill."""
    rows = []
    for seed in range(1, seeds + 1):
        changes = {"seed": seed}
        if config.scene.particles.size_distribution is not None:
            changes["particles.size_distribution.seed"] = seed
        seeded = config.model_copy(update={"scene": scene_with(config.scene, changes)})
        execute(seeded, outdir / f"seed_{seed}", jobs=jobs, progress=False)
        summary = pd.read_csv(outdir / f"seed_{seed}" / "summary.csv")
        rows += [{"seed": seed, "fill": row.fill, "omega_c": row.omega_c, "omega_low": row.omega_low}
                 for row in summary.itertuples()]
    table = pd.DataFrame(rows)
    print(table.pivot(index="seed", columns="fill", values="omega_c").to_string())
    stats = table.groupby("fill")["omega_c"].agg(["mean", "std", "count"])
    stats["sem"] = stats["std"] / np.sqrt(stats["count"])
    print("\nper fill: mean Omega_c [rad/s] +- standard error (seeds)")
    print(stats.to_string(float_format=lambda v: f"{v:.3f}"))
    for seed, group in table.groupby("seed"):
        found = group[np.isfinite(group["omega_c"])]
        if len(found) >= 2:
            n = fitted_exponent(found["fill"].to_numpy(float), found["omega_c"].to_numpy(float))
            print(f"seed {seed}: n = {n:.3f}")
    fills = stats.index.to_numpy(float)
    print(f"exponent of the means: n = {fitted_exponent(fills, stats['mean'].to_numpy(float)):.3f} "
          "(Juarez, Chen & Lueptow 2011: -0.25)")
    for low, high in zip(fills[:-1], fills[1:]):
        rise = stats.loc[high, "mean"] - stats.loc[low, "mean"]
        error = math.hypot(stats.loc[high, "sem"], stats.loc[low, "sem"])
        verdict = "rises" if rise > 2 * error else "falls" if rise < -2 * error else "not resolved"
        print(f"fill {low:g} -> {high:g}: {rise:+.3f} +- {error:.3f} rad/s: {verdict}")


if __name__ == "__main__":
    main()
