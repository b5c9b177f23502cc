"""Forms of motion of one bed as Omega rises, against Mellmann's (2001) Froude ranges.

    python scripts/bed_forms.py

D = 0.2 m, d = 5 mm (D/d = 40), fill 0.3 (N = 413), rotating spheres, mu = mu_w = 0.5, the
default contact, 5 s per run sampled every 0.01 s; Omega from the Froude numbers below.
Prints one Markdown row per run with the bed columns (``drumsweep.bed``).  docs/beds.md
quotes its output; tests/test_beds.py runs four of these points (slow).
"""
from __future__ import annotations

import math

from drumsweep.config import Contact, Drum, Particles, Scene, Time
from drumsweep.engine import run_scene
from drumsweep.scene import resolve

FROUDE = (0.001, 0.01, 0.03, 0.1, 0.3, 1.0, 2.0)


def bed(froude: float) -> Scene:
    omega = math.sqrt(froude * 9.81 / 0.1)
    return Scene(drum=Drum(diameter=0.2, omega=omega), particles=Particles(fill=0.3, diameter=0.005, rotating=True),
                 contact=Contact(friction=0.5, wall_friction=0.5), time=Time(end=5.0, sample_interval=0.01))


def main() -> None:
    columns = ("form_of_motion", "dynamic_angle_deg", "centrifuged_fraction", "flight_fraction", "wall_speed_ratio",
               "flowing_fraction", "resting_fraction")
    print("| Fr | Omega [rad/s] | N | " + " | ".join(columns) + " |")
    print("|---" * (len(columns) + 3) + "|")
    for froude in FROUDE:
        scene = resolve(bed(froude))
        out = run_scene(scene, keep_trajectory=False).outcome
        cells = [out[c] if isinstance(out[c], str) else f"{out[c]:.3g}" for c in columns]
        print(f"| {froude:g} | {scene.omega:.3f} | {scene.count} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
