"""Cross-check drumsweep's DEM against LAMMPS, an independent code, scene by scene.

For each scene the same physics is run twice: by drumsweep through its public API and by
LAMMPS (``lmp``, GRANULAR package; 2D: ``dimension 2``, ``fix enforce2d``) from an input
file this script writes into a temporary folder.  The same function then measures both
trajectories, and a table says, per quantity: closed form (where there is one), drumsweep,
LAMMPS, their difference and the tolerance it must stay within.

    python scripts/lammps_crosscheck.py                         # every law, print the tables
    python scripts/lammps_crosscheck.py --laws paper --scenes a,b   # the paper's pair collisions only
    python scripts/lammps_crosscheck.py --laws hertz,epsd       # two of the laws beyond the paper
    python scripts/lammps_crosscheck.py --write-docs            # also rewrite docs/lammps-crosscheck.md

Scenes of the paper's law (``--scenes`` picks among them):

a. ``head_on``: two equal particles collide head on without gravity; contact time t_c and
   restitution e_n at several impact speeds.
b. ``oblique``: two rotating particles collide obliquely with friction; their outgoing
   velocities and spins.
c. ``drum``: one particle in the rotating drum, started at rest at the bottom; the steady mean
   angle and its oscillation amplitude, and the centrifugal outcome on both sides of the
   threshold.

Scenes of the laws beyond the paper (``CHECKS``: each law and its scenes):

- ``spring`` (Cundall-Strack, drumsweep's slip rule): ``oblique`` with ``SPRING_CASES``, a pair
  impact that slides throughout and one that sticks until the contact unloads; and
  ``SPRING_RESTICK_CASES``, impacts that slide and stick again, shown, not compared.
- ``spring_and_dashpot`` (the spring law with slip_rule spring_and_dashpot, LAMMPS's rule): the
  same impacts, all compared.
- ``hertz``: ``head_on`` over 0.05-2 m/s and ``wall_impact``, radial impacts on the drum wall
  (its R_eff differs in LAMMPS, see below), against the closed form of ``scene.hertz_contact``.
- ``mindlin`` (k_h from E and nu per contact, Mindlin's spring, LAMMPS's slip rule): ``head_on``
  and ``wall_impact`` (each contact's own k_h), ``oblique`` with friction and spin
  (``MINDLIN_CASES``) and ``rolling_wall`` without rolling friction (Mindlin's spring at the wall).
- ``epsd`` rolling: ``spin_pair``, head-on impacts of spinning particles without friction (the
  spins change by the rolling torque alone), one in the rolling spring's range and one on its
  cap; and ``rolling_wall``, a particle dropped on the wall of a drum at rest that rolls down
  and swings, braked by the rolling torque.
- ``constant_torque`` rolling: ``spin_pair`` on the cap (see the mapping).

How each law maps onto LAMMPS (``pair_coeff``, ``wall_coeff``; LAMMPS's definitions are
quoted in docs/lammps-crosscheck.md; R_L is LAMMPS's R_eff: r/2 for a pair, r 2R/(2R - r) at
the inside of the drum, ``lammps_wall_radius``):

- normal linear spring-dashpot f_n = k_n h + gamma_n dh/dt: ``hooke k_n gamma_n damping
  velocity`` (the velocity damping model multiplies the given coefficient by nothing; the
  default ``viscoelastic`` would multiply it by m_eff sqrt(h R_eff)).  ``limit_damping`` is
  drumsweep's ``clamp_normal_force``.
- Hertz f_n = k_h h^1.5 + alpha sqrt(m_eff k_h) h^0.25 dh/dt: ``hertz k_h/sqrt(R_L) e_L damping
  tsuji``.  LAMMPS's Hertz spring is k sqrt(h R_L) h, and its ``tsuji`` dashpot is
  eta sqrt(m_eff k sqrt(h R_L)) = eta sqrt(m_eff k_h) h^0.25: drumsweep's form exactly, with
  eta = Tsuji's polynomial fit of the coefficient given (read as a restitution).  Giving LAMMPS
  e_L with poly(e_L) = drumsweep's alpha (``tsuji_restitution``; e_L = 0.862 for e_n = 0.9)
  makes the two laws the same; LAMMPS given e_n itself would have alpha = poly(0.9) = 0.0529
  instead of 0.0750, i.e. e_n = 0.928.  (``damping viscoelastic`` scales as h^0.5, not h^0.25.)
- the paper's tangential law F_t = -sign(v_t) min(gamma_s |v_t|, mu |f_n|):
  ``tangential linear_nohistory x_gamma mu`` with x_gamma = gamma_s / gamma_n, since LAMMPS
  scales its tangential damping by the normal damping prefactor.  Hence e_n = 1
  (gamma_n = 0) cannot be mapped, and every scene here has e_n < 1.  Under Hertz that
  prefactor grows as h^0.25, so no x_gamma gives drumsweep's constant gamma_s: the Hertz scenes
  are head on and frictionless (x_gamma is then matched at the largest overlap, unused).
- the spring law (xi += v_t dt, F = -k_t xi - gamma_s v_t, capped): ``tangential linear_history
  k_t x_gamma mu``, the same x_gamma (the spring law's own gamma_s per contact kind), mu_static =
  mu (LAMMPS has one friction coefficient).  On slip LAMMPS sets xi = -(F_cap + gamma_t v_t) / k_t
  (spring + dashpot = the cap): drumsweep's slip_rule spring_and_dashpot.  Its default, spring,
  sets xi = -F_cap / k_t (the spring alone).  While sliding both give the cap; they part when a
  sliding contact sticks again (the spring then holds cap - gamma_s |v_t| in LAMMPS, the cap in
  drumsweep).  Under slip_rule spring the scenes compared slide throughout or stick until the
  contact unloads, so the two coincide; ``SPRING_RESTICK_CASES`` (not compared there) show the
  difference otherwise, and that it grows with gamma_s.
- Hertz from E and nu (k_h = 4/3 E* sqrt(R_eff)): for a pair ``hertz/material E e_L nu damping
  tsuji``, LAMMPS's own E* = E / (2 (1 - nu^2)) and R_eff = r/2; at the wall ``hertz k_h/sqrt(R_L)
  e_L damping tsuji`` with drumsweep's k_h of the concave wall, r R / (R - r).
- Mindlin's spring (k_t = 8 G* sqrt(R_eff h), a dashpot x_gamma times the Hertz one):
  ``tangential mindlin k x_gamma mu``, LAMMPS's k_t a with a = sqrt(h R_L): for a pair k = NULL
  (LAMMPS's 8 G*, G* = G / (2 (2 - nu)), from hertz/material's E and nu), at the wall
  k = 8 G* sqrt(r R / (R - r) / R_L); x_gamma = drumsweep's ``mindlin_damping_scale`` exactly,
  since ``damping tsuji`` is drumsweep's Hertz dashpot.  LAMMPS's slip rule, slip_rule
  spring_and_dashpot.
- the friction cap: LAMMPS's is mu |F_n,tot| (also in tension), drumsweep's friction_cap
  absolute, which every scene here sets; compressive (mu max(f_n, 0), drumsweep's default beyond
  the paper's laws) has no counterpart unless f_n is clamped (``limit_damping``: then the two agree).
- epsd rolling (M_k -= k_r w_rel dt, capped at mu_r r_eff |f_n|, dashpot C_r below the cap):
  ``rolling sds k_r/R_L^2 C_r/R_L^2 mu_r r_eff/R_L``.  LAMMPS's rolling displacement is
  xi_r = R_L x (the relative rotation) and its torque R_L x F_r, so its torque stiffness is
  k R_L^2 and its cap mu R_L |f_n|: drumsweep's k_r, C_r and cap (r_eff = r/2 for a pair, r at the
  wall).  The dashpots differ: LAMMPS caps spring + dashpot, drumsweep the spring alone and adds
  the dashpot only below the cap; with rolling_damping = 0 (the scenes here) the laws coincide.
  The wall's own rotation: drumsweep's rolling rate at the wall is w - Omega, LAMMPS's
  w (``fix wall/gran`` takes omega[i] alone), so the wall scene has the drum at rest.
- constant_torque rolling (-clip(C_r w_rel + the contact's own shear torque on w_rel, +-mu_r
  r_eff |f_n|), C_r = f I_eff / dt: the torque that stops w_rel within a step, capped) has no
  LAMMPS counterpart: LAMMPS's one rolling model is the spring-slider ``sds``.  On its cap it is
  -mu_r r_eff |f_n| sign(w_rel), which ``sds`` with a stiff spring (k = k_n, gamma_r = 0) gives
  too once its spring has yielded; the scene keeps |w_rel| C_r far above the cap and the
  spring's load per step above the cap's rise, so both stay on the cap through the contact.
  Below the cap (drumsweep's one-step stop, LAMMPS's elastic spring) they are different laws.
- the drum: ``fix wall/gran/region`` on ``region cylinder ... side in rotate v_theta``, the
  angle theta = Omega t.  LAMMPS takes the wall velocity at the contact point on the wall,
  Omega x (contact point), i.e. the surface speed Omega D/2 as in drumsweep.  (``fix wall/gran
  ... zcylinder ... shear x v`` does not give a turning drum: it adds the translation
  (v, 0, 0) to the rotation, and the rotation part accumulates over the atoms of a step.)
- shape: a sphere (I = 2/5 m r^2) integrates with ``fix nve/sphere``, a disk (I = 1/2 m r^2)
  with ``fix nve/sphere disc``; a non-rotating particle with ``fix nve`` (spin stays 0).
  Masses are set per atom from drumsweep's resolved scene (``set atom * mass``), so the 3D /
  2D density conventions of LAMMPS play no part.

Tolerances.  Both codes integrate with velocity Verlet (kick, drift, forces at the new
position and the half-step velocity, kick) at the same dt, so away from the differences
listed below they agree to round-off (the head-on collisions and the drum runs do, to
1e-13 and better).  A difference that a correct second-order integrator may still make is
bounded by the time-step error, measured per quantity by rerunning drumsweep at 2 dt:
err(dt) ~ |q(2 dt) - q(dt)| / 3 for an O(dt^2) method, or |q(dt) - closed form| where there
is one, whichever is larger; two such codes may differ by twice that (``dt_tolerance``).
Added to it, where they apply:

- the pair torque arm: LAMMPS applies the tangential force at r - h/2 from each centre
  (``dist_to_contact = radi - 0.5*delta``), drumsweep at r.  The spin change in a collision
  therefore differs by h_T / (2 r) of the torque's impulse to first order, h_T the overlap
  averaged with the torque impulse as weight (at most h_max ~ v_n sqrt(m_eff / k_n), which k_n
  sets); the tangential velocity components, coupled to the spins through the tangential force,
  get the same relative term on their own.  The impulse is the total variation of the component
  over the contact: its net change where the component changes one way (the viscous law), more
  where an elastic tangential spring turns it back (the spring laws; for Mindlin's spring the
  measured difference scales as h, as E^-0.4 over E = 1e7-1e9 Pa).  The oblique impacts run at
  dt = t_c/200, so that this term, not the time-step error of the viscous tangential law (gamma_s
  dt / m_t = 0.14
  at t_c/50), sets their tolerance.  The rolling torque has no such term: both codes apply it
  with the undeformed R_eff.
- a floor of 1e-9 of the quantity's scale, for round-off.

The drum's wall: LAMMPS's rotating region has zero velocity at step 0 (its velocity is the
difference of its angle between steps), drumsweep's wall moves at Omega D/2 from t = 0.  The
LAMMPS run therefore starts at a step > 0 with the angle zero one step before it
(``drum_lammps``), so its wall, too, moves from the first force evaluation.  Every wall
scene of the new laws starts the particle off the wall, so no contact history exists at the
first force evaluation (LAMMPS's setup does not advance the history, drumsweep's start does).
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

from drumsweep import engine
from drumsweep.bench.markdown import generated_block
from drumsweep.config import Scene
from drumsweep.outcome import oscillation
from drumsweep.scene import ResolvedScene, hertz_contact, resolve
from drumsweep.scene.contact import effective_shear_modulus, wall_radius

#: The page ``--write-docs`` rewrites (relative to the working directory: the repository).
DOC = Path("docs") / "lammps-crosscheck.md"

#: Relative round-off floor of every tolerance.
ROUND_OFF = 1e-9


class NotAvailable(Exception):
    """The law, or a coefficient of it, has no LAMMPS counterpart (the message says why)."""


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
        """Within tolerance (None for a row without a comparison)."""
        if self.difference is None or self.tolerance is None:
            return None
        return bool(abs(self.difference) <= self.tolerance)


# --------------------------------------------------------------------------- contact laws
@dataclasses.dataclass(frozen=True)
class Law:
    """A contact law with its parameters, in drumsweep's terms; ``None`` = drumsweep's default.

    ``normal``: linear | hertz (with ``youngs_modulus`` and ``poisson_ratio``: k_h per contact, and
    the spring law is Mindlin's); ``tangential``: viscous (the paper's capped viscous law) | spring
    (Cundall-Strack); ``rolling``: none | constant_torque | epsd.  The static friction of the spring
    law stays at drumsweep's default (= the dynamic one): LAMMPS has one.  ``rolling_damping``
    defaults to 0 here (drumsweep's default is 0.3): only without it do epsd and LAMMPS's ``sds``
    coincide (see the module docstring).  ``friction_cap`` defaults to absolute here, LAMMPS's
    mu |F_n,tot| (drumsweep's default beyond the paper's laws is compressive).
    """

    stiffness: float = 1.0e4
    restitution: float = 0.9
    friction: float = 0.0
    wall_friction: float = 0.47
    tangential_damping: float | None = None
    clamp_normal_force: bool = False
    normal: str = "linear"
    hertz_stiffness: float | None = None  # k_h [N/m^1.5]; drumsweep's default 5.7e5
    tangential: str = "viscous"
    tangential_stiffness: float | None = None  # spring only; drumsweep's default 2/7 k_n
    rolling: str = "none"
    rolling_friction: float = 0.0
    rolling_damping: float = 0.0
    friction_cap: str = "absolute"
    slip_rule: str | None = None  # spring only; drumsweep's default spring, LAMMPS's spring_and_dashpot
    youngs_modulus: float | None = None  # hertz only, with poisson_ratio
    poisson_ratio: float | None = None
    #: LAMMPS only: give ``damping tsuji`` this restitution as it is (instead of ``tsuji_restitution``)
    lammps_tsuji_given: float | None = None

    @property
    def name(self) -> str:
        normal = f"{self.normal} normal" + (f" (E = {self.youngs_modulus:g} Pa, nu = {self.poisson_ratio:g})"
                                            if self.youngs_modulus is not None else "")
        tangential = ("Mindlin" if self.youngs_modulus is not None and self.tangential == "spring"
                      else self.tangential) + " tangential"
        if self.slip_rule is not None:
            tangential += f" (slip_rule {self.slip_rule})"
        parts = [normal, tangential]
        if self.rolling == "epsd":
            parts.append(f"epsd rolling (mu_r = {self.rolling_friction:g}, rolling_damping = {self.rolling_damping:g})")
        elif self.rolling != "none":
            parts.append(f"{self.rolling} rolling (mu_r = {self.rolling_friction:g})")
        return ", ".join(parts)


def drumsweep_contact(law: Law) -> dict[str, Any]:
    """The ``contact`` block of drumsweep's config for ``law``."""
    contact: dict[str, Any] = {"stiffness": law.stiffness, "restitution": law.restitution, "friction": law.friction,
                               "wall_friction": law.wall_friction, "clamp_normal_force": law.clamp_normal_force,
                               "friction_cap": law.friction_cap}
    if law.tangential_damping is not None:
        contact["tangential_damping"] = law.tangential_damping
    if law.normal != "linear":
        contact["normal"] = law.normal
        if law.hertz_stiffness is not None:
            contact["hertz_stiffness"] = law.hertz_stiffness
        if law.youngs_modulus is not None:
            contact.update(youngs_modulus=law.youngs_modulus, poisson_ratio=law.poisson_ratio)
    if law.tangential != "viscous":
        contact["tangential"] = law.tangential
        if law.tangential_stiffness is not None:
            contact["tangential_stiffness"] = law.tangential_stiffness
        if law.slip_rule is not None:
            contact["slip_rule"] = law.slip_rule
    if law.rolling != "none":
        contact.update(rolling_friction=law.rolling_friction, rolling_model=law.rolling,
                       rolling_damping=law.rolling_damping)
    return contact


def drumsweep_scene(law: Law, **groups: Any) -> Scene:
    """A validated ``Scene`` with ``law``'s contact block (and the ``contact`` keys of ``groups`` on top)."""
    data = {key: dict(value) if isinstance(value, dict) else value for key, value in groups.items()}
    data["contact"] = {**drumsweep_contact(law), **data.get("contact", {})}
    return Scene.model_validate(data)


def tsuji_alpha(restitution: float) -> float:
    """LAMMPS's ``damping tsuji`` coefficient eta for a given restitution (Tsuji's polynomial fit)."""
    e = restitution
    return (1.2728 - 4.2783 * e + 11.087 * e**2 - 22.348 * e**3 + 27.467 * e**4 - 18.022 * e**5
            + 4.8218 * e**6)


def tsuji_restitution(alpha: float) -> float:
    """The restitution to give LAMMPS's ``damping tsuji`` so that its eta is ``alpha`` (bisection;
    the fit falls monotonically from 1.2728 at e = 0 to 3e-4 at e = 1)."""
    low, high = 0.0, 1.0
    if not tsuji_alpha(high) <= alpha <= tsuji_alpha(low):
        raise NotAvailable(f"alpha = {alpha:g} is outside LAMMPS's Tsuji fit (3e-4 to 1.27)")
    for _ in range(200):
        middle = 0.5 * (low + high)
        if tsuji_alpha(middle) > alpha:
            low = middle
        else:
            high = middle
    return 0.5 * (low + high)


def lammps_wall_radius(radius: float, drum_radius: float) -> float:
    """LAMMPS's R_eff of a particle inside a cylinder region: r 2R/(2R - r) (the region reports the
    wall's curvature radius as -2R), not the geometric r R/(R - r)."""
    return radius * 2.0 * drum_radius / (2.0 * drum_radius - radius)


def pair_coeff(law: Law, scene: ResolvedScene) -> str:
    """``pair_coeff * * ...`` of LAMMPS's ``pair_style granular`` for particle-particle contacts."""
    return "pair_coeff * * " + _granular_model(law, scene, "pair")


def wall_coeff(law: Law, scene: ResolvedScene) -> str:
    """The model part of ``fix wall/gran/region ... granular <model> region drum``."""
    return _granular_model(law, scene, "wall")


def _granular_model(law: Law, scene: ResolvedScene, contact: str) -> str:
    r = scene.radius
    if contact == "pair":
        r_lammps, r_eff, m_eff, friction = 0.5 * r, 0.5 * r, 0.5 * scene.mass, scene.friction
        gamma_n, k_roll, c_roll = scene.damping_pair, scene.rolling_stiffness_pair, scene.rolling_damping_pair
        k_h, gamma_s = scene.hertz_stiffness_pair, scene.tangential_damping_pair
    else:
        r_lammps, r_eff, m_eff, friction = lammps_wall_radius(r, scene.drum_radius), r, scene.mass, scene.wall_friction
        gamma_n, k_roll, c_roll = scene.damping_wall, scene.rolling_stiffness_wall, scene.rolling_damping_wall
        k_h, gamma_s = scene.hertz_stiffness, scene.tangential_damping
    if scene.tangential_law != "spring":
        gamma_s = scene.tangential_damping  # the viscous law has one gamma_s for both
    if scene.friction_cap == "compressive" and not scene.clamp_normal_force:
        raise NotAvailable("LAMMPS caps friction at mu |F_n,tot|, also in tension; friction_cap: compressive "
                           "has no counterpart unless the normal force is clamped (limit_damping)")
    normal, x_gamma = _normal_model(law, scene, contact, k_h, gamma_n, gamma_s, r_lammps, m_eff)
    if scene.clamp_normal_force:
        normal += " limit_damping"
    tangential = _tangential_model(scene, contact, x_gamma, friction, r_lammps)
    rolling = ""
    if scene.rolling_friction > 0.0:
        # sds: torque R_L n x F_r, F_r = -k xi_r - gamma v_roll capped at mu |f_n|, xi_r = R_L x (relative
        # rotation): torque stiffness k R_L^2, dashpot gamma R_L^2, cap mu R_L |f_n|
        mu_roll = scene.rolling_friction * r_eff / r_lammps
        if scene.rolling_model == "epsd":
            rolling = (f" rolling sds {k_roll / r_lammps**2:.17g} {c_roll / r_lammps**2:.17g} {mu_roll:.17g}")
        else:  # constant_torque on its cap: the slider of a stiff sds spring
            rolling = f" rolling sds {scene.stiffness:.17g} 0.0 {mu_roll:.17g}"
    return f"{normal} {tangential}{rolling}"


def _normal_model(law: Law, scene: ResolvedScene, contact: str, k_h: float, gamma_n: float, gamma_s: float,
                  r_lammps: float, m_eff: float) -> tuple[str, float]:
    """LAMMPS's normal model of one contact kind, and x_gamma, its tangential damping over the normal one."""
    if scene.normal_law == "linear":
        if gamma_n <= 0.0:
            raise NotAvailable("LAMMPS scales its tangential damping by the normal damping: e_n = 1 cannot be mapped")
        return f"hooke {scene.stiffness:.17g} {gamma_n:.17g} damping velocity", gamma_s / gamma_n
    if scene.normal_law != "hertz":
        raise ValueError(f"normal law {scene.normal_law!r}")
    alpha = scene.hertz_damping_factor
    given = tsuji_restitution(alpha) if law.lammps_tsuji_given is None else law.lammps_tsuji_given
    if scene.mindlin:
        # Mindlin's dashpot is a fixed multiple of the Hertz (tsuji) one: x_gamma exactly
        x_gamma = scene.mindlin_damping_scale
    else:
        # LAMMPS's shear damping is x_gamma times the normal dashpot alpha sqrt(m_eff k_h) h^0.25:
        # equal to gamma_s only at one overlap, here the largest of the fastest expected impact
        overlap = scene.limits[f"hertz_overlap_{contact}"]
        x_gamma = gamma_s / (alpha * math.sqrt(m_eff * k_h) * overlap**0.25)
    if scene.youngs_modulus > 0.0 and contact == "pair":
        # LAMMPS's own E* = E / (2 (1 - nu^2)) and R_eff = r_i r_j / (r_i + r_j): drumsweep's for a pair
        return (f"hertz/material {scene.youngs_modulus:.17g} {given:.17g} {scene.poisson_ratio:.17g} "
                f"damping tsuji"), x_gamma
    return f"hertz {k_h / math.sqrt(r_lammps):.17g} {given:.17g} damping tsuji", x_gamma


def _tangential_model(scene: ResolvedScene, contact: str, x_gamma: float, friction: float, r_lammps: float) -> str:
    """LAMMPS's tangential model of one contact kind (``linear_history`` and ``mindlin`` slip by LAMMPS's
    rule, drumsweep's slip_rule spring_and_dashpot)."""
    if scene.tangential_law == "viscous":
        return f"tangential linear_nohistory {x_gamma:.17g} {friction:.17g}"
    if scene.tangential_law != "spring":
        raise ValueError(f"tangential law {scene.tangential_law!r}")
    static = scene.friction_static if contact == "pair" else scene.wall_friction_static
    if static != friction:
        raise NotAvailable(f"LAMMPS's linear_history has one friction coefficient; mu_static = {static:g} "
                           f"differs from mu = {friction:g}")
    if scene.mindlin:
        # k_t a, a = sqrt(h R_L): 8 G* sqrt(R_eff / R_L) gives drumsweep's 8 G* sqrt(R_eff h) at the wall; for a
        # pair (R_L = R_eff) LAMMPS computes 8 G* itself from hertz/material's E and nu (NULL)
        shear = 8.0 * effective_shear_modulus(scene.youngs_modulus, scene.poisson_ratio)
        stiffness = "NULL" if contact == "pair" else f"{shear * math.sqrt(r_eff_wall(scene) / r_lammps):.17g}"
        return f"tangential mindlin {stiffness} {x_gamma:.17g} {friction:.17g}"
    return f"tangential linear_history {scene.tangential_stiffness:.17g} {x_gamma:.17g} {friction:.17g}"


def r_eff_wall(scene: ResolvedScene) -> float:
    """drumsweep's R_eff of the reference particle at the drum's wall, r R / (R - r) [m]."""
    return wall_radius(scene.radius, scene.drum_radius)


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
    # the overlap averaged with the torque impulse as weight (the spin change per step)
    kick = np.abs(np.diff(spin[:, 0]))
    middle = np.clip(0.5 * (overlap[1:] + overlap[:-1]), 0.0, None)
    torque_overlap = float(np.sum(middle * kick) / np.sum(kick)) if np.sum(kick) > 0 else 0.0
    # each component's total variation over the impact: the impulse of what changes it
    variation = {f"tv_{key}": float(np.abs(np.diff(series)).sum()) for key, series in (
        ("v1x", vel[:, 0, 0]), ("v1y", vel[:, 0, 1]), ("v2x", vel[:, 1, 0]), ("v2y", vel[:, 1, 1]),
        ("w1", spin[:, 0]), ("w2", spin[:, 1]))}
    return {"t_c": end - start, "e_n": -rel_out / rel_in, "overlap_max": float(overlap.max()),
            "overlap_torque": torque_overlap,
            "v1x": vel[-1, 0, 0], "v1y": vel[-1, 0, 1], "v2x": vel[-1, 1, 0], "v2y": vel[-1, 1, 1],
            "w1": spin[-1, 0], "w2": spin[-1, 1], **variation}


# --------------------------------------------------------------------------- pair collisions
def pair_scene(law: Law, rotating: bool, shape: str, steps_per_contact: float) -> ResolvedScene:
    """Two particles in a drum too large to touch, no gravity; sampled every step."""
    groups = {"drum": {"diameter": 1.0, "omega": 0.0}, "gravity": 0.0,
              "particles": {"count": 2, "rotating": rotating, "shape": shape},
              "outcome": {"early_stop": False, "max_end_factor": 1.0}}
    first = resolve(drumsweep_scene(law, time={"steps_per_contact": steps_per_contact}, **groups))
    dt = first.contact_time_pair / steps_per_contact
    # approach over ~6 steps, contact, ~6 steps after (3 t_c: a Hertz impact slower than the
    # scene's reference speed lasts longer, as v^-0.2)
    end = 3.0 * first.contact_time_pair + 12.0 * dt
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


def compared(label: str, quantity: str, key: str, fine: dict, coarse: dict, other: dict,
             scale: float, closed_form: float | None = None, extra: float = 0.0, note: str = "",
             unit: float = 1.0) -> Row:
    """The row of one quantity: drumsweep at dt (``fine``) and 2 dt (``coarse``), LAMMPS (``other``)."""
    tolerance = dt_tolerance(fine[key], coarse[key], scale, closed_form) + extra
    return Row(label, quantity, None if closed_form is None else unit * closed_form, unit * fine[key],
               unit * other[key], unit * tolerance, note)


def head_on(law: Law, executable: str, speeds: Sequence[float] = (0.05, 0.5, 2.0),
            steps_per_contact: float = 50.0) -> list[Row]:
    """Scene a: head-on collisions of two non-rotating spheres; t_c and e_n against the closed form
    (linear: pi / sqrt(k_n/m_eff - beta^2); Hertz: tau_c(alpha) (m_eff / k_h)^0.4 v^-0.2, e_n at every v)."""
    rows = []
    scene = pair_scene(law, False, "sphere", steps_per_contact)
    coarse_scene = pair_scene(law, False, "sphere", steps_per_contact / 2.0)
    for speed in speeds:
        label = f"a: head-on, v = {speed:g} m/s"
        if law.normal == "hertz":
            t_c, e_n = hertz_contact(scene.hertz_stiffness_pair, 0.5 * scene.mass, scene.hertz_damping_factor,
                                     speed)[0], \
                law.restitution
        elif not law.clamp_normal_force:
            t_c, e_n = scene.contact_time_pair, law.restitution
        else:
            t_c = e_n = None
        start = pair_start(scene, speed, 0.0, (0.0, 0.0))
        other = pair_lammps(law, scene, *start, executable)
        fine = pair_drumsweep(scene, *start)
        coarse = pair_drumsweep(coarse_scene, *pair_start(coarse_scene, speed, 0.0, (0.0, 0.0)))
        note = f"dt = {scene.dt:.3g} s = t_c/{fine['t_c'] / scene.dt:.3g}"
        rows.append(compared(label, "t_c [ms]", "t_c", fine, coarse, other, other["t_c"], t_c, unit=1e3, note=note))
        rows.append(compared(label, "e_n", "e_n", fine, coarse, other, 1.0, e_n))
        if law.normal == "hertz" and speed == speeds[len(speeds) // 2]:
            # what LAMMPS gives when handed e_n itself: Tsuji's fit eta(e_n) is not drumsweep's alpha(e_n)
            naive = dataclasses.replace(law, lammps_tsuji_given=law.restitution)
            e_naive = pair_lammps(naive, scene, *start, executable)["e_n"]
            rows.append(Row(label, f"e_n, LAMMPS given e = {law.restitution:g} as it is (not compared)", e_n,
                            fine["e_n"], e_naive, None, f"eta = {tsuji_alpha(law.restitution):.4g} against alpha = "
                            f"{scene.hertz_damping_factor:.4g}; compared: LAMMPS given e_L = "
                            f"{tsuji_restitution(scene.hertz_damping_factor):.4g}"))
    return rows


#: Oblique impacts of scene b: (label, speed [m/s], angle from the line of centres [deg], spins [rad/s],
#: gamma_s / drumsweep's default gamma_s).  With the default gamma_s a sticking contact is Coulomb-limited;
#: at 1/30 of it the shear force stays viscous (gamma_s |v_t| < mu |f_n|) for most of the contact.
OBLIQUE_CASES = (
    ("sliding", 0.5, 80.0, (0.0, 0.0), 1.0),  # tan 80 deg > 7 mu (1 + e_n) / 2: slides throughout
    ("sticking", 0.5, 5.0, (0.0, 0.0), 1.0),
    ("spinning", 0.3, 30.0, (40.0, -20.0), 1.0),
    ("viscous", 0.5, 30.0, (0.0, 0.0), 1.0 / 30.0),
)

#: Oblique impacts of the spring law, chosen so that no contact sticks again after sliding (where
#: LAMMPS's slip rule differs from drumsweep's default): "sliding" slides from the first touch to the
#: end; "sticking" has gamma_s = 1/30 of the default, so the first touch already sticks (gamma_s v_t <
#: mu gamma_n v_n, i.e. tan 30 deg < mu gamma_n / gamma_s = 53) and the spring's load k_t xi stays
#: below mu k_n h ((2/7) tan 30 deg = 0.16 < mu), until the contact unloads and slides off; the
#: normal force is clamped at 0 (limit_damping) so that the cap does not pass through zero and grow
#: again at the end.
SPRING_CASES = (
    ("sliding", 0.5, 80.0, (0.0, 0.0), 1.0),
    ("sticking", 0.5, 30.0, (0.0, 0.0), 1.0 / 30.0),
)

#: Spring-law impacts that slide and then stick again: there LAMMPS's slip rule (spring + dashpot
#: = the cap, drumsweep's slip_rule spring_and_dashpot) and drumsweep's default (spring = the cap)
#: part by gamma_s |v_t| at the slip, so the difference grows with gamma_s; run at the default
#: gamma_s (zeta_t = beta / omega0) and at 100 times it.  Compared under spring_and_dashpot, shown
#: (not compared) under spring.
SPRING_RESTICK_CASES = tuple(
    (f"{name}, gamma_s x {factor:g}", speed, angle, spins, factor)
    for factor in (1.0, 100.0)
    for name, speed, angle, spins in (("slides, then sticks", 0.5, 5.0, (0.0, 0.0)),
                                      ("spinning, slides, then sticks", 0.3, 30.0, (40.0, -20.0))))

#: Oblique impacts of the Mindlin law (its dashpot is set by zeta_t, not by a gamma_s factor).
MINDLIN_CASES = tuple(case for case in OBLIQUE_CASES if case[4] == 1.0)


def oblique(law: Law, executable: str, shape: str = "sphere", steps_per_contact: float = 200.0,
            cases: Sequence[tuple[str, float, float, tuple[float, float], float]] = OBLIQUE_CASES,
            compare: bool = True) -> list[Row]:
    """Scene b: oblique impacts of two rotating particles with friction; outgoing velocities and spins
    (without a tolerance unless ``compare``: the laws differ there by a known term)."""
    rows = []
    law = law if law.friction > 0 else dataclasses.replace(law, friction=0.5)
    for name, speed, angle_deg, spins, gamma_factor in cases:
        case_law = law
        if gamma_factor != 1.0:
            default = pair_scene(law, True, shape, steps_per_contact)
            gamma = default.tangential_damping_pair if default.tangential_law == "spring" else \
                default.tangential_damping
            case_law = dataclasses.replace(law, tangential_damping=gamma_factor * gamma)
        scene = pair_scene(case_law, True, shape, steps_per_contact)
        coarse_scene = pair_scene(case_law, True, shape, steps_per_contact / 2.0)
        gamma_s = scene.tangential_damping_pair if scene.tangential_law == "spring" else scene.tangential_damping
        label = (f"b: oblique {name} ({shape}s, mu = {law.friction:g}, gamma_s = {gamma_s:.3g} N s/m, "
                 f"v = {speed:g} m/s at {angle_deg:g} deg, w = {spins[0]:g}, {spins[1]:g} rad/s"
                 + (", f_n clamped" if law.clamp_normal_force else "") + ")")
        angle = math.radians(angle_deg)
        start = pair_start(scene, speed, angle, spins)
        before = {"v1x": start[1][0, 0], "v1y": start[1][0, 1], "v2x": 0.0, "v2y": 0.0, "w1": spins[0], "w2": spins[1]}
        other = pair_lammps(case_law, scene, *start, executable)
        fine = pair_drumsweep(scene, *start)
        coarse = pair_drumsweep(coarse_scene, *pair_start(coarse_scene, speed, angle, spins))
        overlap = max(other["overlap_torque"], fine["overlap_torque"])
        arm = 0.5 * overlap / scene.radius  # LAMMPS's torque arm r - h/2 against drumsweep's r
        for key, unit in (("v1x", "m/s"), ("v1y", "m/s"), ("v2x", "m/s"), ("v2y", "m/s"),
                          ("w1", "rad/s"), ("w2", "rad/s")):
            # the torque arm acts through the tangential force: on the spins and on the velocity
            # components along the tangent of the first touch (y), in proportion to the impulse that
            # changed them (their total variation); the normal components (x) only see it through
            # the turning of the normal during the contact, which is second order
            change = max(fine[f"tv_{key}"], abs(fine[key] - before[key])) if key[-1] != "x" else 0.0
            note = f"dt = t_c/{steps_per_contact:g}; h_T/2r = {arm:.2g}" if key == "v1x" else ""
            row = compared(label, f"{key} after [{unit}]", key, fine, coarse, other, speed, extra=arm * change,
                           note=note)
            rows.append(row if compare else row._replace(tolerance=None, note=(
                f"not compared: the slip rules differ (gamma_s / gamma_n = "
                f"{scene.tangential_damping_pair / scene.damping_pair:.3g})" if key == "v1x" else "")))
    return rows


def spring_oblique(law: Law, executable: str) -> list[Row]:
    """The spring law's oblique impacts (``SPRING_CASES``): the sliding one as it is, the sticking one
    with the normal force clamped at 0; and those that stick again (``SPRING_RESTICK_CASES``),
    compared only under LAMMPS's slip rule (slip_rule spring_and_dashpot)."""
    law = law if law.friction > 0 else dataclasses.replace(law, friction=0.5)
    restick = law.slip_rule == "spring_and_dashpot"
    return (oblique(law, executable, cases=SPRING_CASES[:1])
            + oblique(dataclasses.replace(law, clamp_normal_force=True), executable, cases=SPRING_CASES[1:])
            + oblique(law, executable, cases=SPRING_RESTICK_CASES, compare=restick))


#: Head-on impacts of spinning particles without friction (``spin_pair``): (label, speed [m/s],
#: spins [rad/s]).  The spins change by the rolling torque alone (the Coulomb cap mu |f_n| is 0).
SPIN_CASES = (
    ("in the spring's range", 0.3, (40.0, -20.0)),
    ("reaching the cap", 0.3, (200.0, -200.0)),
)

#: constant_torque's case: C_r |w_rel| stays far above the cap (C_r x 400 rad/s ~ 7e-4 N m against a cap
#: mu_r (r/2) |f_n| of at most ~1e-4 N m), and LAMMPS's stiff spring (k = k_n) loads k R_L^2 |w_rel| dt
#: ~ 1e-4 N m a step, against the cap's rise of ~1e-6 N m a step: both sit on the cap throughout.
CAP_CASES = (("on the cap", 0.3, (200.0, -200.0)),)


def spin_pair(law: Law, executable: str, cases: Sequence[tuple[str, float, tuple[float, float]]] = SPIN_CASES,
              steps_per_contact: float = 200.0) -> list[Row]:
    """Head-on impacts of two spinning spheres with mu = 0: the outgoing spins, changed by the rolling
    torque alone, and the rolling torque's impulse against its cap's, mu_r (r/2) J_n."""
    rows = []
    law = dataclasses.replace(law, friction=0.0)
    scene = pair_scene(law, True, "sphere", steps_per_contact)
    coarse_scene = pair_scene(law, True, "sphere", steps_per_contact / 2.0)
    for name, speed, spins in cases:
        label = (f"spin pair {name} (v = {speed:g} m/s head on, w = {spins[0]:g}, {spins[1]:g} rad/s, mu = 0, "
                 f"mu_r = {law.rolling_friction:g})")
        start = pair_start(scene, speed, 0.0, spins)
        other = pair_lammps(law, scene, *start, executable)
        fine = pair_drumsweep(scene, *start)
        coarse = pair_drumsweep(coarse_scene, *pair_start(coarse_scene, speed, 0.0, spins))
        # the largest spin change the rolling torque can make: its cap mu_r (r/2) |f_n| over the
        # normal impulse J_n = m_eff (1 + e_n) v, divided by I (the spring's range stays below it)
        cap = law.rolling_friction * 0.5 * scene.radius * 0.5 * scene.mass * (1.0 + law.restitution) * speed
        for data in (fine, coarse, other):
            data["dw1"] = data["w1"] - spins[0]
            data["cap_share"] = -data["dw1"] * scene.inertia / cap * math.copysign(1.0, spins[0] - spins[1])
        note = f"dt = t_c/{steps_per_contact:g}; cap impulse / I = {cap / scene.inertia:.4g} rad/s"
        rows.append(compared(label, "w1 after [rad/s]", "w1", fine, coarse, other, abs(spins[0]), note=note))
        rows.append(compared(label, "w2 after [rad/s]", "w2", fine, coarse, other, abs(spins[0])))
        rows.append(compared(label, "(w1 change) I / (mu_r r/2 J_n)", "cap_share", fine, coarse, other, 1.0))
    return rows


# --------------------------------------------------------------------------- one particle at the drum wall
def drum_scene(law: Law, omega: float, end: float, rotating: bool, steps_per_contact: float) -> ResolvedScene:
    return resolve(drumsweep_scene(
        law, drum={"omega": omega}, particles={"rotating": rotating},
        time={"end": end, "steps_per_contact": steps_per_contact},
        outcome={"early_stop": False, "max_end_factor": 1.0}))


def turning_drum(law: Law, scene: ResolvedScene, first: int, theta: str | None = None) -> str:
    """LAMMPS's lines of the particles' laws, the drum turning at ``scene.omega`` from step ``first``
    (its angle 0 one step before), gravity, the integrator and the step count reset to ``first``.
    ``theta``: the line of the drum's angle ``v_theta`` instead (a ramped drum)."""
    if theta is None:
        theta = f"variable theta equal {scene.omega:.17g}*(step-{first - 1})*dt\n"
    return (f"pair_style granular\n{pair_coeff(law, scene)}\n" + theta
            + f"region drum cylinder z 0 0 {scene.drum_radius:.17g} INF INF side in rotate v_theta 0 0 0 0 0 1\n"
            + f"fix wall all wall/gran/region granular {wall_coeff(law, scene)} region drum\n"
            + f"fix gravity all gravity {scene.gravity:.17g} vector 0 -1 0\n"
            + lammps_integrator(scene) + f"reset_timestep {first}\n")


def drum_lammps(law: Law, scene: ResolvedScene, pos, vel, spin, executable: str) -> dict[str, np.ndarray]:
    """One particle in the drum, dumped at drumsweep's samples: {time, x, y, vx, vy, w} (one atom)."""
    drum = scene.drum_radius
    # The region's velocity is its angle's difference from the previous step, and 0 at step 0.
    # Counting from step `first` > 0 (with the angle 0 one step before it) gives it Omega already at
    # the start, as drumsweep's wall has; a multiple of the sample interval keeps the dumps on its samples.
    first = scene.steps_per_sample
    script = (lammps_header(1.2 * drum, scene.dt) + lammps_atoms(scene, pos, vel, spin)
              + turning_drum(law, scene, first) + lammps_dump(scene.steps_per_sample, scene.n_steps))
    data = run_lammps(script, executable)
    return {"time": (data["step"] - first) * scene.dt, "x": data["x"][:, 0], "y": data["y"][:, 0],
            "vx": data["vx"][:, 0], "vy": data["vy"][:, 0], "w": data["omegaz"][:, 0]}


def drumsweep_trace(scene: ResolvedScene, start: tuple[np.ndarray, np.ndarray, np.ndarray]) -> dict[str, np.ndarray]:
    """drumsweep's run of one particle, as ``drum_lammps`` returns LAMMPS's."""
    run = engine.simulate(scene, *start)
    if run.outcome["status"] != "ok":
        raise RuntimeError(f"drumsweep run failed: {run.outcome['failure_reason']}")
    t = run.trajectory
    return {"time": t.time, "x": t.position[:, 0, 0], "y": t.position[:, 0, 1], "vx": t.velocity[:, 0, 0],
            "vy": t.velocity[:, 0, 1], "w": t.spin[:, 0]}


def wall_impact_measures(scene: ResolvedScene, trace: dict[str, np.ndarray]) -> dict[str, float]:
    """t_c from the zero crossings of the wall overlap, e_n from the radial speeds before and after."""
    dist = np.hypot(trace["x"], trace["y"])
    overlap = dist + scene.radius - scene.drum_radius
    radial = (trace["x"] * trace["vx"] + trace["y"] * trace["vy"]) / dist
    start, end = crossing(trace["time"], overlap, True), crossing(trace["time"], overlap, False)
    return {"t_c": end - start, "e_n": -radial[-1] / radial[0]}


def wall_impact_scene(law: Law, steps_per_contact: float, speed: float) -> ResolvedScene:
    """A radial impact on the drum wall (g = 0, mu_w = 0, drum at rest), sampled every step; dt from
    the scene's own contact time (at its reference impact speed)."""
    groups = {"drum": {"omega": 0.0}, "gravity": 0.0, "particles": {"rotating": False},
              "outcome": {"early_stop": False, "max_end_factor": 1.0}}
    law = dataclasses.replace(law, wall_friction=0.0)
    first = resolve(drumsweep_scene(law, time={"steps_per_contact": steps_per_contact}, **groups))
    dt = first.contact_time_wall / steps_per_contact
    t_c = hertz_contact(first.hertz_stiffness, first.mass, first.hertz_damping_factor, speed)[0] \
        if law.normal == "hertz" else first.contact_time_wall
    end = t_c + 12.0 * dt
    return resolve(drumsweep_scene(law, time={"dt": dt, "sample_interval": dt, "end": end}, **groups))


def wall_impact(law: Law, executable: str, speeds: Sequence[float] = (0.1, 0.5, 1.5),
                steps_per_contact: float = 50.0) -> list[Row]:
    """Radial impacts on the drum wall: t_c and e_n against the closed form.  At the wall LAMMPS's Hertz
    spring k sqrt(h R_L) h has R_L = r 2R/(2R - r), so k = k_h / sqrt(R_L) there (``wall_coeff``)."""
    rows = []
    for speed in speeds:
        scene = wall_impact_scene(law, steps_per_contact, speed)
        coarse_scene = wall_impact_scene(law, steps_per_contact / 2.0, speed)
        measures = []
        for s in (scene, coarse_scene):
            gap = 5.5 * speed * s.dt  # the contact starts mid-step
            start = (np.array([[0.0, -(s.drum_radius - s.radius - gap)]]), np.array([[0.0, -speed]]), np.zeros(1))
            measures.append(wall_impact_measures(s, drumsweep_trace(s, start)))
            if s is scene:
                other = wall_impact_measures(s, drum_lammps(law, s, *start, executable))
        fine, coarse = measures
        if law.normal == "hertz":
            t_c, e_n = hertz_contact(scene.hertz_stiffness, scene.mass, scene.hertz_damping_factor, speed)[0], \
                law.restitution
        else:
            t_c, e_n = scene.contact_time_wall, law.restitution
        label = f"wall impact, v = {speed:g} m/s (radial, g = 0, mu_w = 0)"
        note = (f"dt = {scene.dt:.3g} s = t_c/{fine['t_c'] / scene.dt:.3g}; R_L = "
                f"{1e3 * lammps_wall_radius(scene.radius, scene.drum_radius):.4g} mm")
        rows.append(compared(label, "t_c [ms]", "t_c", fine, coarse, other, other["t_c"], t_c, unit=1e3, note=note))
        rows.append(compared(label, "e_n", "e_n", fine, coarse, other, 1.0, e_n))
    return rows


def rolling_wall_scene(law: Law, end: float, steps_per_contact: float) -> ResolvedScene:
    return resolve(drumsweep_scene(
        law, drum={"omega": 0.0}, particles={"rotating": True},
        time={"end": end, "steps_per_contact": steps_per_contact, "sample_interval": 1e-3},
        outcome={"early_stop": False, "max_end_factor": 1.0}))


#: The rolling wall scene: (start angle from the bottom [deg], simulated time [s], sample times
#: compared [s]).  The particle starts at rest 10 um off the wall, so it lands and then rolls.
ROLLING_WALL = (30.0, 0.6, (0.1, 0.2, 0.4, 0.6))


def rolling_wall(law: Law, executable: str, steps_per_contact: float = 50.0) -> list[Row]:
    """A rotating sphere dropped (from 10 um) onto the wall of a drum at rest at ``ROLLING_WALL``'s
    angle; it rolls down and swings about the bottom, braked by the rolling torque (capped at
    mu_r r |f_n|, LAMMPS: mu_r r / R_L at its R_eff R_L).  Its angle and spin at the sample times."""
    angle_deg, end, times = ROLLING_WALL
    rows = []
    traces = []
    for spc in (steps_per_contact, steps_per_contact / 2.0):
        scene = rolling_wall_scene(law, end, spc)
        phi = math.radians(angle_deg)
        centre = scene.drum_radius - scene.radius - 1e-5
        start = (np.array([[centre * math.sin(phi), -centre * math.cos(phi)]]), np.zeros((1, 2)), np.zeros(1))
        traces.append(drumsweep_trace(scene, start))
        if spc == steps_per_contact:
            fine_scene = scene
            other = drum_lammps(law, scene, *start, executable)
    label = (f"rolling wall (sphere dropped at {angle_deg:g} deg, drum at rest, mu_w = {law.wall_friction:g}, "
             f"mu_r = {law.rolling_friction:g})")

    def at(trace: dict[str, np.ndarray]) -> dict[str, float]:
        out = {}
        for time in times:
            k = int(np.argmin(np.abs(trace["time"] - time)))
            out[f"phi {time:g}"] = math.degrees(math.atan2(trace["x"][k], -trace["y"][k]))
            out[f"w {time:g}"] = trace["w"][k]
        return out

    fine, coarse, lammps = at(traces[0]), at(traces[1]), at(other)
    note = (f"dt = t_c/{fine_scene.contact_time_wall / fine_scene.dt:.3g}; R_L = "
            f"{1e3 * lammps_wall_radius(fine_scene.radius, fine_scene.drum_radius):.4g} mm")
    for time in times:
        rows.append(compared(label, f"phi at {time:g} s [deg]", f"phi {time:g}", fine, coarse, lammps, angle_deg,
                             note=note))
        rows.append(compared(label, f"w at {time:g} s [rad/s]", f"w {time:g}", fine, coarse, lammps, 10.0))
        note = ""
    return rows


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
    t = drumsweep_trace(scene, start)
    return drum_measures(scene, t["time"], t["x"], t["y"])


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
    for omega, wall_friction, rotating, end, what in cases:
        case_law = dataclasses.replace(law, wall_friction=wall_friction)
        label = (f"c: drum, Omega = {omega:g} rad/s, mu_w = {wall_friction:g}, "
                 f"{'rotating' if rotating else 'non-rotating'}, {end:g} s")
        scene = drum_scene(case_law, omega, end, rotating, steps_per_contact)
        start = engine.start_state(scene)
        trace = drum_lammps(case_law, scene, *start, executable)
        other = drum_measures(scene, trace["time"], trace["x"], trace["y"])
        fine = drum_drumsweep(scene, start)
        coarse_scene = drum_scene(case_law, omega, end, rotating, steps_per_contact / 2.0)
        coarse = drum_drumsweep(coarse_scene, engine.start_state(coarse_scene))
        note = f"dt = t_c/{scene.contact_time_wall / scene.dt:.3g}"
        if what == "oscillation":
            keys: tuple[tuple[str, float], ...] = (("mean_deg", 90.0), ("amplitude_deg", 90.0))
        else:
            keys = (("orbit_rate", 1.0),) if fine["centrifugal"] else ()
        for key, scale in keys:
            rows.append(compared(label, key, key, fine, coarse, other, scale, note=note))
            note = ""
        rows.append(Row(label, "centrifugal (1 = yes)", None, fine["centrifugal"], other["centrifugal"], 0.0, note))
    return rows


# --------------------------------------------------------------------------- tables
#: The paper law's scenes (``--scenes`` picks among them).
SCENES: dict[str, Callable[[Law, str], list[Row]]] = {"a": head_on, "b": oblique, "c": drum}

PAPER = Law()
SPRING = Law(tangential="spring", friction=0.5)
SPRING_AND_DASHPOT = Law(tangential="spring", friction=0.5, slip_rule="spring_and_dashpot")
HERTZ = Law(normal="hertz")
MINDLIN = Law(normal="hertz", tangential="spring", friction=0.5, youngs_modulus=1.0e7, poisson_ratio=0.3,
              slip_rule="spring_and_dashpot")
EPSD = Law(rolling="epsd", rolling_friction=0.05)
CONSTANT_TORQUE = Law(rolling="constant_torque", rolling_friction=0.05)


def mindlin_checks(law: Law, executable: str) -> list[Row]:
    """The Hertz-Mindlin law from E and nu: head-on pair and wall impacts (each contact's own k_h),
    oblique pair impacts with friction and spin, and a sphere rolling down the wall (Mindlin at the wall)."""
    frictionless = dataclasses.replace(law, friction=0.0)
    return (head_on(frictionless, executable) + wall_impact(frictionless, executable)
            + oblique(law, executable, cases=MINDLIN_CASES)
            + rolling_wall(dataclasses.replace(law, wall_friction=0.5), executable))


#: Each law checked, by name: (law, its scenes).  The paper's scenes are ``SCENES``.
CHECKS: dict[str, tuple[Law, tuple[Callable[[Law, str], list[Row]], ...]]] = {
    "paper": (PAPER, (head_on, oblique, drum)),
    "spring": (SPRING, (spring_oblique,)),
    "spring_and_dashpot": (SPRING_AND_DASHPOT, (spring_oblique,)),
    "hertz": (HERTZ, (head_on, wall_impact)),
    "mindlin": (MINDLIN, (mindlin_checks,)),
    "epsd": (EPSD, (spin_pair, lambda law, lmp: rolling_wall(dataclasses.replace(law, rolling_friction=0.2), lmp))),
    "constant_torque": (CONSTANT_TORQUE, (lambda law, lmp: spin_pair(law, lmp, cases=CAP_CASES),)),
}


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
        ok = {True: "yes", False: "**NO**", None: "–"}[row.ok]
        case = row.scene if row.scene != previous else ""
        previous = row.scene
        out.append(f"| {case} | {row.quantity} | {fmt(row.closed_form)} | {fmt(row.drumsweep)} | {fmt(row.lammps)} "
                   f"| {fmt(row.difference)} | {fmt(row.tolerance)} | {ok} | {row.note} |")
    return "\n".join(out)


def run_checks(names: Sequence[str], scenes: Sequence[str], executable: str) -> dict[str, list[Row]]:
    """{law name: rows} of the named checks; the paper's law runs ``scenes`` of ``SCENES``."""
    results = {}
    for name in names:
        law, functions = CHECKS[name]
        if name == "paper":
            functions = tuple(SCENES[key] for key in scenes)
        rows: list[Row] = []
        for function in functions:
            rows.extend(function(law, executable))
        results[law.name] = rows
    return results


def main(argv: Sequence[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--laws", default="all", help=f"comma-separated subset of {', '.join(CHECKS)}, or 'all'")
    parser.add_argument("--scenes", default="a,b,c", help="the paper law's scenes: comma-separated subset of a, b, c")
    parser.add_argument("--write-docs", action="store_true", help=f"rewrite {DOC} (run from the repository)")
    parser.add_argument("--protocols", action="store_true",
                        help="compare the drive protocols (impulsive, spin_up) on one shared placement instead")
    args = parser.parse_args(argv)
    executable = lammps_executable()
    if executable is None:
        print("lmp not found on PATH (set LAMMPS_EXECUTABLE); nothing to compare", file=sys.stderr)
        return 2
    if args.protocols:
        return protocols_main(executable, args.write_docs)
    names = list(CHECKS) if args.laws == "all" else [s.strip() for s in args.laws.split(",") if s.strip()]
    unknown = [name for name in names if name not in CHECKS]
    if unknown:
        print(f"--laws: unknown {', '.join(unknown)}; use {', '.join(CHECKS)} or all", file=sys.stderr)
        return 2
    scenes = [s.strip() for s in args.scenes.split(",") if s.strip()]
    began = datetime.datetime.now()
    results = run_checks(names, scenes, executable)
    seconds = (datetime.datetime.now() - began).total_seconds()
    failed = 0
    for name, rows in results.items():
        print(f"\n## {name}\n")
        print(table(rows))
        failed += sum(row.ok is False for row in rows)
    print(f"\n{failed} quantities outside tolerance; {seconds:.0f} s")
    if args.write_docs:
        write_docs(results, executable, seconds, names, scenes)
        print(f"wrote {DOC}")
    return 1 if failed else 0


def protocols_main(executable: str, write: bool) -> int:
    """``--protocols``: the drive protocols in both codes (``lammps_protocols``); exit code 1 when
    the codes' smallest centrifugal N of the spin-up differs."""
    from . import lammps_protocols as protocols

    began = datetime.datetime.now()
    rows = protocols.compare(executable)
    seconds = (datetime.datetime.now() - began).total_seconds()
    print(protocols.table(rows))
    if write:
        protocols.write_section(DOC, rows, _stamp("--protocols --write-docs", seconds, executable))
        print(f"wrote the drive protocol section of {DOC}")
    return 0 if protocols.critical(rows, "spin_up", "drumsweep") == protocols.critical(rows, "spin_up", "lammps") else 1


def _stamp(flags: str, seconds: float, executable: str) -> str:
    return (f"Generated by `python scripts/lammps_crosscheck.py {flags}` ({datetime.date.today().isoformat()}, "
            f"{seconds:.0f} s on {platform.node() or 'this machine'}; LAMMPS {lammps_version(executable)})")


def write_docs(results: dict[str, list[Row]], executable: str, seconds: float, names: Sequence[str],
               scenes: Sequence[str]) -> None:
    """Rewrite the page from the laws' results, keeping its generated drive protocol section."""
    from .lammps_protocols import BLOCK

    tables = "\n".join(f"### {name}\n\n{table(rows)}\n" for name, rows in results.items())
    stamp = (_stamp("--write-docs", seconds, executable)[:-1]
             + f"; laws {','.join(names)}; the paper's scenes {','.join(scenes)}).  Do not edit by hand.")
    text = DOC_TEXT.replace("{stamp}", stamp).replace("{tables}", tables)
    kept = generated_block(DOC.read_text(), BLOCK) if DOC.exists() else None
    DOC.write_text(text if kept is None else text.rstrip("\n") + "\n\n" + kept + "\n")


DOC_TEXT = r"""# drumsweep against LAMMPS

{stamp}

drumsweep's contact laws and time step are checked against an independent DEM code, LAMMPS
(GRANULAR package: `pair_style granular`, `fix wall/gran/region`), on the same scenes: each
scene runs in both codes at the same dt from the same start, and one function measures both
trajectories.  How the scenes, the mapping of each law and the tolerances are built is in the
docstring of `drumsweep/bench/lammps.py`; `tests/test_lammps_crosscheck.py` runs every law's
scenes (the paper's drum scene c marked slow) whenever `lmp` is on PATH.  Run one law with
`python scripts/lammps_crosscheck.py --laws hertz` (paper, spring, spring_and_dashpot, hertz, mindlin,
epsd, constant_torque).

## What agrees, and what differs

The paper's law (linear spring-dashpot, viscous tangential force capped by Coulomb):

- **Head-on collisions (a)** and **one particle in the drum (c)**: the two codes agree to
  round-off (1e-13 and below) at dt = t_c/50: same force law, same velocity-Verlet step (kick,
  drift, forces at the new position and the half-step velocity, kick).  Both lie within their
  time-step error of the closed forms t_c = pi / sqrt(k_n/m_eff - beta^2) and e_n.
- **Oblique impacts with friction and spin (b)**: the velocities agree to round-off while the
  contact slides; the spins differ by LAMMPS's torque arm.  LAMMPS applies the tangential force
  of a pair at r - h/2 from each centre (`dist_to_contact = radi - 0.5*delta` in
  `pair_granular.cpp`), drumsweep at r (the paper's law: torque r F_s on each partner).  The
  measured spin difference of the sliding impact is h_T/2r times the spin change (0.15 %, h_T
  the torque-weighted mean overlap); where the contact ends sticking the difference is smaller,
  since the final spin is then set by the rolling condition.  At the drum wall both codes use r.
- The **centrifugal outcome** near the threshold (mu_w = 0.9, Omega = 15, 15.5 not; 15.75, 16.5
  centrifugal in both) is the same, though the runs with flights (15, 15.5 rad/s) are the
  kind whose details depend on every collision.

The laws beyond the paper (`contact.normal`, `contact.tangential`, `contact.rolling_*`; see
docs/contact-laws.md):

- **Hertz** agrees to round-off (< 1e-13), head on between two particles at 0.05-2 m/s and in
  radial impacts on the drum wall at 0.1-1.5 m/s, and both codes lie within their time-step
  error of the closed form t_c = tau_c(alpha) (m_eff/k_h)^0.4 v^-0.2 and of e_n = 0.9 at every
  speed.  The mapping that makes the laws the same: `hertz k_h/sqrt(R_L) e_L damping tsuji`.
  LAMMPS's `tsuji` dashpot eta sqrt(m_eff k sqrt(h R_L)) is drumsweep's alpha sqrt(m_eff k_h)
  h^0.25 exactly, but LAMMPS computes eta from the restitution it is given by Tsuji's
  polynomial fit, which is not drumsweep's alpha(e_n): given e_L with fit(e_L) = alpha (0.862 for
  e_n = 0.9) the two coincide; given 0.9 itself LAMMPS bounces with e_n = 0.928 (row "as it is"
  below).  (`damping viscoelastic` scales as h^0.5, `velocity` not at all: neither is the form.)
  At the drum wall LAMMPS's R_eff is R_L = r 2R/(2R - r) = 5.263 mm (the region reports the
  curvature radius -2R), so its k there is k_h/sqrt(R_L) too.
- **Tangential spring** (`linear_history k_t x_gamma mu`, mu_static = mu): an impact that slides
  throughout and one that sticks until the contact unloads agree as the paper's law does (the
  sliding one to round-off in its velocities; the spins, and the sticking one's tangential
  velocities, within the torque-arm term).  Where a contact slides and then sticks again the
  codes differ by drumsweep's default slip rule: on slip LAMMPS sets the spring to cap -
  gamma_s |v_t| (spring + dashpot = the cap), drumsweep's `slip_rule: spring` to the cap (the
  spring alone, docs/contact-laws.md).  With the spring law's own dashpot (zeta_t = 0.034,
  gamma_s/gamma_n = 0.29 for a pair) this changes the outgoing spins by 0.014-0.015 rad/s; at
  100 times that gamma_s by 3.4-14 rad/s (the rows "not compared" below).  With
  `slip_rule: spring_and_dashpot` drumsweep's rule is LAMMPS's, and the same impacts agree within
  the torque-arm term at both gamma_s (the tables with slip_rule spring_and_dashpot), so the
  difference is this rule and nothing else.  drumsweep's static friction above the dynamic one has
  no LAMMPS counterpart.
- **Hertz-Mindlin from E and nu**: LAMMPS's `hertz/material` for the pairs (its own E* and R_eff)
  and `hertz` with drumsweep's k_h of the concave wall at the wall give the same head-on and wall
  impacts to round-off, at each contact's own k_h (the wall's 1.49 times the pair's for D/d = 10).
  Mindlin's spring (`mindlin NULL x_gamma mu` for pairs, LAMMPS's 8 G*; `mindlin 8 G* sqrt(R_eff/R_L)
  x_gamma mu` at the wall) with its dashpot as a multiple of the Tsuji one agrees to round-off in a
  sphere rolling down the drum's wall and in the velocities of a sliding pair impact; the spins, and
  the impacts that stick, within the torque-arm term (measured: the difference scales as the
  overlap, E^-0.4, over E = 1e7-1e9 Pa).
- **Rolling, epsd**: `rolling sds k_r/R_L^2 C_r/R_L^2 mu_r r_eff/R_L` (LAMMPS's rolling
  displacement is R_L times the relative rotation, and its torque R_L F_r) gives drumsweep's
  torque stiffness, dashpot and cap mu_r r_eff |f_n|.  With rolling_damping = 0 the laws are the
  same, and spinning pairs (in the spring's range and reaching the cap) and a sphere rolling down
  the wall of a drum at rest and swinging to a hold agree to 1e-12.  With a dashpot they differ:
  LAMMPS caps spring + dashpot, drumsweep caps the spring and adds the dashpot below the cap.
  LAMMPS's wall takes the particle's spin alone as the rolling rate, drumsweep w - Omega: the
  wall scene has the drum at rest.
- **Rolling, constant_torque** has no LAMMPS counterpart (LAMMPS has one rolling model, the
  spring-slider `sds`).  On its cap it is -mu_r r_eff |f_n| sign(w_rel), which `sds` with a
  stiff spring gives too once the spring has yielded: a spinning pair kept on the cap agrees to
  round-off.  Below the cap drumsweep's torque stops the relative rolling within a step (a static
  friction of rolling, no spring) where `sds` holds elastically: different laws, not compared.
- **The friction cap**: LAMMPS caps friction at mu |F_n,tot|, also while the dashpot pulls;
  every scene here sets drumsweep's `friction_cap: absolute`, the same rule.  drumsweep's default
  beyond the paper's laws, `compressive` (mu max(f_n, 0)), has no LAMMPS counterpart unless the
  normal force is clamped (`limit_damping`).

## The mapping

- f_n = k_n h + gamma_n dh/dt: `hooke k_n gamma_n damping velocity`; `clamp_normal_force`
  (f_n >= 0) is `limit_damping`.
- f_n = k_h h^1.5 + alpha sqrt(m_eff k_h) h^0.25 dh/dt: `hertz k_h/sqrt(R_L) e_L damping tsuji`,
  fit(e_L) = alpha; R_L = r/2 for a pair, r 2R/(2R - r) at the drum wall.
- F_s = -sign(v_t) min(gamma_s abs(v_t), mu abs(f_n)): `tangential linear_nohistory x_gamma mu`,
  x_gamma = gamma_s / gamma_n (under Hertz no x_gamma gives a constant gamma_s: LAMMPS's is
  x_gamma times the h^0.25 dashpot; the Hertz scenes are frictionless).
- the spring law: `tangential linear_history k_t x_gamma mu`, exactly with `slip_rule:
  spring_and_dashpot`.
- k_h from E and nu: pairs `hertz/material E e_L nu damping tsuji`; the wall `hertz
  k_h/sqrt(R_L) e_L damping tsuji` with k_h = 4/3 E* sqrt(r R / (R - r)).
- Mindlin: `tangential mindlin NULL x mu` (pairs), `tangential mindlin 8 G* sqrt(r R / (R - r) /
  R_L) x mu` (the wall), x = gamma_t / (alpha sqrt(m_eff k_h) h^0.25), drumsweep's
  `mindlin_damping_scale`.
- `friction_cap: absolute` is LAMMPS's cap; `compressive` only with `limit_damping`.
- epsd: `rolling sds k_r/R_L^2 C_r/R_L^2 mu_r r_eff/R_L` (C_r = 0 for the laws to coincide);
  constant_torque on its cap: `rolling sds k_n 0 mu_r r_eff/R_L`.
- the drum wall at Omega D/2: `region drum cylinder z 0 0 D/2 INF INF side in rotate v_theta
  0 0 0 0 0 1` with theta = Omega t, and `fix wall/gran/region granular <model> region drum`.
- sphere (I = 2/5 m r^2), disk (I = 1/2 m r^2), non-rotating: `fix nve/sphere`,
  `fix nve/sphere disc`, `fix nve`; gravity: `fix gravity all gravity g vector 0 -1 0`.

Details that matter:

- LAMMPS's default damping model is `viscoelastic` (coefficient times m_eff sqrt(h R_eff)); only
  `damping velocity` gives drumsweep's constant gamma_n.
- `linear_nohistory` multiplies its x_gamma by the normal damping prefactor, so gamma_s is
  tied to gamma_n: e_n = 1 (gamma_n = 0) has no LAMMPS counterpart with shear damping.
- `fix wall/gran ... zcylinder R shear x v` does not turn the drum: in `post_force` the wall
  velocity starts as (v, 0, 0) for `shear x` and the rotating-cylinder term
  `vwall[0] += vshear*y/r; vwall[1] += -vshear*x/r` is added on top, and accumulates over
  the atoms of a step (vwall is not reset per atom).  The rotating region has none of this:
  `Region::velocity_contact` gives Omega x (contact point), the contact point on the wall.
- The region's angular velocity is the difference of its angle between steps and is 0 at
  step 0, so a LAMMPS run that starts at step 0 begins with the wall at rest for the first
  force evaluation.  The script starts LAMMPS at step N > 0 with theta = Omega (step - N + 1) dt.
- LAMMPS's setup (step 0) does not advance a contact's history, drumsweep's first force
  evaluation does; the wall scenes of the laws with a history start the particle off the wall.
- A 2D LAMMPS sphere keeps the 3D inertia 2/5 m r^2 unless `fix nve/sphere disc` is used;
  masses are set per atom from drumsweep's resolved scene, so LAMMPS's density conventions in
  2D play no part.
- drumsweep's stability guard fails a run faster than 20 times its physical speed bound
  (0.1 m/s + the wall's speed + a fall across the drum): 2 m/s in the frictionless g = 0
  scenes, hence their largest impact speeds.

## LAMMPS's definitions of the laws

Read from `src/GRANULAR/pair_granular.cpp` and `fix_wall_gran.cpp` of the LAMMPS version above
(the pre-2023 monolithic code; later versions moved it into `gran_sub_mod_*.cpp`) and checked
on the installed binary with one-step force probes and the tables below.  Notation: n the unit
normal from j to i, delta the overlap, R_eff = r_i r_j / (r_i + r_j), m_eff = m_i m_j /
(m_i + m_j), v_t the relative tangential velocity of the contact points, F_n,tot the total
normal force (elastic + damping), F_crit = abs(F_n,tot).

**Normal.**
- `hooke k_n eta`: F_ne = k_n delta.
- `hertz k_n eta`: F_ne = k_n delta a, a = sqrt(delta R_eff) (i.e. k_n sqrt(R_eff) delta^{3/2}).
- `hertz/material E eta nu`: as `hertz` with k_n = 4/3 E*, E* = E / (2 (1 - nu^2)) for equal
  materials (probe: F = 0.036630 N at delta = 1e-4 m, R_eff = 2.5 mm, E = 1e6 Pa, nu = 0.3).
- damping F_damp = -eta_p (v_rel . n), with eta_p = eta (`velocity`), eta m_eff
  (`mass_velocity`), eta a m_eff (`viscoelastic`, the default), or eta sqrt(m_eff k_n,eff)
  (`tsuji`; k_n,eff = k_n for hooke, k_n a for Hertz; the eta given is read as a restitution e
  and converted by Tsuji's fit eta = 1.2728 - 4.2783 e + 11.087 e^2 - 22.348 e^3 + 27.467 e^4
  - 18.022 e^5 + 4.8218 e^6).
- `limit_damping`: F_n,tot = max(F_ne + F_damp, 0).

**Tangential** (gamma_t = x_gamma eta_p in every model):
- `linear_nohistory x_gamma mu`: F_t = -min(gamma_t abs(v_t), mu F_crit) v_t / abs(v_t).
- `linear_history k_t x_gamma mu` (Cundall-Strack): history xi, each step (not in setup) first
  rotated into the tangent plane (projected and rescaled to its old length; in 2D the same as
  drumsweep's scalar xi along t), then xi += v_t dt; F_t = -k_t xi - gamma_t v_t; if
  abs(F_t) > mu F_crit: F_t rescaled to mu F_crit and xi = -(mu F_crit F_t/abs(F_t) +
  gamma_t v_t) / k_t.  xi is updated with the half-step velocity before the force is computed,
  and reset to 0 when the contact opens.
- `mindlin k_t x_gamma mu`: as `linear_history` with the stiffness k_t a (a = sqrt(delta R_eff));
  `mindlin_rescale` also scales xi by a_now / a_before when the contact unloads.
- torque on i and on j: -(r - delta/2) n x F_t for a pair; -r n x F_t at a wall.

**Rolling** (`rolling sds k_r gamma_r mu_r`; the only rolling model): rolling velocity
v_roll = R_eff (omega_i - omega_j) x n (at a wall omega_i alone); history xi_r += v_roll dt
(rotated into the tangent plane as xi); F_r = -k_r xi_r - gamma_r v_roll; if
abs(F_r) > mu_r F_crit: F_r rescaled to mu_r F_crit and xi_r = -(mu_r F_crit F_r/abs(F_r) +
gamma_r v_roll) / k_r.  Torque R_eff n x F_r on i, its negative on j (R_eff undeformed, no
r - delta/2); so the largest rolling torque is mu_r R_eff F_crit.  k_r = 0 is not usable
(LAMMPS divides by k_r when the slider yields).

**Walls.**  `fix wall/gran/region` uses the same formulas with m_eff = m and the wall's
velocity at the contact point.  Its R_eff at the inside of the drum is r 2R/(2R - r) = 5.26 mm
for r = 5 mm, R = 50 mm (probe: hertz k_n = 1000, delta = 1e-4 m gives F = 7.2548e-5 N), not
the geometric r R/(R - r) = 5.56 mm: the Hertz force and the rolling torque at the drum wall
depend on it, and the mapping divides by it.

## Tables

Rows marked "–" in the ok column are shown, not compared: a known difference of definitions,
stated in their note and above.

{tables}
"""


if __name__ == "__main__":
    sys.exit(main())
