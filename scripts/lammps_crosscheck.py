"""Cross-check drumsweep's DEM against LAMMPS, an independent code, scene by scene.

For each scene the same physics is run twice: by drumsweep through its public API and by
LAMMPS (``lmp``, GRANULAR package; 2D: ``dimension 2``, ``fix enforce2d``) from an input
file this script writes into a temporary folder.  The same function then measures both
trajectories, and a table says, per quantity: closed form (where there is one), drumsweep,
LAMMPS, their difference and the tolerance it must stay within.

    python scripts/lammps_crosscheck.py                    # all scenes, print the tables
    python scripts/lammps_crosscheck.py --scenes a,b       # the two pair collisions only
    python scripts/lammps_crosscheck.py --write-docs       # also rewrite docs/lammps-crosscheck.md

Scenes (each a function of the contact law, ``Law``):

a. ``head_on``: two equal particles collide head on without gravity; contact time t_c and
   restitution e_n at several impact speeds.
b. ``oblique``: two rotating particles collide obliquely with friction; their outgoing
   velocities and spins.
c. ``drum``: one particle in the rotating drum, started at rest at the bottom; the steady mean
   angle and its oscillation amplitude, and the centrifugal outcome on both sides of the
   threshold.

How each law maps onto LAMMPS (``Law.pair_coeff``, ``Law.wall_coeff``; the definitions are
quoted in docs/lammps-crosscheck.md):

- normal linear spring-dashpot f_n = k_n h + gamma_n dh/dt: ``hooke k_n gamma_n damping
  velocity`` (the velocity damping model multiplies the given coefficient by nothing; the
  default ``viscoelastic`` would multiply it by m_eff sqrt(h R_eff)).  ``limit_damping`` is
  drumsweep's ``clamp_normal_force``.
- the paper's tangential law F_t = -sign(v_t) min(gamma_s |v_t|, mu |f_n|):
  ``tangential linear_nohistory x_gamma mu`` with x_gamma = gamma_s / gamma_n, since LAMMPS
  scales its tangential damping by the normal damping prefactor.  Hence e_n = 1
  (gamma_n = 0) cannot be mapped, and every scene here has e_n < 1.
- the drum: ``fix wall/gran/region`` on ``region cylinder ... side in rotate v_theta``, the
  angle theta = Omega t.  LAMMPS takes the wall velocity at the contact point on the wall,
  Omega x (contact point), i.e. the surface speed Omega D/2 as in drumsweep.  (``fix wall/gran
  ... zcylinder ... shear x v`` does not give a turning drum: it adds the translation
  (v, 0, 0) to the rotation, and the rotation part accumulates over the atoms of a step.)
- shape: a sphere (I = 2/5 m r^2) integrates with ``fix nve/sphere``, a disk (I = 1/2 m r^2)
  with ``fix nve/sphere disc``; a non-rotating particle with ``fix nve`` (spin stays 0).
  Masses are set per atom from drumsweep's resolved scene (``set atom * mass``), so the 3D /
  2D density conventions of LAMMPS play no part.

The laws another branch adds to drumsweep (a tangential spring with static friction, rolling
friction, Hertz normal force) have their LAMMPS side here already (``tangential
linear_history``, ``rolling sds``, ``hertz``).  Until drumsweep's config accepts their keys,
``drumsweep_contact`` raises ``NotAvailable`` and the scene reports a skip; the key names are
in ``DRUMSWEEP_KEYS``.

Tolerances.  Both codes integrate with velocity Verlet (kick, drift, forces at the new
position and the half-step velocity, kick) at the same dt, so away from the differences
listed below they should agree to round-off.  A difference that a correct second-order
integrator may still make is bounded by the time-step error, measured per quantity by rerunning
drumsweep at 2 dt: err(dt) ~ |q(2 dt) - q(dt)| / 3 for an O(dt^2) method, and two such codes
may differ by up to twice that.  Added to it, where they apply:

- the pair torque arm: LAMMPS applies the tangential force at r - h/2 from each centre
  (``dist_to_contact = radi - 0.5*delta``), drumsweep at r.  The spin change in a collision
  therefore differs by up to h_max / (2 r) of itself, h_max the largest overlap, which is
  set by k_n (h_max ~ v_n sqrt(m_eff / k_n)); the velocities, coupled to the spins through the
  tangential force, get the same relative term on their own change.
- the drum's first step: LAMMPS's rotating region has zero velocity at step 0 (its velocity
  is the difference of the angle between steps), drumsweep's wall moves at Omega D/2 from
  t = 0.  The first half kick differs by at most dt/2 mu_w g; its effect is far below the
  time-step error of the run, which bounds it.
- a floor of 1e-9 of the quantity's scale, for round-off.
"""
from __future__ import annotations

import argparse
import dataclasses
import datetime
import math
import os
import platform
import shutil
import subprocess
import sys
import tempfile
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np
from pydantic import ValidationError

from drumsweep import engine
from drumsweep.config import Scene
from drumsweep.outcome import oscillation
from drumsweep.scene import ResolvedScene, resolve

REPO = Path(__file__).resolve().parents[1]
DOC = REPO / "docs" / "lammps-crosscheck.md"

#: Relative round-off floor of every tolerance.
ROUND_OFF = 1e-9

#: drumsweep's config keys of the laws that are not on main yet (set where the config has them).
DRUMSWEEP_KEYS = {
    "normal": "normal",  # "linear" | "hertz"
    "tangential": "tangential",  # "viscous" | "spring"
    "tangential_stiffness": "tangential_stiffness",  # k_t [N/m]
    "rolling_friction": "rolling_friction",  # mu_r
    "rolling_model": "rolling_model",  # "constant_torque" | "epsd"
    "youngs_modulus": "youngs_modulus",  # E [Pa], Hertz
    "poisson_ratio": "poisson_ratio",  # nu, Hertz
}


class NotAvailable(Exception):
    """The law is not in this drumsweep: its config rejects the keys (the message says which)."""


class Row(NamedTuple):
    """One line of a scene's table."""

    scene: str
    quantity: str
    closed_form: float | None
    drumsweep: float | None
    lammps: float | None
    tolerance: float | None
    note: str = ""

    @property
    def difference(self) -> float | None:
        if self.drumsweep is None or self.lammps is None:
            return None
        return self.lammps - self.drumsweep

    @property
    def ok(self) -> bool | None:
        """Within tolerance (None for a skipped row)."""
        if self.difference is None or self.tolerance is None:
            return None
        return abs(self.difference) <= self.tolerance


# --------------------------------------------------------------------------- contact laws
@dataclasses.dataclass(frozen=True)
class Law:
    """A contact law with its parameters, in drumsweep's terms; ``None`` = drumsweep's default.

    ``normal``: linear | hertz; ``tangential``: viscous (the paper's capped viscous law) |
    spring (Cundall-Strack, static friction); ``rolling``: none | constant_torque | epsd.
    """

    stiffness: float = 1.0e4
    restitution: float = 0.9
    friction: float = 0.0
    wall_friction: float = 0.47
    tangential_damping: float | None = None
    clamp_normal_force: bool = False
    normal: str = "linear"
    tangential: str = "viscous"
    tangential_stiffness: float | None = None  # spring only; drumsweep's default 2/7 k_n
    rolling: str = "none"
    rolling_friction: float = 0.0
    # Hertz: F = 4/3 E* sqrt(R_eff) h^{3/2}, E* = E / (2 (1 - nu^2)) for equal materials.  E = 2.6e7 Pa gives a
    # pair contact time of about 0.8 ms at 0.5 m/s, close to the linear law's at the default k_n.
    youngs_modulus: float = 2.6e7
    poisson_ratio: float = 0.3

    @property
    def name(self) -> str:
        parts = [f"{self.normal} normal", f"{self.tangential} tangential"]
        if self.rolling != "none":
            parts.append(f"{self.rolling} rolling")
        return ", ".join(parts)


def drumsweep_contact(law: Law) -> dict[str, Any]:
    """The ``contact`` block of drumsweep's config for ``law`` (only keys that differ from main's)."""
    contact: dict[str, Any] = {"stiffness": law.stiffness, "restitution": law.restitution, "friction": law.friction,
                               "wall_friction": law.wall_friction, "clamp_normal_force": law.clamp_normal_force}
    if law.tangential_damping is not None:
        contact["tangential_damping"] = law.tangential_damping
    if law.normal != "linear":
        contact[DRUMSWEEP_KEYS["normal"]] = law.normal
        if law.normal == "hertz":
            contact[DRUMSWEEP_KEYS["youngs_modulus"]] = law.youngs_modulus
            contact[DRUMSWEEP_KEYS["poisson_ratio"]] = law.poisson_ratio
    if law.tangential != "viscous":
        contact[DRUMSWEEP_KEYS["tangential"]] = law.tangential
        if law.tangential_stiffness is not None:
            contact[DRUMSWEEP_KEYS["tangential_stiffness"]] = law.tangential_stiffness
    if law.rolling != "none":
        contact[DRUMSWEEP_KEYS["rolling_friction"]] = law.rolling_friction
        contact[DRUMSWEEP_KEYS["rolling_model"]] = law.rolling
    return contact


def drumsweep_scene(law: Law, **groups: Any) -> Scene:
    """A validated ``Scene`` with ``law``'s contact block; ``NotAvailable`` if the config rejects it."""
    data = {key: dict(value) if isinstance(value, dict) else value for key, value in groups.items()}
    data["contact"] = {**drumsweep_contact(law), **data.get("contact", {})}
    try:
        return Scene.model_validate(data)
    except ValidationError as err:
        keys = sorted({".".join(str(p) for p in e["loc"]) for e in err.errors()})
        raise NotAvailable(f"not available in this drumsweep ({law.name}): the config rejects "
                           f"{', '.join(keys)}") from None


def pair_coeff(law: Law, scene: ResolvedScene) -> str:
    """``pair_coeff * * ...`` of LAMMPS's ``pair_style granular`` for particle-particle contacts."""
    return "pair_coeff * * " + _granular_model(law, scene.damping_pair, scene.tangential_damping, law.friction,
                                               scene.radius)


def wall_coeff(law: Law, scene: ResolvedScene) -> str:
    """The model part of ``fix wall/gran/region ... granular <model> region drum``."""
    return _granular_model(law, scene.damping_wall, scene.tangential_damping, law.wall_friction, scene.radius)


def _granular_model(law: Law, damping: float, tangential_damping: float, friction: float, radius: float) -> str:
    if damping <= 0.0:
        raise NotAvailable("LAMMPS scales its tangential damping by the normal damping: e_n = 1 cannot be mapped")
    x_gamma = tangential_damping / damping
    if law.normal == "linear":
        normal = f"hooke {law.stiffness:.17g} {damping:.17g} damping velocity"
    elif law.normal == "hertz":
        # hertz/material E e nu with damping tsuji: F = 4/3 E* sqrt(R_eff) h^{3/2} - eta(e) sqrt(m_eff k_n(h)) dh/dt,
        # the coefficient given being the restitution e, which LAMMPS turns into eta by Tsuji's fit.
        normal = (f"hertz/material {law.youngs_modulus:.17g} {law.restitution:.17g} {law.poisson_ratio:.17g} "
                  "damping tsuji")
    else:
        raise ValueError(f"normal law {law.normal!r}")
    if law.clamp_normal_force:
        normal += " limit_damping"
    if law.tangential == "viscous":
        tangential = f"tangential linear_nohistory {x_gamma:.17g} {friction:.17g}"
    elif law.tangential == "spring":
        k_t = law.tangential_stiffness if law.tangential_stiffness is not None else 2.0 / 7.0 * law.stiffness
        tangential = f"tangential linear_history {k_t:.17g} {x_gamma:.17g} {friction:.17g}"
    else:
        raise ValueError(f"tangential law {law.tangential!r}")
    rolling = ""
    if law.rolling in ("epsd", "constant_torque"):
        # LAMMPS's one rolling model, sds: torque R_eff n x F_r, F_r = -k_r xi_r - gamma_r v_roll,
        # |F_r| <= mu_r |F_n|, xi_r the rolling displacement (R_eff times the relative rolling angle).
        # epsd is that spring-slider with the torque stiffness 2.25 k_n mu_r^2 R_eff^2 of Ai et al. (2011),
        # i.e. k_r = 2.25 k_n mu_r^2.
        # A constant torque is the slider alone: k_r = k_n lets the spring yield after a rolling displacement
        # mu_r |F_n| / k_n (a fraction of the overlap), after which the torque is mu_r R_eff |F_n|.  (k_r = 0 is
        # not possible: LAMMPS divides by k_r when the slider yields.)  No rolling damping in either.
        k_roll = 2.25 * law.stiffness * law.rolling_friction**2 if law.rolling == "epsd" else law.stiffness
        rolling = f" rolling sds {k_roll:.17g} 0.0 {law.rolling_friction:.17g}"
    return f"{normal} {tangential}{rolling}"


# --------------------------------------------------------------------------- LAMMPS
def lammps_executable() -> str | None:
    """Path of ``lmp`` (LAMMPS_EXECUTABLE overrides), None when there is none."""
    return os.environ.get("LAMMPS_EXECUTABLE") or shutil.which("lmp")


def lammps_version(executable: str) -> str:
    out = subprocess.run([executable, "-h"], capture_output=True, text=True, check=False).stdout
    for line in out.splitlines():
        if line.startswith("Large-scale Atomic/Molecular Massively Parallel Simulator"):
            return line.split(" - ", 1)[1].strip()
    return "unknown"


def run_lammps(script: str, executable: str) -> dict[str, np.ndarray]:
    """Run an input in a temporary folder; its ``traj.dump`` as {column: (steps, atoms)}, plus ``step``."""
    with tempfile.TemporaryDirectory(prefix="lammps-crosscheck-") as folder:
        Path(folder, "in.lmp").write_text(script)
        done = subprocess.run([executable, "-in", "in.lmp", "-log", "log.lammps", "-screen", "none", "-nocite"],
                              cwd=folder, capture_output=True, text=True, check=False)
        log = Path(folder, "log.lammps")
        if done.returncode != 0:
            tail = log.read_text().splitlines()[-5:] if log.exists() else [done.stderr]
            raise RuntimeError("LAMMPS failed: " + " / ".join(tail))
        return parse_dump(Path(folder, "traj.dump").read_text())


def parse_dump(text: str) -> dict[str, np.ndarray]:
    """A LAMMPS ``dump custom`` file (sorted by id) as {column: array (frames, atoms)} and ``step``."""
    lines = text.splitlines()
    steps, frames, columns = [], [], None
    i = 0
    while i < len(lines):
        if lines[i].startswith("ITEM: TIMESTEP"):
            steps.append(int(lines[i + 1]))
            n = int(lines[i + 3])
            columns = lines[i + 8].split()[2:]
            frames.append(np.array([[float(v) for v in row.split()] for row in lines[i + 9:i + 9 + n]]))
            i += 9 + n
        else:
            i += 1
    data = np.array(frames)  # (frames, atoms, columns)
    out = {name: data[:, :, k] for k, name in enumerate(columns or [])}
    out["step"] = np.array(steps)
    return out


def lammps_header(half_width: float, dt: float) -> str:
    return f"""units si
dimension 2
boundary f f p
atom_style sphere
atom_modify map array
comm_modify vel yes
neighbor {0.2 * half_width:.17g} bin
neigh_modify delay 0 every 1 check yes
region box block {-half_width:.17g} {half_width:.17g} {-half_width:.17g} {half_width:.17g} -0.5 0.5
create_box 1 box
timestep {dt:.17g}
"""


def lammps_atoms(scene: ResolvedScene, pos: np.ndarray, vel: np.ndarray, spin: np.ndarray) -> str:
    lines = []
    for i in range(pos.shape[0]):
        lines.append(f"create_atoms 1 single {pos[i, 0]:.17g} {pos[i, 1]:.17g} 0.0 units box")
    lines.append(f"set atom * diameter {2.0 * scene.radius:.17g}")
    lines.append(f"set atom * mass {scene.mass:.17g}")
    for i in range(pos.shape[0]):
        lines.append(f"set atom {i + 1} vx {vel[i, 0]:.17g} vy {vel[i, 1]:.17g}")
        lines.append(f"set atom {i + 1} omega 0.0 0.0 {spin[i]:.17g}")
    return "\n".join(lines) + "\n"


def lammps_integrator(scene: ResolvedScene) -> str:
    if not scene.rotating:
        return "fix integrate all nve\nfix flat all enforce2d\n"
    disc = " disc" if scene.shape == "disk" else ""
    return f"fix integrate all nve/sphere{disc}\nfix flat all enforce2d\n"


def lammps_dump(every: int, steps: int) -> str:
    return (f"dump traj all custom {every} traj.dump id x y vx vy omegaz\n"
            "dump_modify traj sort id format float %.17g\n"
            "thermo 0\n"
            f"run {steps}\n")


# --------------------------------------------------------------------------- measurements
def crossing(times: np.ndarray, values: np.ndarray, rising: bool) -> float:
    """Linearly interpolated time of the first sign change of ``values`` (- to + if ``rising``)."""
    sign = values > 0.0
    change = np.nonzero(sign[1:] & ~sign[:-1])[0] if rising else np.nonzero(~sign[1:] & sign[:-1])[0]
    if change.size == 0:
        return math.nan
    k = int(change[0])
    return float(times[k] - values[k] * (times[k + 1] - times[k]) / (values[k + 1] - values[k]))


def collision(times: np.ndarray, pos: np.ndarray, vel: np.ndarray, spin: np.ndarray, radius: float) -> dict:
    """Contact time, restitution and the outgoing state of a two-particle collision.

    pos, vel (frames, 2, 2), spin (frames, 2); the first frame is before the contact and the last
    after it.  t_c runs between the interpolated zero crossings of the overlap h = 2r - |x_2 - x_1|;
    e_n = -(relative normal speed after) / (before), the normal taken at the first frame.
    """
    gap = pos[:, 1] - pos[:, 0]
    overlap = 2.0 * radius - np.hypot(gap[:, 0], gap[:, 1])
    normal = gap[0] / np.hypot(*gap[0])
    start, end = crossing(times, overlap, True), crossing(times, overlap, False)
    rel_in = float(np.dot(vel[0, 1] - vel[0, 0], normal))
    rel_out = float(np.dot(vel[-1, 1] - vel[-1, 0], normal))
    return {"t_c": end - start, "e_n": -rel_out / rel_in, "overlap_max": float(overlap.max()),
            "v1x": vel[-1, 0, 0], "v1y": vel[-1, 0, 1], "v2x": vel[-1, 1, 0], "v2y": vel[-1, 1, 1],
            "w1": spin[-1, 0], "w2": spin[-1, 1]}


# --------------------------------------------------------------------------- scene a, b: pair collisions
def pair_scene(law: Law, rotating: bool, shape: str, steps_per_contact: float) -> ResolvedScene:
    """Two particles in a drum too large to touch, no gravity; sampled every step."""
    groups = {"drum": {"diameter": 1.0, "omega": 0.0}, "gravity": 0.0,
              "particles": {"count": 2, "rotating": rotating, "shape": shape},
              "outcome": {"early_stop": False, "max_end_factor": 1.0}}
    first = resolve(drumsweep_scene(law, time={"steps_per_contact": steps_per_contact}, **groups))
    dt = first.contact_time_pair / steps_per_contact
    end = 3.0 * first.contact_time_pair + 12.0 * dt  # approach over ~6 steps, contact, ~6 steps after
    return resolve(drumsweep_scene(law, time={"dt": dt, "sample_interval": dt, "end": end}, **groups))


def pair_start(scene: ResolvedScene, speed: float, angle: float, spins: tuple[float, float]):
    """Particle 1 moves at ``speed`` towards particle 2 (at rest), ``angle`` off the line of centres;
    their gap closes in 5.5 steps."""
    r = scene.radius
    approach = speed * math.cos(angle)
    gap = 5.5 * approach * scene.dt  # contact starts mid-step, away from round-off at a step boundary
    pos = np.array([[-r - gap, 0.0], [r, 0.0]])
    vel = np.array([[approach, speed * math.sin(angle)], [0.0, 0.0]])
    return pos, vel, np.array(spins, dtype=float)


def pair_drumsweep(scene: ResolvedScene, pos, vel, spin) -> dict:
    run = engine.simulate(scene, pos, vel, spin)
    if run.outcome["status"] != "ok":
        raise RuntimeError(f"drumsweep run failed: {run.outcome['failure_reason']}")
    t = run.trajectory
    return collision(t.time, t.position, t.velocity, t.spin, scene.radius)


def pair_lammps(law: Law, scene: ResolvedScene, pos, vel, spin, executable: str) -> dict:
    script = (lammps_header(0.1, scene.dt) + lammps_atoms(scene, pos, vel, spin)
              + "pair_style granular\n" + pair_coeff(law, scene) + "\n"
              + lammps_integrator(scene) + lammps_dump(1, scene.n_steps))
    data = run_lammps(script, executable)
    times = data["step"] * scene.dt
    position = np.stack([data["x"], data["y"]], axis=-1)
    velocity = np.stack([data["vx"], data["vy"]], axis=-1)
    return collision(times, position, velocity, data["omegaz"], scene.radius)


def dt_tolerance(fine: float, coarse: float, scale: float, closed_form: float | None = None) -> float:
    """Twice the time-step error of a second-order method at dt, with the round-off floor.

    The error is estimated from the run at 2 dt, |q(2 dt) - q(dt)| / 3, or, where there is a
    closed form, is the larger of that and the measured |q(dt) - closed form|.
    """
    error = abs(coarse - fine) / 3.0
    if closed_form is not None:
        error = max(error, abs(fine - closed_form))
    return 2.0 * error + ROUND_OFF * abs(scale)


def unavailable(law: Law) -> str:
    """Why this drumsweep cannot run ``law`` ('' if it can)."""
    try:
        drumsweep_scene(law)
    except NotAvailable as why:
        return str(why)
    return ""


def base_law(law: Law) -> Law:
    """The law on main with ``law``'s coefficients: it resolves masses, gamma_n, gamma_s and dt for the
    LAMMPS side of a law that drumsweep does not have yet."""
    return dataclasses.replace(law, normal="linear", tangential="viscous", rolling="none")


def compared(label: str, quantity: str, key: str, fine: dict | None, coarse: dict | None, other: dict,
             scale: float, closed_form: float | None = None, extra: float = 0.0, note: str = "",
             unit: float = 1.0) -> Row:
    """The row of one quantity; drumsweep's side empty (a skip) when ``fine`` is None."""
    if fine is None or coarse is None:
        return Row(label, quantity, None if closed_form is None else unit * closed_form, None, unit * other[key],
                   None, note)
    tolerance = dt_tolerance(fine[key], coarse[key], scale, closed_form) + extra
    return Row(label, quantity, None if closed_form is None else unit * closed_form, unit * fine[key],
               unit * other[key], unit * tolerance, note)


def head_on(law: Law, executable: str, speeds: Sequence[float] = (0.05, 0.5, 2.0),
            steps_per_contact: float = 50.0) -> list[Row]:
    """Scene a: head-on collisions of two non-rotating spheres; t_c and e_n against the closed form."""
    rows = []
    why = unavailable(law)
    scene_law = base_law(law) if why else law
    scene = pair_scene(scene_law, False, "sphere", steps_per_contact)
    coarse_scene = pair_scene(scene_law, False, "sphere", steps_per_contact / 2.0)
    linear = law.normal == "linear" and not law.clamp_normal_force
    for speed in speeds:
        label = f"a: head-on, v = {speed:g} m/s"
        start = pair_start(scene, speed, 0.0, (0.0, 0.0))
        other = pair_lammps(law, scene, *start, executable)
        fine = coarse = None
        if not why:
            fine = pair_drumsweep(scene, *start)
            coarse = pair_drumsweep(coarse_scene, *pair_start(coarse_scene, speed, 0.0, (0.0, 0.0)))
        rows.append(compared(label, "t_c [ms]", "t_c", fine, coarse, other, other["t_c"],
                             scene.contact_time_pair if linear else None, unit=1e3,
                             note=why or f"dt = t_c/{steps_per_contact:g}"))
        rows.append(compared(label, "e_n", "e_n", fine, coarse, other, 1.0, law.restitution if linear else None))
        why = why and "as above"
    return rows


#: Oblique impacts of scene b: (label, speed [m/s], angle from the line of centres [deg], spins [rad/s]).
OBLIQUE_CASES = (
    ("sliding", 0.5, 60.0, (0.0, 0.0)),
    ("viscous", 0.5, 5.0, (0.0, 0.0)),
    ("spinning", 0.3, 30.0, (40.0, -20.0)),
)


def oblique(law: Law, executable: str, shape: str = "sphere", steps_per_contact: float = 50.0,
            cases: Sequence[tuple[str, float, float, tuple[float, float]]] = OBLIQUE_CASES) -> list[Row]:
    """Scene b: oblique impacts of two rotating particles with friction; outgoing velocities and spins."""
    rows = []
    law = law if law.friction > 0 else dataclasses.replace(law, friction=0.5)
    why = unavailable(law)
    scene_law = base_law(law) if why else law
    scene = pair_scene(scene_law, True, shape, steps_per_contact)
    coarse_scene = pair_scene(scene_law, True, shape, steps_per_contact / 2.0)
    for name, speed, angle_deg, spins in cases:
        label = (f"b: oblique {name} ({shape}s, mu = {law.friction:g}, v = {speed:g} m/s at {angle_deg:g} deg, "
                 f"w = {spins[0]:g}, {spins[1]:g} rad/s)")
        angle = math.radians(angle_deg)
        start = pair_start(scene, speed, angle, spins)
        before = {"v1x": start[1][0, 0], "v1y": start[1][0, 1], "v2x": 0.0, "v2y": 0.0, "w1": spins[0], "w2": spins[1]}
        other = pair_lammps(law, scene, *start, executable)
        fine = coarse = None
        overlap = other["overlap_max"]
        if not why:
            fine = pair_drumsweep(scene, *start)
            coarse = pair_drumsweep(coarse_scene, *pair_start(coarse_scene, speed, angle, spins))
            overlap = max(overlap, fine["overlap_max"])
        arm = 0.5 * overlap / scene.radius  # LAMMPS's torque arm r - h/2 against drumsweep's r
        for key, unit in (("v1x", "m/s"), ("v1y", "m/s"), ("v2x", "m/s"), ("v2y", "m/s"),
                          ("w1", "rad/s"), ("w2", "rad/s")):
            change = abs((fine or other)[key] - before[key])
            note = why or (f"h_max/2r = {arm:.2g}" if key == "v1x" else "")
            rows.append(compared(label, f"{key} after [{unit}]", key, fine, coarse, other, speed,
                                 extra=arm * change, note=note))
            why = why and "as above"
    return rows


# --------------------------------------------------------------------------- scene c: the drum
def drum_scene(law: Law, omega: float, end: float, rotating: bool, steps_per_contact: float) -> ResolvedScene:
    return resolve(drumsweep_scene(
        law, drum={"omega": omega}, particles={"rotating": rotating},
        time={"end": end, "steps_per_contact": steps_per_contact},
        outcome={"early_stop": False, "max_end_factor": 1.0}))


def drum_lammps(law: Law, scene: ResolvedScene, pos, vel, spin, executable: str) -> dict[str, np.ndarray]:
    drum = scene.drum_radius
    # The region's velocity is its angle's difference from the previous step, and 0 at step 0.
    # Counting from step `first` > 0 (with the angle 0 one step before it) gives it Omega already at
    # the start, as drumsweep's wall has; a multiple of the sample interval keeps the dumps on its samples.
    first = scene.steps_per_sample
    script = (lammps_header(1.2 * drum, scene.dt) + lammps_atoms(scene, pos, vel, spin)
              + f"pair_style granular\n{pair_coeff(law, scene)}\n"
              + f"variable theta equal {scene.omega:.17g}*(step-{first - 1})*dt\n"
              + f"region drum cylinder z 0 0 {drum:.17g} INF INF side in rotate v_theta 0 0 0 0 0 1\n"
              + f"fix wall all wall/gran/region granular {wall_coeff(law, scene)} region drum\n"
              + f"fix gravity all gravity {scene.gravity:.17g} vector 0 -1 0\n"
              + lammps_integrator(scene) + f"reset_timestep {first}\n"
              + lammps_dump(scene.steps_per_sample, scene.n_steps))
    data = run_lammps(script, executable)
    return {"time": (data["step"] - first) * scene.dt, "x": data["x"][:, 0], "y": data["y"][:, 0]}


def drum_measures(scene: ResolvedScene, time: np.ndarray, x: np.ndarray, y: np.ndarray) -> dict[str, float]:
    """Mean angle and amplitude (drumsweep's ``oscillation`` over the second half), and the final
    window's orbit rate (orbital advance / drum turn over the last two drum revolutions) and gap."""
    phi = np.unwrap(np.arctan2(x, -y))
    swing = oscillation(time, phi)
    window = 2.0 * 2.0 * math.pi / abs(scene.omega)
    last = time >= time[-1] - window
    gap = scene.drum_radius - scene.radius - np.hypot(x, y)
    rate = (phi[-1] - phi[last][0]) / (scene.omega * (time[-1] - time[last][0]))
    return {"mean_deg": math.degrees(swing.mean), "amplitude_deg": math.degrees(swing.amplitude),
            "orbit_rate": float(rate), "max_gap_mm": 1e3 * float(gap[last].max()),
            "centrifugal": float(rate >= scene.min_orbit_rate and gap[last].max() <= scene.wall_gap_tolerance)}


def drum_drumsweep(scene: ResolvedScene, start: tuple[np.ndarray, np.ndarray, np.ndarray]) -> dict[str, float]:
    run = engine.simulate(scene, *start)
    if run.outcome["status"] != "ok":
        raise RuntimeError(f"drumsweep run failed: {run.outcome['failure_reason']}")
    t = run.trajectory
    return drum_measures(scene, t.time, t.position[:, 0, 0], t.position[:, 0, 1])


#: Drum runs of scene c: (Omega [rad/s], wall friction, rotating particle, simulated time [s], compared).
#: "oscillation": the steady mean angle and amplitude (regime I, the particle stays on the wall);
#: "outcome": centrifugal or not, and the orbit rate when centrifugal, either side of the threshold
#: (drumsweep's Omega_c lies between 15.5 and 15.75 rad/s at mu_w = 0.9 for this 3 s run).
DRUM_CASES = (
    (2.0, 0.47, False, 2.0, "oscillation"),
    (10.0, 0.47, False, 2.0, "oscillation"),
    (20.0, 0.47, False, 2.0, "oscillation"),
    (10.0, 0.47, True, 2.0, "oscillation"),
    (15.0, 0.9, False, 3.0, "outcome"),
    (15.5, 0.9, False, 3.0, "outcome"),
    (15.75, 0.9, False, 3.0, "outcome"),
    (16.5, 0.9, False, 3.0, "outcome"),
)


def drum(law: Law, executable: str, cases: Sequence[tuple[float, float, bool, float, str]] = DRUM_CASES,
         steps_per_contact: float = 50.0) -> list[Row]:
    """Scene c: one particle started at rest at the bottom of the drum; steady angle, amplitude, outcome."""
    rows = []
    why = unavailable(law)
    for omega, wall_friction, rotating, end, what in cases:
        case_law = dataclasses.replace(law, wall_friction=wall_friction)
        scene_law = base_law(case_law) if why else case_law
        label = (f"c: drum, Omega = {omega:g} rad/s, mu_w = {wall_friction:g}, "
                 f"{'rotating' if rotating else 'non-rotating'}, {end:g} s")
        scene = drum_scene(scene_law, omega, end, rotating, steps_per_contact)
        start = engine.start_state(scene)
        trace = drum_lammps(case_law, scene, *start, executable)
        other = drum_measures(scene, trace["time"], trace["x"], trace["y"])
        fine = coarse = None
        if not why:
            fine = drum_drumsweep(scene, start)
            coarse_scene = drum_scene(scene_law, omega, end, rotating, steps_per_contact / 2.0)
            coarse = drum_drumsweep(coarse_scene, engine.start_state(coarse_scene))
        note = why or f"dt = t_c/{scene.contact_time_wall / scene.dt:.3g}"
        if what == "oscillation":
            keys: tuple[tuple[str, float], ...] = (("mean_deg", 90.0), ("amplitude_deg", 90.0))
        else:
            keys = (("orbit_rate", 1.0),) if (fine or other)["centrifugal"] else ()
        for key, scale in keys:
            rows.append(compared(label, key, key, fine, coarse, other, scale, note=note))
            note = "" if not why else "as above"
        rows.append(Row(label, "centrifugal (1 = yes)", None, None if fine is None else fine["centrifugal"],
                        other["centrifugal"], None if fine is None else 0.0, note))
        why = why and "as above"
    return rows


# --------------------------------------------------------------------------- tables
SCENES: dict[str, Callable[[Law, str], list[Row]]] = {"a": head_on, "b": oblique, "c": drum}

#: The laws checked: the paper's law on main; the others switch on once drumsweep has them.
LAWS = (
    Law(),
    Law(tangential="spring"),
    Law(rolling="constant_torque", rolling_friction=0.05),
    Law(rolling="epsd", rolling_friction=0.05),
    Law(normal="hertz"),
)


def fmt(value: float | None) -> str:
    if value is None:
        return "–"
    if value == 0.0:
        return "0"
    return f"{value:.6g}" if 1e-3 <= abs(value) < 1e5 else f"{value:.3e}"


def table(rows: Sequence[Row]) -> str:
    """A Markdown table of the rows."""
    out = ["| case | quantity | closed form | drumsweep | LAMMPS | LAMMPS − drumsweep | tolerance | ok | note |",
           "|---|---|---|---|---|---|---|---|---|"]
    previous = None
    for row in rows:
        ok = {True: "yes", False: "**NO**", None: "skip"}[row.ok]
        case = row.scene if row.scene != previous else ""
        previous = row.scene
        out.append(f"| {case} | {row.quantity} | {fmt(row.closed_form)} | {fmt(row.drumsweep)} | {fmt(row.lammps)} "
                   f"| {fmt(row.difference)} | {fmt(row.tolerance)} | {ok} | {row.note} |")
    return "\n".join(out)


def run_all(scenes: Sequence[str], laws: Sequence[Law], executable: str) -> dict[str, list[Row]]:
    results = {}
    for law in laws:
        rows: list[Row] = []
        for key in scenes:
            rows.extend(SCENES[key](law, executable))
        results[law.name] = rows
    return results


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--scenes", default="a,b,c", help="comma-separated subset of a, b, c")
    parser.add_argument("--laws", default="all", help="'paper' (the law on main) or 'all'")
    parser.add_argument("--write-docs", action="store_true", help=f"rewrite {DOC.relative_to(REPO)}")
    args = parser.parse_args(argv)
    executable = lammps_executable()
    if executable is None:
        print("lmp not found on PATH (set LAMMPS_EXECUTABLE); nothing to compare", file=sys.stderr)
        return 2
    scenes = [s.strip() for s in args.scenes.split(",") if s.strip()]
    laws = LAWS if args.laws == "all" else LAWS[:1]
    began = datetime.datetime.now()
    results = run_all(scenes, laws, executable)
    seconds = (datetime.datetime.now() - began).total_seconds()
    failed = 0
    for name, rows in results.items():
        print(f"\n## {name}\n")
        print(table(rows))
        failed += sum(row.ok is False for row in rows)
    print(f"\n{failed} quantities outside tolerance; {seconds:.0f} s")
    if args.write_docs:
        write_docs(results, executable, seconds, scenes)
        print(f"wrote {DOC}")
    return 1 if failed else 0


def write_docs(results: dict[str, list[Row]], executable: str, seconds: float, scenes: Sequence[str]) -> None:
    template = (REPO / "docs" / "lammps-crosscheck.template.md")
    text = template.read_text() if template.exists() else "{tables}\n"
    tables = []
    for name, rows in results.items():
        tables.append(f"### {name}\n\n{table(rows)}\n")
    stamp = (f"Generated by `python scripts/lammps_crosscheck.py --write-docs` on "
             f"{datetime.date.today().isoformat()} ({seconds:.0f} s, {platform.node() or 'this machine'}), "
             f"LAMMPS {lammps_version(executable)}, scenes {','.join(scenes)}.")
    DOC.write_text(text.replace("{stamp}", stamp).replace("{tables}", "\n".join(tables)))


if __name__ == "__main__":
    sys.exit(main())
