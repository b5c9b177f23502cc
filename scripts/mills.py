#!/usr/bin/env python
"""Mills: the balances, the power curve, Omega_c against lifter height, toe and shoulder (docs/mills.md).

    python scripts/mills.py [--jobs 2] [--quick] [--out DIR] [--write-docs] [--only PART,...]

Every scene is a bed of rotating glass spheres (d = 1 cm, rho = 2500, k_n = 1e4 N/m, e_n 0.9,
mu = mu_w = 0.5, the paper's laws) in a drum of D = 0.4 m (D/d = 40), settled for 0.5 s, run
for 6 s from an impulsive start and measured over 3 s to 6 s (``outcome.power_from``); the lifted
shell has 12 lifters 5 % of D high (2 cm), a top 2 cm wide and faces at 20 deg from the radial.

* ``balances``: the bed at fill 0.3 and 75 % of critical, smooth and lifted, placement seeds 1-3:
  each term of the energy and the torque balance (``mill.meter_sums``) and the two errors; and the
  smooth one at 25 and 100 steps per contact (the default: 50).
* ``power``: grid sweeps over the fill (0.2, 0.3, 0.4, 0.45) and the fraction of critical
  (``drum.fraction_of_critical``), lifted and smooth: the power draw and where it peaks, the rigid
  flat-bed torque-arm estimate beside it (docs/figures/mills_power.png).
* ``critical``: critical_omega sweeps over the lifter height (0, 1, 1.5, 2, 3 and 5 % of D): one
  rotating particle (mu_w 0.5) and the bed at fill 0.3, against the empirical fit for a 1-m model
  mill (``mill.empirical_critical_fraction``; docs/figures/mills_critical.png).
* ``cost``: ns per particle-step of the bed's run, smooth without and with the meter and lifted.
* ``toe``: toe and shoulder of the bed at fill 0.3, 75 % of critical, lifters 5 % of D with 20 and
  30 deg faces (and the smooth shell), in drumsweep's and Morrell's conventions, beside the
  published 216 / 32.5 deg; the 20 deg run's snapshot with them marked
  (docs/figures/mills_toe_shoulder.png).

Sweeps go into OUTDIR (default /tmp/drumsweep_mills; a rerun resumes).  ``--quick`` runs fewer
points (a smoke test, minutes on one core); ``--write-docs`` writes the tables into docs/mills.md
(its generated blocks) and the figures into docs/figures/.
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

import pandas as pd

from drumsweep import analytic, engine, mill, store
from drumsweep.analysis import RunData
from drumsweep.bench.markdown import with_block
from drumsweep.config import Scene, parse_config, scene_with
from drumsweep.plot import new_figure, plot_charge, plot_critical_omega_lifters, plot_power_curve, save
from drumsweep.scene import resolve
from drumsweep.sweep import execute

ROOT = Path(__file__).resolve().parents[1]
DOCS = ROOT / "docs" / "mills.md"
FIGURES = ROOT / "docs" / "figures"

DRUM_DIAMETER = 0.4
PARTICLE_DIAMETER = 0.01
#: The lifted shell: 12 lifters 5 % of D high, a top 2 cm wide, 20 deg faces.
LIFTERS = {"count": 12, "height": round(0.05 * DRUM_DIAMETER, 6), "width": 0.02, "face_angle_deg": 20.0}
#: The bed's scene (config form), at fill 0.3 and 75 % of critical.
BED = {
    "drum": {"diameter": DRUM_DIAMETER, "fraction_of_critical": 0.75},
    "particles": {"fill": 0.3, "diameter": PARTICLE_DIAMETER, "density": 2500.0, "rotating": True},
    "contact": {"stiffness": 1.0e4, "restitution": 0.9, "wall_friction": 0.5, "friction": 0.5},
    "time": {"end": 6.0, "sample_interval": 0.01, "settle_time": 0.5},
    "outcome": {"power_from": 3.0},
}
FILLS = (0.2, 0.3, 0.4, 0.45)
FRACTIONS = (0.3, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0, 1.2, 1.5)
HEIGHTS = tuple(round(share * DRUM_DIAMETER, 6) for share in (0.0, 0.01, 0.015, 0.02, 0.03, 0.05))
#: Placement seeds of the balances' and the toe's beds.
SEEDS = (1, 2, 3)
#: Published toe and shoulder (Morrell's convention; docs/mills.md) at J 30 %, 75 % of critical, lifters 5 % of
#: D, 20 deg.
PUBLISHED = {"toe": 216.0, "shoulder": 32.5, "shoulder_drop_at_30_deg": 3.5}


def bed(lifters: dict | None = None, **changes) -> dict:
    """The bed's scene (config form) with ``lifters`` (None: smooth) and dotted ``changes``."""
    scene = scene_with(Scene.model_validate(BED), changes).model_dump(exclude_none=False)
    scene["drum"]["lifters"] = lifters
    return scene


def table(header: list[str], rows: list[list]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(str(value) for value in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


def number(value: float, digits: int = 4) -> str:
    return "-" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{value:.{digits}g}"


# --------------------------------------------------------------------------- balances and toe
def run_bed(lifters: dict | None, **changes):
    scene = resolve(Scene.model_validate(bed(lifters, **changes)))
    return scene, engine.run_scene(scene)


def balances(runs: dict) -> str:
    rows = []
    for (name, seed), (scene, result) in runs.items():
        terms = result.extra[mill.METER_KEY]
        o = result.outcome
        rows.append([name, seed, scene.count, number(scene.omega), number(terms["torque_n_m"]), number(o["power_w"]),
                     number(terms["work_j"]), number(terms["dissipated_wall_j"]), number(terms["dissipated_pair_j"]),
                     number(terms["energy_change_j"], 3), f"{100 * o['energy_balance_error']:+.2f} %",
                     number(terms["gravity_moment_n_m"]), f"{100 * o['torque_balance_error']:+.2f} %",
                     o["form_of_motion"]])
    return table(["shell", "seed", "N", "Omega [rad/s]", "T [N m]", "P [W]", "W shell [J]", "D wall [J]", "D pairs [J]",
                  "Delta E [J]", "energy error", "M g x_c [N m]", "torque error", "form"], rows)


def toe_table(runs: dict) -> str:
    """Toe, shoulder and dynamic angle per shell: the mean over the seeds and their range."""
    rows = []
    for name in dict.fromkeys(name for name, _ in runs):
        outcomes = pd.DataFrame([result.outcome for (shell, _), (_, result) in runs.items() if shell == name])
        rows.append([name, spread(outcomes["toe_angle_deg"]), spread(outcomes["shoulder_angle_deg"]),
                     spread(outcomes["toe_angle_deg"].map(mill.morrell_angle)),
                     spread(outcomes["shoulder_angle_deg"].map(mill.morrell_angle)),
                     spread(outcomes["dynamic_angle_deg"])])
    rows.append(["published (3D mill, lifters 5 % of D, 20 deg)", f"{PUBLISHED['toe'] - 270.0:.1f}",
                 f"{PUBLISHED['shoulder'] + 90.0:.1f}", f"{PUBLISHED['toe']:.1f}", f"{PUBLISHED['shoulder']:.1f}", "-"])
    return table(["shell", "toe phi [deg]", "shoulder phi [deg]", "toe, Morrell [deg]", "shoulder, Morrell [deg]",
                  "dynamic angle [deg]"], rows)


def cost(repeats: int) -> str:
    """ns per particle-step of the bed's run (its kernel's own time, ``wall_time_s``, over 6 s after settling; the
    fastest of ``repeats`` runs, in turns), smooth unmetered, smooth metered and lifted (metered)."""
    cases = {"smooth, outcome.power false": (None, {"outcome.power": False}), "smooth, metered": (None, {}),
             "lifted, metered": (LIFTERS, {})}
    best: dict[str, float] = {}
    for _ in range(repeats):
        for name, (lifters, changes) in cases.items():
            scene, result = run_bed(lifters, **changes)
            per_step = 1e9 * result.outcome["wall_time_s"] / (result.outcome["steps"] * scene.count)
            best[name] = min(best.get(name, math.inf), per_step)
    smooth = best["smooth, outcome.power false"]
    return table(["bed (fill 0.3, 75 % of critical, N = 413)", "ns per particle-step (fastest)", "/ smooth unmetered"],
                 [[name, f"{value:.1f}", f"{value / smooth:.3f}"] for name, value in best.items()])


def spread(values: pd.Series) -> str:
    """The mean of ``values`` and their range."""
    return f"{values.mean():.1f} ({values.min():.1f} - {values.max():.1f})"


def snapshot(scene, result, path: Path) -> Path:
    run = RunData(path=Path("-"), run_id=result.run_id, scene=scene, outcome=result.outcome,
                  trajectory=result.trajectory)
    fig, ax = new_figure((3.0, 2.8))
    plot_charge(run, ax=ax)
    return save(fig, path)


# --------------------------------------------------------------------------- sweeps
def sweep(data: dict, outdir: Path, jobs: int) -> None:
    execute(parse_config(data), outdir, jobs=jobs, progress=False)


def power(out: Path, jobs: int, fills, fractions) -> tuple[str, dict[str, pd.DataFrame]]:
    results = {}
    for name, lifters in (("lifted", LIFTERS), ("smooth", None)):
        folder = out / f"power_{name}"
        sweep({"name": f"mills-power-{name}", "scene": bed(lifters), "output": {"trajectory": False},
               "sweep": {"kind": "grid", "particles.fill": list(fills), "drum.fraction_of_critical": list(fractions)}},
              folder, jobs)
        frame = store.load_results(store.OutputFolder(folder))
        frame["fill"] = pd.to_numeric(frame["particles.fill"])
        results[name] = frame
    rows = []
    for name, frame in results.items():
        for fill, group in frame.groupby("fill"):
            group = group.sort_values("fraction_of_critical")
            peak = group.loc[group["power_w"].idxmax()]
            rows.append([name, f"{fill:g}", int(group["count"].iloc[0]),
                         *[number(p, 3) for p in group["power_w"]], f"{peak['fraction_of_critical']:.2f}"])
    header = ["shell", "fill", "N", *[f"P at {f:g} [W]" for f in fractions], "peak at"]
    ratios = []
    for name, frame in results.items():
        group = frame[frame["fill"] == 0.3].sort_values("fraction_of_critical")
        ratios.append([name, *[number(r, 3) for r in group["power_w"] / flat_bed_power(group)]])
    note = "\nThe power over the rigid flat-bed torque-arm estimate at fill 0.3 (at its run's dynamic angle):\n\n"
    charge = []
    for fill, group in results["lifted"].groupby("fill"):
        group = group.sort_values("fraction_of_critical")
        charge.append([f"{fill:g}", *[f"{number(t, 3)} / {number(s, 3)}; {c:.2f}" for t, s, c in
                                      zip(group["toe_angle_deg"], group["shoulder_angle_deg"],
                                          group["centrifuged_fraction"], strict=True)]])
    lifted = ("\nWith lifters: the toe / shoulder (phi [deg]) and the centrifuged fraction of each run:\n\n"
              + table(["fill", *[f"at {f:g}" for f in fractions]], charge))
    return (table(header, rows) + note + table(["shell", *[f"at {f:g}" for f in fractions]], ratios) + lifted,
            results)


def flat_bed_power(frame: pd.DataFrame) -> pd.Series:
    """The rigid flat-bed torque-arm estimate of each run's power [W] (``mill.flat_bed_torque``, its dynamic angle)."""
    from drumsweep.scene import particle_mass_inertia

    mass, _ = particle_mass_inertia("sphere", 0.5 * PARTICLE_DIAMETER, 2500.0)
    critical_speed = math.sqrt(9.81 / (0.5 * (DRUM_DIAMETER - PARTICLE_DIAMETER)))
    return frame.apply(lambda row: row["fraction_of_critical"] * critical_speed * mill.flat_bed_torque(
        row["fill"], 0.5 * DRUM_DIAMETER, mass * row["count"], 9.81, math.radians(row["dynamic_angle_deg"])), axis=1)


def power_figure(results: dict[str, pd.DataFrame], path: Path) -> Path:
    from drumsweep.scene import particle_mass_inertia

    mass, _ = particle_mass_inertia("sphere", 0.5 * PARTICLE_DIAMETER, 2500.0)
    fig, axes = new_figure((6.4, 2.4), 1, 2)
    for ax, (name, frame) in zip(axes, results.items(), strict=True):
        plot_power_curve(frame, ax, drum_radius=0.5 * DRUM_DIAMETER, particle_diameter=PARTICLE_DIAMETER,
                         particle_mass=mass)
        ax.set_title({"lifted": "12 lifters, 5 % of D, 20 deg faces", "smooth": "smooth shell"}[name], fontsize=7)
    return save(fig, path)


def critical(out: Path, jobs: int, heights) -> tuple[str, pd.DataFrame]:
    critical_speed = math.sqrt(9.81 / (0.5 * (DRUM_DIAMETER - PARTICLE_DIAMETER)))
    one = bed(LIFTERS, **{"time.end": 5.0})
    one["particles"] = {"count": 1, "diameter": PARTICLE_DIAMETER, "density": 2500.0, "rotating": True}
    one["outcome"] = {}
    one["time"] = {"end": 5.0}
    sweep({"name": "mills-critical-one", "scene": one, "output": {"trajectory": False},
           "sweep": {"kind": "critical_omega", "wall_friction": [0.5], "lifter_height": list(heights),
                     "omega": {"min": 0.5 * critical_speed, "max": 2.5 * critical_speed, "coarse_points": 9,
                               "tolerance": 0.01 * critical_speed}}}, out / "critical_one", jobs)
    beds = bed(LIFTERS, **{"time.end": 4.0})
    beds["outcome"] = {}
    sweep({"name": "mills-critical-bed", "scene": beds, "output": {"trajectory": False},
           "sweep": {"kind": "critical_omega", "wall_friction": [0.5], "fill": [0.3], "lifter_height": list(heights),
                     "omega": {"min": 0.5 * critical_speed, "max": 2.5 * critical_speed, "coarse_points": 9,
                               "tolerance": 0.02 * critical_speed}}}, out / "critical_bed", jobs)
    frames = []
    for name in ("one", "bed"):
        frame = store.load_summary(store.OutputFolder(out / f"critical_{name}"))
        frame["case"] = name
        frames.append(frame)
    both = pd.concat(frames, ignore_index=True)
    rows = []
    for height in heights:
        row = [f"{100 * height / DRUM_DIAMETER:g}", f"{1000 * height:g}"]
        for name in ("one", "bed"):
            hit = both[(both["case"] == name) & (abs(both["lifter_height"] - height) < 1e-9)]
            value = float(hit["omega_c"].iloc[0]) if len(hit) else math.nan
            row += [number(value, 4), number(value / critical_speed, 3)]
        row.append(f"{mill.empirical_critical_fraction(0.3, height, DRUM_DIAMETER):.3f}")
        rows.append(row)
    header = ["H [% of D]", "H [mm]", "one particle: Omega_c [rad/s]", "/ sqrt(g/R)", "bed, J 0.3: Omega_c [rad/s]",
              "/ sqrt(g/R)", "empirical fit, J 30 %"]
    # the speed from which the innermost layer of a bed riding with the wall sticks all round on the layer below
    inner = 0.5 * DRUM_DIAMETER * math.sqrt(1.0 - 0.3) + 0.5 * PARTICLE_DIAMETER
    sticking = analytic.omega_stick_all_round(0.5, inner, inner, 9.81)
    note = (f"\n(sqrt(g/R) = {critical_speed:.4g} rad/s; one particle: none up to {2.5 * critical_speed:.4g} rad/s "
            f"where '-'; the bed's innermost layer, at r_in = R_drum sqrt(1 - J) + r = {inner:.4g} m, sticks all "
            f"round on the layer below (mu = 0.5) from sqrt(g sqrt(1 + 1/mu^2) / r_in) = {sticking:.4g} rad/s = "
            f"{sticking / critical_speed:.3g} sqrt(g/R).)\n")
    return table(header, rows) + note, both


def critical_figure(both: pd.DataFrame, path: Path) -> Path:
    fig, ax = new_figure((3.4, 2.4))
    one = both[both["case"] == "one"].drop(columns=[c for c in ("fill",) if c in both])
    plot_critical_omega_lifters(one, ax, drum_diameter=DRUM_DIAMETER, particle_diameter=PARTICLE_DIAMETER, fit=False)
    plot_critical_omega_lifters(both[both["case"] == "bed"], ax, drum_diameter=DRUM_DIAMETER,
                                particle_diameter=PARTICLE_DIAMETER, first_colour=1)
    return save(fig, path)


# --------------------------------------------------------------------------- main
def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("/tmp/drumsweep_mills"))
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--quick", action="store_true", help="fewer points: a smoke test")
    parser.add_argument("--write-docs", action="store_true", help="the tables into docs/mills.md, the figures into "
                        "docs/figures/")
    parser.add_argument("--only", default="balances,power,critical,toe,cost", help="comma-separated parts to run")
    args = parser.parse_args(argv)
    parts = set(args.only.split(","))
    figures = FIGURES if args.write_docs else args.out / "figures"
    figures.mkdir(parents=True, exist_ok=True)
    blocks: dict[str, str] = {}
    if parts & {"balances", "toe"}:
        seeds = SEEDS[:1] if args.quick else SEEDS
        shells = {"smooth": None, "lifted, 20 deg faces": LIFTERS}
        if "toe" in parts:
            shells["lifted, 30 deg faces"] = {**LIFTERS, "face_angle_deg": 30.0}
        runs = {(name, seed): run_bed(lifters, seed=seed) for name, lifters in shells.items() for seed in seeds}
        if "balances" in parts:
            steps = {f"smooth, {n} steps per contact": run_bed(None, seed=1, **{"time.steps_per_contact": n})
                     for n in ((25,) if args.quick else (25, 100))}
            blocks["mills balances"] = balances({**{key: run for key, run in runs.items() if "30" not in key[0]},
                                                 **{(name, 1): run for name, run in steps.items()}})
        if "toe" in parts:
            blocks["mills toe"] = toe_table(runs)
            print(snapshot(*runs[("lifted, 20 deg faces", seeds[0])], figures / "mills_toe_shoulder.png"))
    if "cost" in parts:
        blocks["mills cost"] = cost(1 if args.quick else 3)
    if "power" in parts:
        fills, fractions = ((0.3,), (0.5, 0.9, 1.2)) if args.quick else (FILLS, FRACTIONS)
        blocks["mills power"], results = power(args.out, args.jobs, fills, fractions)
        print(power_figure(results, figures / "mills_power.png"))
    if "critical" in parts:
        heights = (HEIGHTS[0], HEIGHTS[-1]) if args.quick else HEIGHTS
        blocks["mills critical"], both = critical(args.out, args.jobs, heights)
        print(critical_figure(both, figures / "mills_critical.png"))
    for name, body in blocks.items():
        print(f"\n{name}:\n{body}")
    if args.write_docs:
        text = DOCS.read_text()
        for name, body in blocks.items():
            text = with_block(text, name, "scripts/mills.py", body)
        DOCS.write_text(text)
        print(f"wrote {DOCS}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
