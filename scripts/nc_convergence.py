"""N_c against run length: one set of long runs gives the answer of every shorter run (prints numbers).

    python scripts/nc_convergence.py [--t-max 100] [--seeds 5] [--jobs 2] [--data nc_convergence.csv]
    python scripts/nc_convergence.py --from-data nc_convergence.csv [--figure docs/figures/nc_convergence.png]

Scenes: the paper's Fig. 6b drum (D = 0.1 m, d = 0.01 m, Omega = 50 rad/s impulsive start),
N rotating spheres placed from a seed and settled, friction mu in {0.25, 0.5}, wall friction
mu_w in {0.3, 0.4, 0.5, 0.6, 0.7}, N = 2 ... 20, seeds 1 ... 5, each run to ``--t-max`` with
early stop off and no extension.  ``kernels.replay_states`` then reads off the state that a run
of length T would have ended in, for every T, under two criteria:

* ``ring``: every particle on the wall and advancing at least 0.5 x the drum's turn over the
  two-revolution window (the paper's "all particles form a single ring and make full
  overturns"), held 4 revolutions beyond its first window;
* ``corotation``: the same with 0.9 x the drum's turn (riding with the wall; rigid co-rotation
  of rotating particles is 1.0).

A run of length T ends in the state decided at T; one still undecided at T goes on (as
``outcome.max_end_factor`` = 3 does) until it is decided, at most to 3 T (beyond ``--t-max``:
the state at t_max).  Per (criterion, mu, mu_w, T) the script prints N_c (smallest N whose
centrifugal fraction of decided runs reaches 0.5) and its 95 % Wilson interval
[n_c_low, n_c_high] (undecided runs count against the lower and for the upper bound), the same
rule as ``critical_n`` sweeps.  Monotonicity in N is assumed, as the sweep's bisection does:
n_c_high is the smallest N from which the lower bound stays >= 0.5 for all larger N.
"""
from __future__ import annotations

import argparse
import itertools
import math
import time
from pathlib import Path

import numpy as np
import pandas as pd

from drumsweep.stats import Tally

REPO = Path(__file__).resolve().parents[1]
FRICTIONS = (0.25, 0.5)
WALL_FRICTIONS = (0.3, 0.4, 0.5, 0.6, 0.7)
COUNTS = tuple(range(2, 21))
CRITERIA = {"ring": 0.5, "corotation": 0.9}
#: (hold_revolutions, drift_tolerance) of the replays: the defaults first, then variants that
#: show how much the choice of those two rules matters.
RULES = ((4.0, 0.02), (2.0, 0.02), (8.0, 0.02), (4.0, 0.01), (4.0, 0.05))
LENGTHS = (1.0, 2.0, 3.0, 5.0, 10.0, 20.0, 30.0, 50.0, 100.0)
EXTENSION = 3.0
SUCCESS = 0.5
OMEGA = 50.0


def scene_for(friction: float, wall_friction: float, count: int, seed: int, t_max: float):
    from drumsweep.config import Scene
    from drumsweep.scene import resolve

    return resolve(Scene.model_validate({
        "drum": {"diameter": 0.10, "omega": OMEGA},
        "particles": {"count": count, "diameter": 0.01, "rotating": True},
        "contact": {"friction": friction, "wall_friction": wall_friction},
        "time": {"end": t_max},
        "outcome": {"early_stop": False, "max_end_factor": 1.0},
        "seed": seed,
    }))


def one_run(friction: float, wall_friction: float, count: int, seed: int, t_max: float) -> list[dict]:
    """States at every length T (with extension) under each criterion, plus 1-s rate averages."""
    from drumsweep import engine
    from drumsweep import kernels as k

    scene = scene_for(friction, wall_friction, count, seed, t_max)
    result = engine.run_scene(scene, keep_trajectory=True)
    rows = []
    base = {"friction": friction, "wall_friction": wall_friction, "count": count, "seed": seed}
    if result.outcome["status"] != "ok":
        return [{**base, "criterion": c, "length_s": T, "state": "failed", "onset_s": math.nan}
                for c in CRITERIA for T in LENGTHS if T <= t_max]
    traj = result.trajectory
    phi = np.ascontiguousarray(traj.phi_unwrapped)
    drum = np.ascontiguousarray(traj.drum_angle)
    on_wall = np.ascontiguousarray(traj.wall_contact)
    for (name, min_rate), (hold, drift) in itertools.product(CRITERIA.items(), RULES):
        states, onsets, _ = k.replay_states(phi, drum, on_wall, 2.0 * math.pi * scene.window_revolutions,
                                            2.0 * math.pi * hold, min_rate, drift)
        for length in LENGTHS:
            if length > t_max + 1e-9:
                continue
            at = min(int(round(length / scene.sample_interval)), states.size - 1)
            cap = min(int(round(EXTENSION * length / scene.sample_interval)), states.size - 1)
            index = at
            while states[index] == k.STATE_UNDECIDED and index < cap:
                index += 1
            state = k.STATE_NAMES[states[index]]
            onset = onsets[index] * scene.sample_interval if state == "centrifugal" else math.nan
            rows.append({**base, "criterion": name, "hold_revolutions": hold, "drift_tolerance": drift,
                         "length_s": length, "state": state, "onset_s": onset,
                         "extended_to_s": index * scene.sample_interval})
    # time scales: 1-s averages of the mean orbit rate and spin / Omega
    seconds = np.arange(0.0, t_max, 1.0)
    for begin in seconds:
        i0, i1 = int(round(begin / scene.sample_interval)), int(round((begin + 1.0) / scene.sample_interval))
        i1 = min(i1, phi.shape[0] - 1)
        rate = float(((phi[i1] - phi[i0]) / (drum[i1] - drum[i0])).mean())
        spin = float(traj.spin[i0:i1 + 1].mean() / OMEGA)
        wall = float(on_wall[i0:i1 + 1].all(axis=0).mean())
        rows.append({**base, "criterion": "series", "length_s": begin, "state": "", "onset_s": math.nan,
                     "orbit_rate": rate, "spin_rate": spin, "on_wall_fraction": wall})
    return rows


def critical_counts(states: pd.DataFrame) -> dict:
    """N_c with its interval from the states of one (criterion, mu, mu_w, T), one row per (N, seed)."""
    per_n = []
    for count, group in states.groupby("count"):
        tally = Tally.of_states(group["state"])
        per_n.append((count, tally.fraction(), *tally.interval(), tally.undecided))
    counts = [row[0] for row in per_n]

    def first_from(values: list[bool]) -> float:
        """Smallest N from which the predicate holds for every larger N (monotone reading)."""
        for i in range(len(values)):
            if all(values[i:]):
                return counts[i]
        return math.nan

    return {
        "n_c": first_from([f >= SUCCESS for _, f, _, _, _ in per_n]),
        "n_c_low": first_from([high >= SUCCESS for _, _, _, high, _ in per_n]),
        "n_c_high": first_from([low >= SUCCESS for _, _, low, _, _ in per_n]),
        "undecided": sum(row[4] for row in per_n),
    }


def table(data: pd.DataFrame) -> pd.DataFrame:
    """N_c per (criterion, hold, drift, mu, mu_w, T)."""
    states = data[data["criterion"] != "series"]
    keys = ["criterion", "hold_revolutions", "drift_tolerance", "friction", "wall_friction", "length_s"]
    rows = [{**dict(zip(keys, values)), **critical_counts(group)} for values, group in states.groupby(keys)]
    return pd.DataFrame(rows)


def defaults(summary: pd.DataFrame) -> pd.DataFrame:
    """The rows of the default hold and drift rules."""
    hold, drift = RULES[0]
    return summary[(summary["hold_revolutions"] == hold) & (summary["drift_tolerance"] == drift)]


def print_rule_sensitivity(summary: pd.DataFrame) -> None:
    """How N_c at T = 10 s and at T = 30 s moves with the hold and drift rules."""
    longest = 30.0
    print(f"\nSensitivity to the rules: N_c [low, high] at T = 10 s / T = {longest:g} s, mu = 0.25 "
          "(? where no runs of that length were made)")
    for criterion in CRITERIA:
        print(f"| {criterion}: hold, drift | " + " | ".join(f"mu_w {m:g}" for m in WALL_FRICTIONS) + " |")
        print("|---|" + "---|" * len(WALL_FRICTIONS))
        for hold, drift in RULES:
            part = summary[(summary["criterion"] == criterion) & (summary["hold_revolutions"] == hold)
                           & (summary["drift_tolerance"] == drift) & (summary["friction"] == 0.25)]
            cells = []
            for mu_w in WALL_FRICTIONS:
                at = {t: part[(part["wall_friction"] == mu_w) & (part["length_s"] == t)] for t in (10.0, longest)}
                cells.append(" / ".join(f"{_n(r.n_c.iloc[0])} [{_n(r.n_c_low.iloc[0])}, {_n(r.n_c_high.iloc[0])}]"
                                        if not r.empty else "?" for r in at.values()))
            print(f"| {hold:g}, {drift:g} | " + " | ".join(cells) + " |")


def print_table(summary: pd.DataFrame) -> None:
    for criterion in CRITERIA:
        part = summary[summary["criterion"] == criterion]
        if part.empty:
            continue
        print(f"\nN_c [n_c_low, n_c_high] by run length T, criterion {criterion} "
              f"(min_orbit_rate {CRITERIA[criterion]}), undecided runs in ()")
        lengths = sorted(part["length_s"].unique())
        print("| mu | mu_w | " + " | ".join(f"T = {t:g} s" for t in lengths) + " |")
        print("|---|---|" + "---|" * len(lengths))
        for (mu, mu_w), group in part.groupby(["friction", "wall_friction"]):
            cells = []
            for t in lengths:
                at = group[group["length_s"] == t]
                if at.empty:  # runs shorter than t
                    cells.append("")
                    continue
                row = at.iloc[0]
                cells.append(f"{_n(row.n_c)} [{_n(row.n_c_low)}, {_n(row.n_c_high)}]"
                             + (f" ({int(row.undecided)})" if row.undecided else ""))
            print(f"| {mu:g} | {mu_w:g} | " + " | ".join(cells) + " |")


def _n(value: float) -> str:
    return "-" if value is None or (isinstance(value, float) and math.isnan(value)) else f"{int(value)}"


def figure(data: pd.DataFrame, summary: pd.DataFrame, path: Path) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, 3, figsize=(13, 3.8))
    ax = axes[0]
    colours = {0.3: "#1f77b4", 0.4: "#2ca02c", 0.5: "#d62728", 0.6: "#9467bd", 0.7: "#8c564b"}
    for criterion, style in (("ring", "-"), ("corotation", "--")):
        for mu_w, group in summary[(summary["criterion"] == criterion) & (summary["friction"] == 0.25)].groupby(
                "wall_friction"):
            group = group.sort_values("length_s")
            ax.plot(group["length_s"], group["n_c"], style, marker="o", ms=3, color=colours.get(mu_w, "k"),
                    label=f"$\\mu_w$ = {mu_w:g}" if criterion == "ring" else None)
            if criterion == "ring":
                ax.fill_between(group["length_s"], group["n_c_low"], group["n_c_high"], color=colours.get(mu_w, "k"),
                                alpha=0.12, lw=0)
    ax.set_xscale("log")
    ax.set_xlabel("run length T (s)")
    ax.set_ylabel("$N_c$")
    ax.set_title("$\\mu$ = 0.25: ring (solid, 95 % band), co-rotation (dashed)", fontsize=9)
    ax.legend(fontsize=7)
    ax = axes[1]
    for criterion, style in (("ring", "-"), ("corotation", "--")):
        for mu_w, group in summary[(summary["criterion"] == criterion) & (summary["friction"] == 0.5)].groupby(
                "wall_friction"):
            group = group.sort_values("length_s")
            ax.plot(group["length_s"], group["n_c"], style, marker="o", ms=3, color=colours.get(mu_w, "k"))
    ax.set_xscale("log")
    ax.set_xlabel("run length T (s)")
    ax.set_title("$\\mu$ = 0.5", fontsize=9)
    ax = axes[2]
    series = data[(data["criterion"] == "series") & (data["friction"] == 0.25) & (data["wall_friction"] == 0.5)
                  & (data["seed"] == 1)]
    for count, colour in ((6, "#1f77b4"), (10, "#d62728"), (16, "#2ca02c")):
        part = series[series["count"] == count].sort_values("length_s")
        if part.empty:
            continue
        ax.plot(part["length_s"] + 0.5, part["orbit_rate"], "-", color=colour, label=f"N = {count}: orbit rate")
        ax.plot(part["length_s"] + 0.5, part["spin_rate"] / 4.0, ":", color=colour, label=f"N = {count}: spin/(4 Ω)")
    ax.axhline(0.9, color="grey", lw=0.6)
    ax.axhline(0.5, color="grey", lw=0.6)
    ax.set_xscale("log")
    ax.set_xlabel("t (s)")
    ax.set_ylabel("1-s averages")
    ax.set_title("$\\mu$ = 0.25, $\\mu_w$ = 0.5, seed 1", fontsize=9)
    ax.legend(fontsize=6)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=130)
    print(f"figure: {path}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--t-max", type=float, default=100.0)
    parser.add_argument("--frictions", type=float, nargs="+", default=list(FRICTIONS))
    parser.add_argument("--wall-frictions", type=float, nargs="+", default=list(WALL_FRICTIONS))
    parser.add_argument("--counts", type=int, nargs=2, default=[COUNTS[0], COUNTS[-1]], metavar=("MIN", "MAX"))
    parser.add_argument("--seeds", type=int, default=5)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--data", type=Path, default=Path("nc_convergence.csv"),
                        help="where the per-run states go (about 10 MB for the full study)")
    parser.add_argument("--from-data", type=Path, nargs="+", default=None,
                        help="only tabulate and draw saved data files (runs of different lengths may be mixed)")
    parser.add_argument("--figure", type=Path, default=REPO / "docs" / "figures" / "nc_convergence.png")
    args = parser.parse_args()
    if args.from_data is not None:
        data = pd.concat([pd.read_csv(path) for path in args.from_data], ignore_index=True)
    else:
        from joblib import Parallel, delayed

        from drumsweep import compilation

        compilation.warm_up()
        counts = range(args.counts[0], args.counts[1] + 1)
        tasks = [(mu, mu_w, n, seed) for mu in args.frictions for mu_w in args.wall_frictions for n in counts
                 for seed in range(1, args.seeds + 1)]
        tasks.sort(key=lambda task: -task[2])  # the longest runs first: the pool ends together
        began = time.perf_counter()
        chunks = Parallel(n_jobs=args.jobs, verbose=5)(delayed(one_run)(*task, args.t_max) for task in tasks)
        print(f"{len(tasks)} runs of {args.t_max:g} s in {time.perf_counter() - began:.0f} s wall time")
        data = pd.DataFrame([row for chunk in chunks for row in chunk])
        args.data.parent.mkdir(parents=True, exist_ok=True)
        data.to_csv(args.data, index=False)
        print(f"data: {args.data}")
    summary = table(data)
    print_table(defaults(summary))
    print_rule_sensitivity(summary)
    figure(data, defaults(summary), args.figure)


if __name__ == "__main__":
    main()
