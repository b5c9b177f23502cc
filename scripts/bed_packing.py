"""The packing fraction behind ``particles.fill``: settled fill against requested fill.

    python scripts/bed_packing.py [--sizes]

Beds of rotating spheres (mu = mu_w = 0.5, d = 1 cm, the default contact) are placed on the
hexagonal lattice for fills 0.1 ... 0.7 in drums of D/d = 20 and 40 and settled with the drum
at rest (``engine.start_state``, time.settle_time = 0.5 s); ``bed.settled_fill`` measures the
fill they occupy.  N = fill x ``scene.BED_PACKING_FRACTION`` x (D/d)^2, so the packing
fraction that would make the settled fill equal to the requested one is
BED_PACKING_FRACTION x requested / settled.  With ``--sizes`` the same for diameters uniform
in [0.8, 1.2] cm (``particles.size_distribution``, seed 1) at D/d = 40, where N = fill x
BED_PACKING_FRACTION x (D/d)^2 / <(d_i/d)^2>.  docs/beds.md quotes both tables.
"""
from __future__ import annotations

import statistics
import sys

from drumsweep import bed, engine
from drumsweep.config import Contact, Drum, Particles, Scene, SizeDistribution, Time
from drumsweep.scene import BED_PACKING_FRACTION, SceneError, resolve


def main() -> None:
    sizes = SizeDistribution(kind="uniform", spread=0.2, seed=1) if "--sizes" in sys.argv[1:] else None
    ratios = (40,) if sizes else (20, 40)
    fills = (0.1, 0.2, 0.3, 0.4, 0.5, 0.6) + (() if sizes else (0.7,))
    implied = []
    print("| D/d | requested fill | N | settled fill | implied packing fraction |")
    print("|---|---|---|---|---|")
    for ratio in ratios:
        for fill in fills:
            try:
                scene = resolve(Scene(drum=Drum(diameter=0.01 * ratio, omega=0.0),
                                      particles=Particles(fill=fill, diameter=0.01, rotating=True,
                                                          size_distribution=sizes),
                                      contact=Contact(friction=0.5, wall_friction=0.5),
                                      time=Time(end=0.01, sample_interval=0.01, settle_time=0.5)))
            except SceneError as err:
                print(f"| {ratio} | {fill:g} | refused: {err} | | |")
                continue
            pos, _, _ = engine.start_state(scene)
            settled = bed.settled_fill(pos, scene.radius, scene.drum_radius)
            phi = BED_PACKING_FRACTION * fill / settled  # (N pi <r^2> = phi fill pi R^2 either way)
            implied.append(phi)
            print(f"| {ratio} | {fill:g} | {scene.count} | {settled:.4f} | {phi:.4f} |", flush=True)
    print(f"\nimplied packing fraction: median {statistics.median(implied):.4f}, "
          f"range {min(implied):.4f} - {max(implied):.4f} (BED_PACKING_FRACTION = {BED_PACKING_FRACTION})")


if __name__ == "__main__":
    main()
