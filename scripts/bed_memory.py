"""Memory and disk of one large bed: N = 5000, 5 s.

    python scripts/bed_memory.py

D/d = 139 (D = 1.39 m, d = 1 cm), fill 0.3 (N = 5000), rotating spheres, mu = mu_w = 0.5,
Fr = 0.03, time.end = 5 s sampled every 0.025 s.  Prints the size of the run's chunk of samples
and of the centrifugal state's first ring (``engine.chunk_samples``, ``engine.ring_capacity``),
the process's peak resident memory
(``resource.getrusage``), the wall time, and the size of the run file encoded as a sweep
stores it (``store.encode_run`` at the default sweep stride, 0.05 s) and with every sample.
docs/beds.md quotes its output.
"""
from __future__ import annotations

import math
import resource
import time

from drumsweep import engine, store
from drumsweep.config import Config, Contact, Drum, Particles, Scene, Time
from drumsweep.scene import resolve
from drumsweep.search import trajectory_stride


def main() -> None:
    diameter = 1.39
    omega = math.sqrt(0.03 * 9.81 / (diameter / 2))
    scene_config = Scene(drum=Drum(diameter=diameter, omega=omega),
                         particles=Particles(fill=0.3, diameter=0.01, rotating=True),
                         contact=Contact(friction=0.5, wall_friction=0.5),
                         time=Time(end=5.0, sample_interval=0.025))
    scene = resolve(scene_config)
    chunk, ring = engine.chunk_samples(scene), engine.ring_capacity(scene)
    per_particle, per_sample = engine.CHUNK_BYTES_PER_SAMPLE
    print(f"N = {scene.count}, dt = {scene.dt:.3g} s, {scene.n_steps} steps; a chunk of {chunk} samples "
          f"({chunk * (scene.count * per_particle + per_sample) / 1e6:.1f} MB), a ring of {ring} samples "
          f"({ring * scene.count * 16 / 1e6:.1f} MB)", flush=True)
    began = time.perf_counter()
    result = engine.run_scene(scene)
    wall = time.perf_counter() - began
    peak = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    out = result.outcome
    print(f"status {out['status']}, form {out['form_of_motion']}, {out['simulated_time_s']:.2f} s simulated in "
          f"{wall:.0f} s ({out['wall_time_s']:.0f} s in the kernel: "
          f"{1e9 * out['wall_time_s'] / (out['steps'] * scene.count):.1f} ns per particle-step)")
    print(f"peak resident memory {peak:.0f} MB")
    stride = trajectory_stride(Config(scene=scene_config, sweep={"kind": "grid", "seed": [1]}))
    for label, every in ((f"sweep default (every {stride} samples)", stride), ("every sample", 1)):
        size = len(store.encode_run(result, every))
        print(f"run file, {label}: {size / 1e6:.1f} MB")


if __name__ == "__main__":
    main()
