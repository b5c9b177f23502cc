"""The spin-up protocol against LAMMPS: N rotating particles on one shared placement.

    python scripts/lammps_crosscheck.py --protocols     # the table; --write-docs puts it in docs/lammps-crosscheck.md

One drum (D/d = 10, mu_w = 0.5, mu = 0.25, Omega = 50 rad/s, the paper's contact law), N
particles placed and settled by drumsweep from seed 1 (``engine.start_state``): that state is
the start of both codes.  Each runs two drives, the drum switched on at Omega (impulsive) and
spun up from rest over ``SPIN_UP_TIME`` (a LAMMPS wall region turned through the ramp's angle,
``region ... rotate v_theta``), then ``OBSERVE`` seconds at Omega.  The same function reads
both trajectories: the particles' unwrapped angles, whether each is on the wall (gap at most
``outcome.wall_gap_tolerance``), the drum's angle, and ``kernels.replay_states`` gives the
state at the end (the ring criterion) and the mean orbit rate over the last window.  The two
codes must agree run by run on the final state: they share the placement and the laws, and
differ only in round-off and in when a wall's speed is taken within a step, which matters
where a run is close to its threshold.
"""
from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from .. import engine
from .. import kernels as k
from ..config import Scene, scene_with
from ..outcome import profile
from ..scene import ResolvedScene, resolve
from .lammps import (
    PAPER,
    lammps_atoms,
    lammps_dump,
    lammps_header,
    run_lammps,
    turning_drum,
)
from .markdown import with_block

#: The drum, its particles and their laws (the paper's), and the drive.
OMEGA = 50.0
SPIN_UP_TIME = 5.0
OBSERVE = 15.0
COUNTS = (6, 8, 9, 10, 11, 12, 13, 14, 16)
SEED = 1
SCENE = {"drum.omega": OMEGA, "particles.rotating": True, "contact.wall_friction": 0.5, "contact.friction": 0.25,
         "outcome.early_stop": False, "outcome.max_end_factor": 1.0, "seed": SEED}


@dataclass(frozen=True)
class Reading:
    """The end of one run read as ``kernels.replay_states`` reads it."""

    state: str
    orbit_rate: float  # mean orbital advance / drum turn over the last window


def protocol_scene(count: int, spin_up: bool) -> ResolvedScene:
    changes = {**SCENE, "particles.count": count, "time.end": OBSERVE}
    if spin_up:
        changes.update({"drum.spin_up_time": SPIN_UP_TIME, "time.end": SPIN_UP_TIME + OBSERVE})
    return resolve(scene_with(Scene(), changes))


def read(scene: ResolvedScene, time: np.ndarray, x: np.ndarray, y: np.ndarray) -> Reading:
    """The final state and orbit rate of sampled positions (S, N) of ``scene``'s run."""
    phi = np.unwrap(np.arctan2(x, -y), axis=0)
    on_wall = scene.drum_radius - scene.radius - np.hypot(x, y) <= scene.wall_gap_tolerance
    drum = k.drum_angles(np.ascontiguousarray(time), profile(scene))
    states, _, rates = k.replay_states(np.ascontiguousarray(phi), drum, np.ascontiguousarray(on_wall),
                                       2 * math.pi * scene.window_revolutions, 2 * math.pi * scene.hold_revolutions,
                                       scene.min_orbit_rate, scene.drift_tolerance)
    return Reading(k.STATE_NAMES[int(states[-1])], float(rates[-1]))


def drumsweep_run(scene: ResolvedScene, start) -> Reading:
    run = engine.simulate(scene, *start)
    t = run.trajectory
    return read(scene, t.time, t.position[..., 0], t.position[..., 1])


def lammps_run(scene: ResolvedScene, start, executable: str) -> Reading:
    """The same run in LAMMPS: the wall region turned through drumsweep's angle of the drum."""
    pos, vel, spin = start
    first = scene.steps_per_sample
    ramp = scene.spin_up_time
    # the region's velocity is its angle's difference from the previous step (see lammps.drum_lammps)
    if ramp > 0:
        accel = scene.omega / ramp
        theta = (f"variable te equal (step-{first - 1})*dt\n"
                 f"variable theta equal (v_te<{ramp:.17g})*0.5*{accel:.17g}*v_te^2"
                 f"+(v_te>={ramp:.17g})*(0.5*{accel:.17g}*{ramp:.17g}^2+{scene.omega:.17g}*(v_te-{ramp:.17g}))\n")
    else:
        theta = f"variable theta equal {scene.omega:.17g}*(step-{first - 1})*dt\n"
    script = (lammps_header(1.2 * scene.drum_radius, scene.dt) + lammps_atoms(scene, pos, vel, spin)
              + turning_drum(PAPER, scene, first, theta) + lammps_dump(scene.steps_per_sample, scene.n_steps))
    data = run_lammps(script, executable)
    return read(scene, (data["step"] - first) * scene.dt, data["x"], data["y"])


@dataclass(frozen=True)
class Row:
    count: int
    drive: str
    drumsweep: Reading
    lammps: Reading

    @property
    def agree(self) -> bool:
        return self.drumsweep.state == self.lammps.state


def compare(executable: str, counts: Sequence[int] = COUNTS) -> list[Row]:
    """Both drives of every N, in both codes, from drumsweep's settled placement of seed ``SEED``."""
    rows = []
    for count in counts:
        for drive, spin_up in (("impulsive", False), ("spin_up", True)):
            scene = protocol_scene(count, spin_up)
            start = engine.start_state(scene)
            rows.append(Row(count, drive, drumsweep_run(scene, start), lammps_run(scene, start, executable)))
    return rows


def critical(rows: Sequence[Row], drive: str, code: str) -> int | None:
    """The smallest N of the table whose run of ``drive`` ends centrifugal in ``code`` (one placement)."""
    found = [row.count for row in rows if row.drive == drive and getattr(row, code).state == "centrifugal"]
    return min(found) if found else None


def table(rows: Sequence[Row]) -> str:
    lines = ["| N | drive | drumsweep: state | orbit rate | LAMMPS: state | orbit rate | agree |",
             "|---|---|---|---|---|---|---|"]
    for row in rows:
        lines.append(f"| {row.count} | {row.drive} | {row.drumsweep.state} | {row.drumsweep.orbit_rate:.3f} | "
                     f"{row.lammps.state} | {row.lammps.orbit_rate:.3f} | {'yes' if row.agree else '**no**'} |")
    for drive in ("impulsive", "spin_up"):
        lines.append(f"\nSmallest centrifugal N ({drive}, one placement): drumsweep "
                     f"{critical(rows, drive, 'drumsweep')}, LAMMPS {critical(rows, drive, 'lammps')}.")
    return "\n".join(lines) + "\n"


#: The generated block of docs/lammps-crosscheck.md that holds this comparison (the laws'
#: rewrite of that page keeps it).
BLOCK = "drive protocol"
SOURCE = "python scripts/lammps_crosscheck.py --protocols --write-docs"


def section(rows: Sequence[Row], stamp: str) -> str:
    """The page's section on the drive protocol: what was run, the table, the agreement."""
    agreed = sum(row.agree for row in rows)
    counts = ", ".join(str(c) for c in dict.fromkeys(row.count for row in rows))
    return (f"## The drive protocol\n\n{stamp}\n\n"
            f"The same drum in both codes, D/d = 10, mu_w = 0.5, mu = 0.25, Omega = {OMEGA:g} rad/s, the paper's "
            f"law, N = {counts} rotating particles placed and settled by drumsweep from seed {SEED}: that settled "
            f"pile is the start of both codes.  Each N runs twice, the drum switched on at Omega (impulsive) and "
            f"spun up from rest over {SPIN_UP_TIME:g} s (in LAMMPS the wall region turned through the ramp's "
            f"angle), then {OBSERVE:g} s at Omega; one function reads both trajectories with "
            f"`kernels.replay_states` (the ring criterion) and the mean orbit rate of the last window "
            f"(docstring of `drumsweep/bench/lammps_protocols.py`).  {agreed} of {len(rows)} runs end in the "
            f"same state.  One placement is one sample of the N_c statistics: where a run lies near its "
            f"threshold the codes' round-off is enough to tip it.\n\n{table(rows)}")


def write_section(doc, rows: Sequence[Row], stamp: str) -> None:
    """Put :func:`section` into ``doc`` (a Path), replacing its block or appending it."""
    doc.write_text(with_block(doc.read_text(), BLOCK, SOURCE, section(rows, stamp)))
