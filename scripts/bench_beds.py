"""Cost per particle-step of beds, N = 50 ... 5000, and the neighbour-search crossover.

    python scripts/bench_beds.py [--quick] [--repeats K]

Beds of rotating spheres (d = 1 cm, mu = mu_w = 0.5, fill 0.3, Fr = 0.03) in drums sized so
that the fill gives N, placed and settled (0.1 s at rest), then ``kernels.advance_many`` is
timed from the settled state for a fixed number of steps with the drum turning, by both
neighbour searches (the all-pairs one only up to N = 2000), in CPU time
(``time.process_time``), K times each (default 7): K rounds over every N and both searches
in turn, so that a slow spell of the machine (they last tens of seconds here) hits every N
alike.  The machine is shared, and another tenant's load only ever adds time, so the cost of
the code is the fastest of the K (``min``); the median says how much the machine added.
Prints both, the scaling exponent of the fastest cell-list cost (least squares over N in
log-log: 0 is O(N) per step) and its ratio of N = 5000 to N = 500, and the load average
before and after.  docs/beds.md quotes its output.
"""
from __future__ import annotations

import argparse
import math
import os
import time

import numpy as np

from drumsweep import compilation, engine
from drumsweep import kernels as k
from drumsweep.config import Contact, Drum, Particles, Scene, Time
from drumsweep.scene import BED_PACKING_FRACTION, resolve

FILL = 0.3
FROUDE = 0.03


def bed_scene(count: int):
    ratio = math.sqrt(count / (FILL * BED_PACKING_FRACTION))
    diameter = 0.01 * ratio
    omega = math.sqrt(FROUDE * 9.81 / (diameter / 2))
    return resolve(Scene(drum=Drum(diameter=diameter, omega=omega),
                         particles=Particles(fill=FILL, diameter=0.01, rotating=True),
                         contact=Contact(friction=0.5, wall_friction=0.5),
                         time=Time(end=0.1, sample_interval=0.01, settle_time=0.1)))


def settled_bed(scene, state, cells: bool):
    """The bed at ``state`` with its start's forces (``kernels.start_many``): (params, laws,
    pos, vel, spin, workspace, number of listed pairs), by the cell list or all pairs."""
    params, iparams = engine.kernel_parameters(scene)
    iparams[k.I_CELL_LIST] = int(cells)
    laws = engine.contact_laws(scene)
    pos, vel, spin = (a.copy() for a in state)
    w = engine.contact_workspace(pos, params, iparams)
    n_pairs, _ = k.start_many(pos, vel, spin, params, iparams, False, laws, k.MONODISPERSE, w)
    return params, laws, pos, vel, spin, w, n_pairs


def ns_per_particle_step(scene, state, cells: bool, steps: int) -> float:
    """CPU time of ``steps`` steps of ``advance_many`` from ``state``, in ns per particle-step."""
    params, laws, pos, vel, spin, w, n_pairs = settled_bed(scene, state, cells)
    began = time.process_time()
    k.advance_many(pos, vel, spin, w.force, w.torque, w.wall_normal, w.contacts, w.pairs, n_pairs, w.reference,
                   w.grid, params, True, False, 0, steps, laws, w.history, k.MONODISPERSE)
    return 1e9 * (time.process_time() - began) / (steps * scene.count)


def contacts_per_particle(scene, state) -> tuple[float, float, float]:
    """Listed pairs, touching pairs and wall contacts per particle of the settled bed."""
    *_, w, n_pairs = settled_bed(scene, state, True)
    on_wall = int(np.count_nonzero(w.wall_normal > 0.0))
    touching = (int(w.contacts.sum()) - on_wall) / 2
    return n_pairs / scene.count, touching / scene.count, on_wall / scene.count


def load_average() -> str:
    return " ".join(f"{x:.2f}" for x in os.getloadavg())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="N = 100 ... 2000, shorter runs")
    parser.add_argument("--repeats", type=int, default=7, help="timings of each search per N (default 7)")
    args = parser.parse_args()
    counts = (100, 300, 1000, 2000) if args.quick else (50, 100, 200, 500, 1000, 2000, 5000)
    compilation.warm_up()
    print(f"load average before: {load_average()}")
    beds = []
    for count in counts:
        scene = bed_scene(count)
        beds.append((scene, engine.start_state(scene), max(200, int((5e5 if args.quick else 3e6) / scene.count))))
    cells = {scene.count: [] for scene, _, _ in beds}
    pairs = {scene.count: [] for scene, _, _ in beds}
    for _ in range(args.repeats):  # round robin over N: a slow spell of the machine hits every N alike
        for scene, state, steps in beds:
            cells[scene.count].append(ns_per_particle_step(scene, state, True, steps))
            if scene.count <= 2000:
                pairs[scene.count].append(ns_per_particle_step(scene, state, False, steps))
    rows = []
    print("| N | D/d | cell list, min [ns/particle-step] | median | all pairs, min | median | "
          "listed pairs / particle | touching pairs / particle | on the wall |")
    print("|---|---|---|---|---|---|---|---|---|")
    for scene, state, _ in beds:
        c, p = cells[scene.count], pairs[scene.count]
        row = (scene.count, min(c), float(np.median(c)), min(p) if p else math.nan,
               float(np.median(p)) if p else math.nan)
        rows.append(row)
        listed, touching, on_wall = contacts_per_particle(scene, state)
        print(f"| {row[0]} | {2 * scene.drum_radius / 0.01:.0f} | {row[1]:.1f} | {row[2]:.1f} | {row[3]:.1f} | "
              f"{row[4]:.1f} | {listed:.2f} | {touching:.2f} | {on_wall:.3f} |")
    print(f"load average after: {load_average()}")
    n = np.array([r[0] for r in rows], float)
    cost = np.array([r[1] for r in rows])
    slope = np.polyfit(np.log(n), np.log(cost), 1)[0]
    print(f"\ncell list, fastest of {args.repeats}: ns per particle-step ~ N^{slope:.3f}")
    fastest = {r[0]: r[1] for r in rows}
    median = {r[0]: r[2] for r in rows}
    near = lambda target: min(fastest, key=lambda m: abs(m - target))  # noqa: E731
    print(f"N = {near(5000)} / N = {near(500)}: {fastest[near(5000)] / fastest[near(500)]:.2f}x (target <= 1.5x); "
          f"N = {near(2000)}: {fastest[near(2000)]:.1f} ns per particle-step, median {median[near(2000)]:.1f} "
          f"(target <= 80)")
    faster = [r[0] for r in rows if not math.isnan(r[3]) and r[1] < r[3]]
    print(f"the cell list is faster from N = {min(faster) if faster else 'never'} on (of the N measured)")


if __name__ == "__main__":
    main()
