"""Cost per particle-step of beds, N = 100 ... 5000, and the neighbour-search crossover.

    python scripts/bench_beds.py [--quick]

Beds of rotating spheres (d = 1 cm, mu = mu_w = 0.5, fill 0.3, Fr = 0.03) in drums sized so
that the fill gives N, placed and settled (0.1 s at rest), then ``kernels.advance_many`` is
timed from the settled state for a fixed number of steps with the drum turning, by both
neighbour searches (the all-pairs one only up to N = 2000), in CPU time (``time.process_time``:
the machine is shared), best of three.  Prints ns per particle-step, the scaling exponent of
the cell list's cost (least squares over N in log-log: 0 is O(N) per step), and the cost ratio
of N = 5000 to N = 500.  docs/beds.md quotes its output.
"""
from __future__ import annotations

import math
import sys
import time

import numpy as np

from drumsweep import engine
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


def ns_per_particle_step(scene, state, cells: bool, steps: int, repeats: int = 3) -> float:
    params, _ = engine.kernel_parameters(scene)
    best = math.inf
    for _ in range(repeats):
        pos, vel, spin = (a.copy() for a in state)
        force, torque, wall_normal, contacts, pairs, n_pairs, reference, grid = k.contact_workspace(
            pos, scene.radius, scene.drum_radius, cells, 1.0)
        laws, history = engine.contact_laws(scene), k.contact_history(scene.count, 1.0)
        k.many_forces(pos, vel, spin, force, torque, wall_normal, contacts, pairs, n_pairs, params, False,
                      scene.wall_speed, scene.gravity * scene.mass, scene.omega, laws, history, k.MONODISPERSE)
        began = time.process_time()
        k.advance_many(pos, vel, spin, force, torque, wall_normal, contacts, pairs, n_pairs, reference, grid,
                       params, True, False, 0, steps, laws, history, k.MONODISPERSE)
        best = min(best, time.process_time() - began)
    return 1e9 * best / (steps * scene.count)


def main() -> None:
    quick = "--quick" in sys.argv
    counts = (100, 300, 1000, 2000) if quick else (50, 100, 200, 500, 1000, 2000, 5000)
    engine.warm_up()
    rows = []
    print("| N | D/d | cell list [ns/particle-step] | all pairs [ns/particle-step] |")
    print("|---|---|---|---|")
    for count in counts:
        scene = bed_scene(count)
        state = engine.start_state(scene)
        steps = max(200, int(2e6 / scene.count)) if quick else max(500, int(1e7 / scene.count))
        cells = ns_per_particle_step(scene, state, True, steps)
        pairs = ns_per_particle_step(scene, state, False, steps) if scene.count <= 2000 else math.nan
        rows.append((scene.count, cells, pairs))
        print(f"| {scene.count} | {2 * scene.drum_radius / 0.01:.0f} | {cells:.1f} | {pairs:.1f} |", flush=True)
    n = np.array([r[0] for r in rows], float)
    cost = np.array([r[1] for r in rows])
    slope = np.polyfit(np.log(n), np.log(cost), 1)[0]
    print(f"\ncell list: ns per particle-step ~ N^{slope:.3f}")
    by_n = {r[0]: r[1] for r in rows}
    near = lambda target: min(by_n, key=lambda m: abs(m - target))  # noqa: E731
    print(f"N = {near(5000)} / N = {near(500)}: {by_n[near(5000)] / by_n[near(500)]:.2f}x; "
          f"N = {near(2000)}: {by_n[near(2000)]:.1f} ns per particle-step (target <= 80)")
    faster = [r[0] for r in rows if not math.isnan(r[2]) and r[1] < r[2]]
    print(f"the cell list is faster from N = {min(faster) if faster else 'never'} on (of the N measured)")


if __name__ == "__main__":
    main()
