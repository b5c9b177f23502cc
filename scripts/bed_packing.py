"""The packing fraction behind ``particles.fill``: settled fill against requested fill.

    python scripts/bed_packing.py

Beds of rotating spheres (mu = mu_w = 0.5, d = 1 cm, the default contact) are placed on the
hexagonal lattice for fills 0.1 ... 0.7 in drums of D/d = 20 and 40 and settled with the drum
at rest (``engine.start_state``, time.settle_time = 0.5 s); ``bed.settled_fill`` measures the
fill they occupy.  N = fill x ``scene.BED_PACKING_FRACTION`` x (D/d)^2, so the packing
fraction that would make the settled fill equal to the requested one is
BED_PACKING_FRACTION x requested / settled.  docs/beds.md quotes this table.
"""
from __future__ import annotations

import statistics

from drumsweep import bed, engine
from drumsweep.config import Contact, Drum, Particles, Scene, Time
from drumsweep.scene import BED_PACKING_FRACTION, resolve


def main() -> None:
    implied = []
    print("| D/d | requested fill | N | settled fill | implied packing fraction |")
    print("|---|---|---|---|---|")
    for ratio in (20, 40):
        for fill in (0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7):
            scene = resolve(Scene(drum=Drum(diameter=0.01 * ratio, omega=0.0),
                                  particles=Particles(fill=fill, diameter=0.01, rotating=True),
                                  contact=Contact(friction=0.5, wall_friction=0.5),
                                  time=Time(end=0.01, sample_interval=0.01, settle_time=0.5)))
            pos, _, _ = engine.start_state(scene)
            settled = bed.settled_fill(pos, scene.radius, scene.drum_radius)
            phi = BED_PACKING_FRACTION * fill / settled
            implied.append(phi)
            print(f"| {ratio} | {fill:g} | {scene.count} | {settled:.4f} | {phi:.4f} |", flush=True)
    print(f"\nimplied packing fraction: median {statistics.median(implied):.4f}, "
          f"range {min(implied):.4f} - {max(implied):.4f} (BED_PACKING_FRACTION = {BED_PACKING_FRACTION})")


if __name__ == "__main__":
    main()
