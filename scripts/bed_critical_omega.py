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
``SPIN_DOWN``), ``down_all`` (configs/beds/critical_omega_fill_spun_down.yaml: spun down, and
centrifugal only when every particle rides with the wall, ``sweep.min_centrifuged_fraction`` 1,
not the form of motion's 0.95, searched up to 26 rad/s), ``down_all_sizes`` (that config with
``sizes``' diameters) and ``down_all_d40`` (that config with ``d40``'s particles).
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
SPUN_DOWN_CONFIG = CONFIG.with_name("critical_omega_fill_spun_down.yaml")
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
    "down_all": {},
    "down_all_sizes": SIZES,
    "down_all_d40": {"particles.diameter": 0.005},
}
#: The config a variant changes, if not CONFIG: ``down_all`` is
#: configs/beds/critical_omega_fill_spun_down.yaml, the spun-down sweep counting a bed
#: centrifugal only when every particle rides with the wall (not 95 % of them).
VARIANT_CONFIGS = {"down_all": SPUN_DOWN_CONFIG, "down_all_sizes": SPUN_DOWN_CONFIG, "down_all_d40": SPUN_DOWN_CONFIG}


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


def layer_geometry(scene) -> tuple[float, float, float]:
    """(R_drum, r, g) of a config scene: the arguments the innermost layer's speeds take after the fill."""
    return 0.5 * scene.drum.diameter, 0.5 * scene.particles.diameter, scene.gravity


def sticking_speeds(scene, fills) -> list[float]:
    """``innermost_layer_sticking`` of a config scene's drum, particles and friction at each fill."""
    return [innermost_layer_sticking(fill, *layer_geometry(scene), scene.contact.friction) for fill in fills]


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--variant", choices=tuple(VARIANTS), default="equal")
    parser.add_argument("--jobs", type=int, default=2, help="worker processes (default 2)")
    parser.add_argument("--seeds", type=int, default=0, help="placement seeds 1..K, one sweep each")
    parser.add_argument("--figure", type=Path, help="draw the seed means of the --compare folders into this file")
    parser.add_argument("--compare", action="append", default=[], metavar="LABEL=DIR",
                        help="with --figure: a --seeds output folder and its legend label (repeatable)")
    parser.add_argument("--layers", action="store_true",
                        help="print where the particles of each fill's bed sit at the sweep's omega.max")
    parser.add_argument("outdir", nargs="?")
    args = parser.parse_args()
    if args.figure:
        draw_seed_means(args.figure, [entry.partition("=")[::2] for entry in args.compare])
        return
    if args.layers:
        print_layers(args.variant)
        return
    suffix = "" if args.variant == "equal" else f"_{args.variant}"
    outdir = Path(args.outdir or f"/tmp/drumsweep_bed_critical_omega{suffix}")
    config = variant_config(args.variant)
    if args.seeds:
        over_seeds(config, outdir, args.seeds, args.jobs)
        return
    execute(config, outdir, jobs=args.jobs, progress=False)
    summary = pd.read_csv(outdir / "summary.csv")
    scene = config.scene
    summary["omega_inner"] = [innermost_layer_bound(f, *layer_geometry(scene)) for f in summary["fill"]]
    summary["omega_stick"] = sticking_speeds(scene, summary["fill"])
    columns = ["wall_friction", "fill", "count", "omega_c", "omega_low", "froude_c", "omega_inner", "omega_stick",
               "runs"]
    print(f"variant {args.variant}: {VARIANT_CONFIGS.get(args.variant, CONFIG).name} "
          f"{VARIANTS[args.variant] or 'as it is'}")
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


def variant_config(variant: str):
    """The config of a variant: its base config with the variant's scene changes."""
    config = load_config(VARIANT_CONFIGS.get(variant, CONFIG))
    return config.model_copy(update={"scene": scene_with(config.scene, VARIANTS[variant])})


def print_layers(variant: str, bin_cm: float = 0.4) -> None:
    """Per fill of the variant's sweep: one run at its omega.max, and how many particle centres lie
    in each ``bin_cm`` ring of distance from the drum's axis at its end (the bed's layers)."""
    from drumsweep import engine
    from drumsweep.scene import resolve

    config = variant_config(variant)
    omega = config.sweep.omega.max
    for fill in config.sweep.fill:
        scene = resolve(scene_with(config.scene, {"particles.fill": fill, "drum.omega": omega}))
        run = engine.run_scene(scene, keep_trajectory=True)
        end = run.trajectory.position[-1]
        distance_cm = 100.0 * np.hypot(end[:, 0], end[:, 1])
        edges = np.arange(0.0, 100.0 * scene.drum_radius + bin_cm, bin_cm)
        counts, _ = np.histogram(distance_cm, edges)
        rings = ", ".join(f"{low:.1f}-{low + bin_cm:.1f} cm: {count}" for low, count in zip(edges, counts) if count)
        print(f"fill {fill:g}, N = {scene.count}, {omega:g} rad/s, centrifuged fraction "
              f"{run.outcome['centrifuged_fraction']:.3f}: {rings}")


def seed_table(outdir: Path) -> pd.DataFrame:
    """Omega_c per seed and fill of a ``--seeds`` output folder (its seed_<s>/summary.csv)."""
    rows = []
    folders = {int(folder.name.split("_")[1]): folder for folder in outdir.glob("seed_*")}
    for seed, folder in sorted(folders.items()):
        summary = pd.read_csv(folder / "summary.csv", keep_default_na=False, na_values=[""],
                              dtype={"non_monotone": str})
        rows += [{"seed": seed, "fill": row.fill, "omega_c": row.omega_c, "omega_low": row.omega_low,
                  "non_monotone": row.non_monotone if isinstance(row.non_monotone, str) else ""}
                 for row in summary.itertuples()]
    return pd.DataFrame(rows)


def seed_means(table: pd.DataFrame) -> pd.DataFrame:
    """Per fill: mean, standard deviation, number and standard error of Omega_c over the seeds."""
    stats = table.groupby("fill")["omega_c"].agg(["mean", "std", "count"])
    stats["sem"] = stats["std"] / np.sqrt(stats["count"])
    return stats


def draw_seed_means(path: Path, folders: list[tuple[str, str]]) -> None:
    """Omega_c against fill, mean +- standard error over the seeds of each (label, folder), with the
    innermost layer's sticking speed of CONFIG's drum and particles (equal sizes)."""
    from drumsweep.plot import new_figure, paper_style, save

    scene = load_config(CONFIG).scene
    with paper_style():
        fig, ax = new_figure((3.4, 2.6))
        for (label, folder), marker in zip(folders, "osD^v<>"):
            stats = seed_means(seed_table(Path(folder)))
            ax.errorbar(stats.index, stats["mean"], yerr=stats["sem"], marker=marker, capsize=2, lw=0.8,
                        label=f"{label} ({int(stats['count'].max())} seeds)")
        fill = np.linspace(0.15, 0.65, 101)
        ax.plot(fill, sticking_speeds(scene, fill), "k:", lw=0.8,
                label=r"innermost layer sticks, $\approx (1 - f)^{-1/4}$")
        ax.set_xlabel("fill $f$")
        ax.set_ylabel(r"whole-bed $\Omega_c$ (rad/s)")
        low, high = ax.get_ylim()
        ax.set_ylim(low, high + 0.45 * (high - low))  # room for the legend above the points
        ax.legend(loc="upper left", fontsize=5.5)
        print(f"wrote {save(fig, path)}")


def over_seeds(config, outdir: Path, seeds: int, jobs: int) -> None:
    """The sweep for placement seeds 1..``seeds``: Omega_c per fill and seed, mean +- standard
    error per fill, and whether it rises from fill to fill."""
    for seed in range(1, seeds + 1):
        changes = {"seed": seed}
        if config.scene.particles.size_distribution is not None:
            changes["particles.size_distribution.seed"] = seed
        seeded = config.model_copy(update={"scene": scene_with(config.scene, changes)})
        execute(seeded, outdir / f"seed_{seed}", jobs=jobs, progress=False)
    table = seed_table(outdir)
    table = table[table["seed"] <= seeds]
    print("particles not riding with the wall, per run (Omega [rad/s]: count)")
    for seed in range(1, seeds + 1):
        runs = pd.read_csv(outdir / f"seed_{seed}" / "results.csv").sort_values(["fill", "omega"])
        for fill, group in runs.groupby("fill"):
            off = np.rint((1.0 - group["centrifuged_fraction"]) * group["count"]).astype(int)
            print(f"seed {seed}, fill {fill:g}, N = {group['count'].iloc[0]}: "
                  + ", ".join(f"{omega:g}: {n}" for omega, n in zip(group["omega"], off)))
    print(table.pivot(index="seed", columns="fill", values="omega_c").to_string())
    stats = seed_means(table)
    stats["omega_stick"] = sticking_speeds(config.scene, stats.index)
    stats["mean/omega_stick"] = stats["mean"] / stats["omega_stick"]
    print("\nper fill: mean Omega_c [rad/s] +- standard error (seeds), and over the innermost layer's sticking speed")
    print(stats.to_string(float_format=lambda v: f"{v:.3f}"))
    odd = table[table["non_monotone"] != ""]
    print(f"curves with a run above Omega_c that was not centrifugal: {len(odd)} of {len(table)}"
          + "".join(f"; seed {row.seed}, fill {row.fill:g}: {row.non_monotone} rad/s" for row in odd.itertuples()))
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
