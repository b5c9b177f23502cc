"""Chatter of a packed pile beyond the tangential stability limit, and the detector.

Beyond the tangential limit a run rarely blows up: the Coulomb cap holds the shear force and
the spin chatters (its per-step increment flips sign).  :func:`sign_flip_fraction` counts the
flips; :func:`measure` runs a settled pile sampled at every step at several gamma_s set past
the config check; :func:`contact_network_rates` gives the fastest modes of the pile's actual
contact network (numpy eigenvalues) to compare with what the limits assume.
"""
from __future__ import annotations

import dataclasses
import math
from typing import Any

import numpy as np

from .. import engine
from ..scene import ResolvedScene, SceneError
from .common import DEFAULT_STEPS_PER_CONTACT, build, force_tangential_damping
from .markdown import fmt, percent, table

#: Pile of the chatter measurement: rotating spheres, mu = mu_w = 0.5, settled, then run
#: ``CHATTER_RUN`` s sampled at every step.  Resting (Omega 0) is the hardest case: every
#: contact sticks, so every contact's viscous shear acts; Omega 20 shears the pile.
CHATTER_PILE = {"particles.count": 36, "particles.rotating": True, "contact.friction": 0.5,
                "contact.wall_friction": 0.5, "outcome.early_stop": False}
CHATTER_RUN = 0.05  # [s]; ~3000 steps
#: A run chatters when more than this fraction of its spin increments flip sign.
CHATTERING = 0.1
def sign_flip_fraction(series: np.ndarray) -> float:
    """Fraction of steps at which the per-step increment of ``series`` (steps, particles) flips sign.

    Counted over the (step, particle) pairs whose two consecutive increments are both nonzero
    (a particle without contact has a zero spin increment); nan if there are none.  A smooth
    motion flips at its extrema only; a contact beyond its stability limit whose shear force is
    held by the Coulomb cap flips every step (chatter).
    """
    increment = np.diff(np.asarray(series, dtype=np.float64), axis=0)
    before, after = increment[:-1], increment[1:]
    counted = (before != 0.0) & (after != 0.0)
    total = int(counted.sum())
    return float(((before * after) < 0.0).sum() / total) if total else math.nan


def sampled_every_step(scene: ResolvedScene) -> ResolvedScene:
    """The same run sampled after every step (the step sequence, and so the physics, is unchanged)."""
    return dataclasses.replace(scene, steps_per_sample=1, sample_interval=scene.dt)


def tangential_velocity(position: np.ndarray, velocity: np.ndarray) -> np.ndarray:
    """v.e_phi about the drum centre [m/s] for arrays (..., 2)."""
    radius = np.hypot(position[..., 0], position[..., 1])
    return (position[..., 0] * velocity[..., 1] - position[..., 1] * velocity[..., 0]) / radius


def chatter(scene: ResolvedScene, start) -> dict[str, Any]:
    """Run ``scene`` from ``start`` sampled every step (no limit check); sign-flip fractions of the
    spin increment and of the tangential velocity increment, and the run status."""
    result = engine.simulate(sampled_every_step(scene), *start, check_limits=False)
    tr = result.trajectory
    return {"spin_flips": sign_flip_fraction(tr.spin),
            "tangential_flips": sign_flip_fraction(tangential_velocity(tr.position, tr.velocity)),
            "status": result.outcome["status"], "steps": int(result.outcome["steps"])}


def contact_network_rates(scene: ResolvedScene, pos: np.ndarray, tolerance: float = 0.0) -> dict[str, float]:
    """Largest eigenvalues of M^-1 K (normal) and M^-1 C (shear) of the contacts of ``pos`` (numpy).

    K = k_n sum_c b_c b_c^T over every contact, C = gamma_s sum_c t_c t_c^T over the contacts with
    friction > 0 (a pair's relative surface velocity (v_i - v_j).t + (w_i + w_j) r, a wall contact's
    v_i.t + w_i r; spin only if rotating); M = diag(m, m, I / r^2) per particle.  Returned as
    multiples of k_n/m and gamma_s/m, with the number of contacts of the most-contacted particle.
    """
    n = len(pos)
    dof = 3 if scene.rotating else 2
    stiff = np.zeros((n * dof, n * dof))
    shear = np.zeros_like(stiff)
    contacts = np.zeros(n, dtype=int)
    r = scene.radius

    def add(matrix, i, direction, j=None, spin=True):
        """Add b b^T for the relative velocity direction.(v_i - v_j) (+ w_i r + w_j r if spin)."""
        b = np.zeros(n * dof)
        for index, sign in ((i, 1.0), (j, -1.0)):
            if index is None:
                continue
            b[dof * index:dof * index + 2] += sign * direction
            if spin and dof == 3:
                b[dof * index + 2] += 1.0
        matrix += np.outer(b, b)

    for i in range(n):
        dist = math.hypot(*pos[i])
        if dist + r > scene.drum_radius - tolerance:
            normal = pos[i] / dist
            contacts[i] += 1
            add(stiff, i, normal, spin=False)
            if scene.wall_friction > 0.0:
                add(shear, i, np.array([-normal[1], normal[0]]))
        for j in range(i + 1, n):
            delta = pos[j] - pos[i]
            dist = math.hypot(*delta)
            if dist >= 2.0 * r + tolerance:
                continue
            normal = delta / dist
            contacts[i] += 1
            contacts[j] += 1
            add(stiff, i, normal, j, spin=False)
            if scene.friction > 0.0:
                add(shear, i, np.array([-normal[1], normal[0]]), j)
    masses = np.tile([1.0, 1.0, scene.inertia / (scene.mass * r**2)][:dof], n)  # in units of m
    weight = 1.0 / np.sqrt(masses)

    def top(matrix):
        return float(np.linalg.eigvalsh(matrix * weight[:, None] * weight[None, :]).max()) if n else 0.0

    return {"normal_k_over_m": top(stiff), "shear_gamma_over_m": top(shear),
            "most_contacts": int(contacts.max()) if n else 0}


def measure(quick: bool) -> list[dict[str, Any]]:
    """The chatter table: the pile at rest (and sheared by Omega 20) at several gamma_s."""
    omegas = (0.0,) if quick else (0.0, 20.0)
    rows = []
    for omega in omegas:
        scene = build({**CHATTER_PILE, "drum.omega": omega, "time.end": CHATTER_RUN})
        start = engine.start_state(scene)
        network = contact_network_rates(scene, start[0])
        default = scene.tangential_damping
        # the limits scale as 1 / gamma_s (pure viscous: dt < 2 / rate): gamma_s that puts dt at a limit
        # against the dt the config check tests (t_c / steps_per_contact; the run's dt is rounded down
        # to whole samples), just inside, so that "new limit" is accepted
        checked_dt = scene.limits["contact_time_min"] / DEFAULT_STEPS_PER_CONTACT
        new_limit = default * scene.limits["dt_stability_tangential"] / checked_dt * (1.0 - 1e-9)
        old_limit = 2.0 * scene.tangential_mass_pair / scene.dt  # one contact: gamma_s dt / m_t,pair = 2
        probes = [("default", default), ("new limit", new_limit), ("1.2x new limit", 1.2 * new_limit),
                  ("0.88x old limit", 0.88 * old_limit), ("1.2x old limit", 1.2 * old_limit)]
        if not quick:
            probes.insert(3, ("ring-count limit", default * stability_limit_for_rate(
                scene.tangential_damping * ring_rate(scene)) / checked_dt))
        for label, gamma in probes:
            refused = ""
            try:
                build({**CHATTER_PILE, "drum.omega": omega, "time.end": CHATTER_RUN,
                       "contact.tangential_damping": gamma})
            except SceneError as err:
                refused = str(err).split(":")[0]
            measured = chatter(force_tangential_damping(scene, gamma), start)
            rows.append({"omega": omega, "probe": label, "gamma_s": gamma, "gamma_over_default": gamma / default,
                         "gamma_dt_over_m": gamma * scene.dt / scene.mass,
                         "network_rate_dt": network["shear_gamma_over_m"] * gamma * scene.dt / scene.mass,
                         "refused_by": refused, **measured, "network": network,
                         "assumed_rate": scene.limits["tangential_mode_rate"] * scene.mass / default,
                         "ring_rate": ring_rate(scene) * scene.mass})
    return rows


def ring_rate(scene: ResolvedScene) -> float:
    """Fastest shear rate / gamma_s of a ring particle (the wall + 2 neighbours) [1/kg]: what a ring count assumes."""
    from ..scene import ring_sine, ring_spin_rate

    sine = ring_sine(scene.drum_radius, scene.radius)
    if scene.rotating:
        return ring_spin_rate(scene.mass, scene.inertia / scene.radius**2, sine)
    return 4.0 * (1.0 - sine**2) / scene.mass


def stability_limit_for_rate(rate: float) -> float:
    """Largest dt for a pure viscous mode of damping rate ``rate`` [1/s] (= 2 / rate)."""
    from ..scene import stability_limit

    return stability_limit(0.0, rate, 1.0 / rate)




def section(chatter_rows: list[dict[str, Any]]) -> list[str]:
    """The chatter table and what it shows."""
    if not chatter_rows:
        return []
    first = chatter_rows[0]
    network = first["network"]
    lines = ["### Chatter of a packed pile", "",
             f"{CHATTER_PILE['particles.count']} rotating spheres, mu = mu_w = 0.5, settled, then "
             f"{CHATTER_RUN:g} s at the default dt (t_c/{DEFAULT_STEPS_PER_CONTACT:g}), sampled every step, with "
             "gamma_s set past the config check (`bench.common.force_tangential_damping`, `check_limits=False`). "
             "'Flips': "
             "fraction of steps at which the increment of a particle's spin (or of its velocity along the wall) "
             "changes sign, over the steps with nonzero increments (`bench.chatter.sign_flip_fraction`). 'New "
             "limit': gamma_s at which dt equals `dt_stability_tangential` (a packed-bed particle, 6 neighbours: "
             f"{first['assumed_rate']:.3g} gamma_s/m); 'old limit': the one-contact limit of an isolated pair, "
             "gamma_s dt / m_t,pair = 2; 'ring-count limit': a ring particle (wall + 2, "
             f"{first['ring_rate']:.3g} gamma_s/m). The settled pile at rest has at most "
             f"{network['most_contacts']} contacts per particle and fastest modes "
             f"{network['shear_gamma_over_m']:.3g} gamma_s/m (shear) and {network['normal_k_over_m']:.3g} k_n/m "
             "(normal) (numpy eigenvalues of its contact network, `bench.chatter.contact_network_rates`); "
             "'network rate x dt' is that shear rate times dt: above 2 the mode is unstable and only the "
             "Coulomb cap holds it.", ""]
    lines += table(["Omega", "gamma_s", "x default", "gamma_s dt / m", "network rate x dt", "config check",
                    "spin flips", "tangential flips", "status"],
                   [[fmt(r["omega"]), r["probe"], fmt(r["gamma_over_default"], ".3g"),
                     fmt(r["gamma_dt_over_m"], ".3g"), fmt(r["network_rate_dt"], ".3g"),
                     f"refused ({r['refused_by']})" if r["refused_by"] else "accepted",
                     f"{100 * r['spin_flips']:.1f} %", f"{100 * r['tangential_flips']:.1f} %", r["status"]]
                    for r in chatter_rows])
    for omega in sorted({r["omega"] for r in chatter_rows}):
        probes = {r["probe"]: r for r in chatter_rows if r["omega"] == omega}
        parts = [f"At Omega {omega:g} rad/s the spin flips {percent(probes['default']['spin_flips'], '.1f')} of "
                 "its increments at the default gamma_s"]
        parts += [f"{percent(r['spin_flips'], '.1f')} at the {r['probe']}" for r in probes.values()
                  if r["probe"] != "default"]
        text = ", ".join(parts) + "."
        chattering = [r for r in probes.values() if r["spin_flips"] > CHATTERING]
        if chattering:
            passed = [r["probe"] for r in chattering if not r["refused_by"]]
            names = ", ".join(r["probe"] for r in chattering)
            text += (f" Chattering (more than {percent(CHATTERING)} flips): {names}; "
                     + (f"accepted by the config check: {', '.join(passed)}." if passed else
                        "every one of them is refused by the config check."))
        else:
            text += f" No probe chatters (more than {percent(CHATTERING)} flips)."
        lines += [text, ""]
    return lines
