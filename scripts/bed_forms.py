"""Forms of motion of four beds as Omega rises, against Mellmann's (2001) Froude ranges, and
the measures behind each threshold of ``drumsweep.bed``.

    python scripts/bed_forms.py            # every bed, 2 processes
    python scripts/bed_forms.py --jobs 1 --beds 40

Beds (rotating spheres, mu = mu_w = 0.5, the default contact, 5 s per run sampled every 0.01 s;
Omega from the Froude numbers below; each bed also once with mu = 0 at Fr = 0.09):

    40  D = 0.2 m,  d = 5 mm,   D/d = 40, fill 0.3 (N = 413)
    20s D = 5 cm,   d = 2.5 mm, D/d = 20, fill 0.4 (N = 138)
    20  D = 0.1 m,  d = 5 mm,   D/d = 20, fill 0.5 (N = 172)
    60  D = 0.3 m,  d = 5 mm,   D/d = 60, fill 0.2 (N = 619)

Prints one Markdown row per run with the bed columns and three diagnostics the columns do not
hold: the longest free flight of the window in sqrt(D/g), the fraction of particle-samples
that touch nothing at every sample of 0.1 s (the flights of bed criteria 3) and the form
criteria 3 gave (that measure against 0.05, the flowing fraction against 0.3).  Then, per
threshold, the measured values on either side of it.  docs/beds.md quotes the output;
tests/test_beds.py runs some of these points (slow).
"""
from __future__ import annotations

import argparse
import math

import numpy as np

from drumsweep import bed, engine
from drumsweep.config import Contact, Drum, Particles, Scene, Time
from drumsweep.outcome import OutcomeRecorder
from drumsweep.scene import resolve

FROUDE = (0.001, 0.01, 0.03, 0.1, 0.3, 1.0, 2.0)
#: The frictionless variant of each bed: mu = 0 between the particles, at this Froude number.
FRICTIONLESS_FROUDE = 0.09
#: name -> (D [m], d [m], fill)
BEDS = {"40": (0.2, 0.005, 0.3), "20s": (0.05, 0.0025, 0.4), "20": (0.1, 0.005, 0.5), "60": (0.3, 0.005, 0.2)}
#: Mellmann's (2001) Froude range of each form.
MELLMANN = {"slipping": "0 - 1e-4", "slumping": "1e-5 - 1e-3", "rolling": "1e-4 - 1e-2", "cascading": "1e-3 - 0.1",
            "cataracting": "0.1 - 1", "centrifuging": ">= 1"}
#: The flights of bed criteria 3: no contact at every sample of this long [s], and its thresholds.
OLD_FLIGHT_TIME, OLD_CATARACT, OLD_CASCADE = 0.1, 0.05, 0.3


def bed_scene(name: str, froude: float, friction: float = 0.5) -> Scene:
    diameter, d, fill = BEDS[name]
    omega = math.sqrt(froude * 9.81 / (0.5 * diameter))
    return Scene(drum=Drum(diameter=diameter, omega=omega), particles=Particles(fill=fill, diameter=d, rotating=True),
                 contact=Contact(friction=friction, wall_friction=0.5), time=Time(end=5.0, sample_interval=0.01))


class Diagnostics:
    """The longest free flight of the window and the flights of criteria 3, from a run's chunks."""

    def __init__(self, scene):
        self.scene = scene
        self.radius = np.asarray(scene.particle_radii)
        n = self.radius.size
        self.run = np.zeros(n, dtype=np.int64)  # intervals of the current free flight
        self.old_run = np.zeros(n, dtype=np.int64)  # samples touching nothing so far
        self.last = None
        self.longest = 0
        self.old_counted = self.window_samples = 0
        self.old_samples = math.ceil(OLD_FLIGHT_TIME / scene.sample_interval) + 1

    def add(self, chunk) -> None:
        scene = self.scene
        time = chunk.step * scene.dt
        flying = bed.airborne(chunk.pos, chunk.contacts, scene.drum_radius, self.radius, scene.free_flight_gap)
        before = None if self.last is None else self.last[:2]
        dt = np.diff(time, prepend=time[0] if self.last is None else self.last[2])
        flights = bed.ballistic(flying, chunk.vel, dt, scene.gravity, before)
        self.last = (flying[-1].copy(), chunk.vel[-1].copy(), float(time[-1]))
        inside = time >= 0.5 * scene.end_time - 1e-12
        for sample in range(time.size):
            self.run = np.where(flights[sample], self.run + 1, 0)
            self.old_run = np.where(flying[sample], self.old_run + 1, 0)
            if inside[sample]:
                self.longest = max(self.longest, int(self.run.max()))
                self.old_counted += int(np.count_nonzero(self.old_run >= self.old_samples))
                self.window_samples += self.radius.size

    def values(self) -> dict:
        scale = math.sqrt(self.scene.drum_diameter / self.scene.gravity)
        return {"longest_flight": self.longest * self.scene.sample_interval / scale,
                "old_flight": self.old_counted / self.window_samples if self.window_samples else math.nan}


def run(name: str, froude: float, friction: float) -> dict:
    """One bed run's outcome with the diagnostics (the outcome is ``engine.run_scene``'s but the wall time)."""
    scene = resolve(bed_scene(name, froude, friction))
    pos, vel, spin = engine.start_state(scene)
    params, iparams = engine.kernel_parameters(scene)
    recorder, diagnostics = OutcomeRecorder(scene), Diagnostics(scene)

    def on_chunk(chunk, first):
        recorder.add(chunk)
        diagnostics.add(chunk)

    work, summary = engine.run_kernel(pos, vel, spin, params, iparams, engine.contact_laws(scene),
                                      engine.particle_sizes(scene), on_chunk, engine.ring_capacity(scene),
                                      engine.chunk_samples(scene))
    out = recorder.outcome(summary, engine.final_window(work, summary), 0.0)
    out.update(diagnostics.values(), bed=name, friction=friction, omega=scene.omega, froude=froude)
    old_form = "centrifuging" if out["centrifuged_fraction"] >= bed.CENTRIFUGED_FRACTION else (
        "cataracting" if out["old_flight"] >= OLD_CATARACT else "slipping" if out["wall_speed_ratio"] < 0.5 else
        "slumping" if out["resting_fraction"] >= bed.SLUMP_RESTING_FRACTION else
        "cascading" if out["flowing_fraction"] >= OLD_CASCADE else "rolling")
    out["old_form"] = old_form
    return out


COLUMNS = ("form_of_motion", "dynamic_angle_deg", "thrown_fraction", "flight_fraction", "longest_flight",
           "old_flight", "wall_speed_ratio", "bulk_rotation_ratio", "flowing_fraction", "flowing_layer_d",
           "resting_fraction", "old_form")
HEADER = ("form", "dynamic angle [deg]", "thrown", "flight", "longest flight [sqrt(D/g)]",
          "touching nothing 0.1 s (criteria 3)", "wall speed ratio", "bulk rotation", "flowing", "layer [d]",
          "resting", "form by criteria 3")


def cell(value) -> str:
    if isinstance(value, str):
        return value
    return "-" if math.isnan(value) else f"{value:.3g}"


def side(rows: list[dict], key: str, below: bool) -> str:
    values = [row[key] for row in rows]
    return f"{(max if below else min)(values):.3g}" if values else "-"


def thresholds(rows: list[dict]) -> None:
    """The measures on either side of each threshold, over every bed."""
    frictionless = [r for r in rows if r["friction"] == 0.0]
    others = [r for r in rows if r["friction"] != 0.0 and r["form_of_motion"] != "centrifuging"]
    slow = [r for r in others if r["froude"] <= 0.1]
    fast = [r for r in others if r["froude"] >= 0.3]
    print()
    print("| threshold | below it | above it |")
    print("|---|---|---|")
    print(f"| bulk rotation {bed.SLIP_ROTATION_RATIO:g} (slipping) | mu = 0 beds: at most "
          f"{max(abs(r['bulk_rotation_ratio']) for r in frictionless):.3g} | mu = 0.5 beds: at least "
          f"{side(others, 'bulk_rotation_ratio', False)} |")
    print(f"| resting {bed.SLIP_RESTING_FRACTION:g} (slipping) | mu = 0.5 beds: at most "
          f"{side(others, 'resting_fraction', True)} | mu = 0 beds: at least "
          f"{side(frictionless, 'resting_fraction', False)} |")
    print(f"| longest flight {bed.FLIGHT_TIME_FACTOR:g} sqrt(D/g) (a throw) | Fr <= 0.1: at most "
          f"{side(slow, 'longest_flight', True)} | Fr >= 0.3: at least {side(fast, 'longest_flight', False)} |")
    print(f"| thrown {bed.CATARACT_THROWN_FRACTION:g} (cataracting) | Fr <= 0.1: at most "
          f"{side(slow, 'thrown_fraction', True)} | Fr >= 0.3: at least {side(fast, 'thrown_fraction', False)} |")
    for name in BEDS:
        layers = ", ".join(f"{r['froude']:g}: {r['flowing_layer_d']:.2f}" for r in others if r["bed"] == name)
        print(f"| layer {bed.CASCADE_LAYER_DIAMETERS:g} d (cascading), bed {name} | Fr: layer [d] {layers} | |")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--jobs", type=int, default=2, help="processes (joblib)")
    parser.add_argument("--beds", nargs="*", default=list(BEDS), choices=list(BEDS))
    args = parser.parse_args()
    points = [(name, froude, 0.5) for name in args.beds for froude in FROUDE]
    points += [(name, FRICTIONLESS_FROUDE, 0.0) for name in args.beds]
    if args.jobs > 1:
        from joblib import Parallel, delayed

        rows = Parallel(n_jobs=args.jobs)(delayed(run)(*point) for point in points)
    else:
        rows = [run(*point) for point in points]
    print("| bed | mu | Fr | Omega [rad/s] | N | " + " | ".join(HEADER) + " | Mellmann's Fr range of the form |")
    print("|---" * (len(HEADER) + 6) + "|")
    for row in rows:
        cells = [cell(row[c]) for c in COLUMNS]
        print(f"| {row['bed']} | {row['friction']:g} | {row['froude']:g} | {row['omega']:.3f} | {row['count']} | "
              + " | ".join(cells) + f" | {MELLMANN.get(row['form_of_motion'], '-')} |", flush=True)
    thresholds(rows)


if __name__ == "__main__":
    main()
