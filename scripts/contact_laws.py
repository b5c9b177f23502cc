#!/usr/bin/env python
"""The numbers of docs/contact-laws.md: each contact law beyond the paper's against its closed form.

    python scripts/contact_laws.py            # prints the tables as markdown (a few minutes, warm cache)
    python scripts/contact_laws.py clamp slip # only some of them (names: see TABLES)

One particle in the default drum (d = 1 cm glass sphere, k_n = 1e4 N/m) unless a row says
otherwise; the same scenes as tests/test_contact_laws.py, over more angles and speeds.
"""
from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))  # the checkout's drumsweep and tests

from drumsweep import engine  # noqa: E402
from drumsweep import kernels as k  # noqa: E402
from drumsweep.config import Scene, load_config, scene_with  # noqa: E402
from drumsweep.scene import hertz_contact, hertz_damping_factor, hertz_impact, resolve  # noqa: E402
from drumsweep.scene.contact import clamped_restitution, damping_ratio, tangential_mass  # noqa: E402
from tests import reference_runs  # noqa: E402

AT_REST = {"drum.omega": 0.0, "outcome.early_stop": False}


def scene(**changes):
    return resolve(scene_with(Scene(), {"outcome.early_stop": False, **changes}))


def orbit_change_deg(resolved) -> float:
    """phi(end) - phi(0) [deg] of a run from the scene's own start."""
    run = engine.run_scene(resolved)
    phi = np.degrees(run.trajectory.phi_unwrapped[:, 0])
    return float(phi[-1] - phi[0])


def hold_table() -> list[str]:
    rows = ["| law | start | mu (dynamic / static) | start angle [deg] | tan(angle) | change of phi [deg] |",
            "|---|---|---|---|---|---|"]
    spring = {**AT_REST, "contact.tangential": "spring", "contact.wall_friction": 0.5,
              "contact.wall_friction_static": 0.6, "time.end": 5.0}
    for angle in (30.0, 30.5, 30.9, 31.1, 31.5):
        resolved = scene(**spring, **{"initial.angle": math.radians(angle)})
        pos, vel, spin, contacts = engine.start_with_contacts(resolved)
        for label, history in (("held (preloaded)", contacts), ("fresh contact", None)):
            run = engine.simulate(resolved, pos, vel, spin, contacts=history)
            change = math.degrees(run.trajectory.phi_unwrapped[-1, 0]) - angle
            rows.append(f"| spring, default dashpot, 5 s | {label} | 0.5 / 0.6 | {angle:g} "
                        f"| {math.tan(math.radians(angle)):.4f} | {change:.4f} |")
    for law in ("viscous", "spring"):
        change = orbit_change_deg(scene(**AT_REST, **{"contact.tangential": law, "contact.wall_friction": 0.6,
                                                       "initial.angle": math.radians(28.0), "time.end": 2.0}))
        rows.append(f"| {law}, default gamma_s, 2 s | the start state's | 0.6 / 0.6 | 28 "
                    f"| {math.tan(math.radians(28.0)):.4f} | {change:.4f} |")
    return rows


def dashpot_table() -> list[str]:
    """The tangential damping ratio gamma_s / (2 sqrt(m_t k_t)) of the spring law: its own default
    dashpot against the viscous law's 5 m_t / t_c, which the spring law took before."""
    rows = ["| particle | contact | m_t / m | gamma_s = 5 m_t / t_c [N s/m] | its ratio | spring's own gamma_s "
            "[N s/m] | its ratio |", "|---|---|---|---|---|---|---|"]
    for rotating in (True, False):
        resolved = scene(**{"contact.tangential": "spring", "particles.rotating": rotating, "particles.count": 4})
        viscous = scene(**{"particles.rotating": rotating}).tangential_damping
        k_t = resolved.tangential_stiffness
        for kind, m_t, gamma in (("wall", resolved.tangential_mass_wall, resolved.tangential_damping),
                                 ("pair", resolved.tangential_mass_pair, resolved.tangential_damping_pair)):
            critical = 2.0 * math.sqrt(m_t * k_t)
            rows.append(f"| {'rotating' if rotating else 'non-rotating'} sphere | {kind} | {m_t / resolved.mass:.4f} "
                        f"| {viscous:.4g} | {viscous / critical:.3f} | {gamma:.4g} | {gamma / critical:.4f} |")
    rows.append("")
    rows.append(f"normal law: beta / omega0 = {damping_ratio(0.9):.5f} for e_n = 0.9")
    # measured: the ring-down of a particle stuck at the bottom, nudged along the wall
    for rotating in (False, True):
        resolved = scene(**AT_REST, **{"contact.tangential": "spring", "contact.wall_friction": 2.0,
                                       "particles.rotating": rotating, "initial.orbital_rate": 1e-3 / 0.045,
                                       "time.dt": 2e-5, "time.sample_interval": 2e-5, "time.end": 0.04})
        run = engine.run_scene(resolved)
        slip = contact_slip(run, resolved)
        peaks = [i for i in range(1, slip.size - 1) if slip[i] > slip[i - 1] and slip[i] >= slip[i + 1]
                 and slip[i] > 0]
        decrement = math.log(slip[peaks[0]] / slip[peaks[7]]) / 7.0
        zeta = decrement / math.sqrt(4.0 * math.pi**2 + decrement**2)
        rows.append(f"{'rotating' if rotating else 'non-rotating'}: damping ratio from the ring-down over 7 periods "
                    f"{zeta:.5f} (default {damping_ratio(0.9):.5f})")
    return rows


def contact_slip(run, resolved):
    traj = run.trajectory
    x, y = traj.position[:, 0, 0], traj.position[:, 0, 1]
    dist = np.hypot(x, y)
    return -traj.velocity[:, 0, 0] * y / dist + traj.velocity[:, 0, 1] * x / dist + traj.spin[:, 0] * resolved.radius


def period_table() -> list[str]:
    rows = ["| particle | m_eff | 2 pi sqrt(m_eff / k_t) [ms] | measured [ms] | relative error |",
            "|---|---|---|---|---|"]
    for rotating in (False, True):
        resolved = scene(**AT_REST, **{"contact.tangential": "spring", "contact.wall_friction": 2.0,
                                       "contact.tangential_damping": 1e-9, "particles.rotating": rotating,
                                       "initial.orbital_rate": 1e-3 / 0.045, "time.dt": 2e-5,
                                       "time.sample_interval": 2e-5, "time.end": 0.02})
        run = engine.run_scene(resolved)
        slip = contact_slip(run, resolved)
        time = run.trajectory.time
        up = np.nonzero((slip[:-1] < 0) & (slip[1:] >= 0))[0]
        crossings = time[up] - slip[up] * (time[up + 1] - time[up]) / (slip[up + 1] - slip[up])
        measured = float(np.mean(np.diff(crossings)))
        m_eff = resolved.mass / (1 + resolved.mass * resolved.radius**2 / resolved.inertia) if rotating \
            else resolved.mass
        expected = 2 * math.pi * math.sqrt(m_eff / resolved.tangential_stiffness)
        rows.append(f"| {'rotating' if rotating else 'non-rotating'} sphere | {m_eff / resolved.mass:.4f} m "
                    f"| {1e3 * expected:.4f} | {1e3 * measured:.4f} | {measured / expected - 1:.1e} |")
    return rows


def rolling_table() -> list[str]:
    rows = ["| model | mu_r | start angle [deg] | tan(angle) | change of phi, 0-0.5 s [deg] | then, 0.5-10.5 s [deg] |",
            "|---|---|---|---|---|---|"]
    base = {**AT_REST, "particles.rotating": True, "contact.tangential": "spring", "contact.wall_friction": 1.0,
            "time.end": 10.5}
    for model, mu_r, angles in (("epsd", 0.2, (10.5, 11.0, 11.5, 12.5)),
                                ("constant_torque", 0.2, (10.5, 11.0, 11.5, 12.5)),
                                ("constant_torque", 0.3, (14.0, 16.0, 18.0))):
        for angle in angles:
            resolved = scene(**base, **{"contact.rolling_model": model, "contact.rolling_friction": mu_r,
                                        "initial.angle": math.radians(angle)})
            run = engine.run_scene(resolved)
            phi = np.degrees(run.trajectory.phi_unwrapped[:, 0])
            half = int(np.searchsorted(run.trajectory.time, 0.5))
            rows.append(f"| {model} | {mu_r:g} | {angle:g} | {math.tan(math.radians(angle)):.4f} "
                        f"| {phi[half] - phi[0]:.4f} | {phi[-1] - phi[half]:.2e} |")
    # the spin kick: the one-step stop takes it out at once, and the particle holds
    resolved = scene(**base, **{"contact.rolling_model": "constant_torque", "contact.rolling_friction": 0.3,
                                "initial.angle": math.radians(14.0)})
    pos, vel, spin, contacts = engine.start_with_contacts(resolved)
    spin[0] = 2.0
    run = engine.simulate(resolved, pos, vel, spin, contacts=contacts)
    late = run.trajectory.time >= 0.5
    phi = np.degrees(run.trajectory.phi_unwrapped[late, 0])
    rows.append("")
    rows.append(f"constant_torque, mu_r = 0.3, 14 deg, spin kicked to 2 rad/s at t = 0: the orbit moves "
                f"{math.degrees(run.trajectory.phi_unwrapped[late, 0][0]) - 14.0:.4f} deg by 0.5 s, then "
                f"{phi[-1] - phi[0]:.2e} deg over 10 s; largest |spin| after 0.5 s "
                f"{np.abs(run.trajectory.spin[late, 0]).max():.1e} rad/s (C_r = {resolved.rolling_damping_wall:.4g} "
                f"N m s/rad = I / dt)")
    return rows


def hertz_run(resolved, speed):
    gap = 2e-4
    pos = np.array([[0.0, -(resolved.centre_radius - gap)]])
    run = engine.simulate(resolved, pos, np.array([[0.0, -speed]]), np.zeros(1))
    traj = run.trajectory
    overlap = np.hypot(traj.position[:, 0, 0], traj.position[:, 0, 1]) + resolved.radius - resolved.drum_radius
    inside = np.nonzero(overlap > 0)[0]
    first, last = inside[0], inside[-1]
    t = traj.time
    t_in = t[first - 1] + (t[first] - t[first - 1]) * -overlap[first - 1] / (overlap[first] - overlap[first - 1])
    t_out = t[last] + (t[last + 1] - t[last]) * overlap[last] / (overlap[last] - overlap[last + 1])
    return t_out - t_in, traj.velocity[last + 1, 0, 1] / -traj.velocity[first - 1, 0, 1]


def hertz_table() -> list[str]:
    rows = ["| dt | impact speed [m/s] | t_c closed form [ms] | t_c measured [ms] | e_n measured (0.9) |",
            "|---|---|---|---|---|"]
    # the drum turns only so that the speed guard admits 10 m/s; mu_w = 0 keeps the wall out of it
    common = {"contact.normal": "hertz", "contact.wall_friction": 0.0, "gravity": 0.0, "drum.omega": 100.0}
    fine = scene(**common, **{"time.dt": 1e-6, "time.sample_interval": 1e-6, "time.end": 0.004})
    default = scene(**{**common, "drum.omega": 20.0, "gravity": 9.81})  # the default scene's dt
    default = scene(**common, **{"time.dt": default.dt, "time.sample_interval": default.dt, "time.end": 0.004})
    for label, resolved in (("1e-6 s", fine), (f"{default.dt:.3g} s (the default scene's)", default)):
        for speed in (0.1, 0.3, 1.0, 3.0, 10.0):
            if speed < 0.3 and resolved is fine:
                continue
            end = 2e-4 / speed + 3e-3
            run_scene = scene(**common, **{"time.dt": resolved.dt, "time.sample_interval": resolved.dt,
                                           "time.end": end})
            duration, restitution = hertz_run(run_scene, speed)
            expected, _ = hertz_contact(run_scene.hertz_stiffness, run_scene.mass, run_scene.hertz_damping_factor,
                                        speed)
            rows.append(f"| {label} | {speed:g} | {1e3 * expected:.4f} | {1e3 * duration:.4f} | {restitution:.5f} |")
    rows.append("")
    for restitution in (0.1, 0.5, 0.9, 0.99):
        alpha = hertz_damping_factor(restitution)
        rows.append(f"alpha({restitution:g}) = {alpha:.5f}: the dimensionless impact gives e_n = "
                    f"{hertz_impact(alpha, 2.5e-4)[0]:.7f}")
    return rows


def rolling_speed_table() -> list[str]:
    rows = ["| shape | tangential law | closed form v/v0 | measured v/v0 | measured v / (v0 R / (R + h)) "
            "| slip / v0 |", "|---|---|---|---|---|---|"]
    for shape, ratio in (("sphere", 5 / 7), ("disk", 2 / 3)):
        for law in ("viscous", "spring"):
            resolved = scene(**AT_REST, **{"particles.rotating": True, "particles.shape": shape, "gravity": 0.0,
                                           "contact.wall_friction": 0.5, "contact.tangential": law,
                                           "initial.orbital_rate": 0.5 / 0.045, "time.end": 0.3})
            traj = engine.run_scene(resolved).trajectory
            # the mean over the last two periods of the spring's swing about the rolling state
            period = 2.0 * math.pi * math.sqrt(resolved.tangential_mass_wall / (2.0 / 7.0 * resolved.stiffness))
            last = traj.time >= traj.time[-1] - 2.0 * period
            x, y = traj.position[last, 0, 0], traj.position[last, 0, 1]
            dist = np.hypot(x, y)
            v_t = (-traj.velocity[last, 0, 0] * y + traj.velocity[last, 0, 1] * x) / dist
            slip = np.mean(v_t + traj.spin[last, 0] * resolved.radius)
            # sinking into the wall by h keeps m |x| v_t (the normal force is central): v_t R / (R + h)
            start = 0.5 * resolved.centre_radius / dist
            rows.append(f"| {shape} | {law} | {ratio:.5f} | {np.mean(v_t) / 0.5:.5f} | {np.mean(v_t / start):.5f} "
                        f"| {slip / 0.5:.1e} |")
    return rows


def hertz_damping_table() -> list[str]:
    """The Hertz law's default gamma_s over the drum speeds of configs/paper/fig3a_hertz.yaml: t_c of a
    1 m/s impact now, of the largest expected impact Omega R_drum + sqrt(2 g D) before (and the
    linear law's, for comparison)."""
    config = load_config("configs/paper/fig3a_hertz.yaml")
    rows = ["| Omega [rad/s] | largest impact [m/s] | gamma_s at it (the former default) [N s/m] | gamma_s at 1 m/s "
            "[N s/m] | linear law's gamma_s [N s/m] | dt [s] |", "|---|---|---|---|---|---|"]
    for omega in (5.0, 20.0, 50.0, 80.0):
        resolved = resolve(scene_with(config.scene, {"drum.omega": omega}))
        linear = resolve(scene_with(config.scene, {"drum.omega": omega, "contact.normal": "linear"}))
        t_fast = hertz_contact(resolved.hertz_stiffness, resolved.mass, resolved.hertz_damping_factor,
                               resolved.impact_speed_max)[0]
        m_t = tangential_mass(resolved.mass, resolved.inertia, resolved.radius, resolved.rotating)
        rows.append(f"| {omega:g} | {resolved.impact_speed_max:.3f} | {5.0 * m_t / t_fast:.3f} "
                    f"| {resolved.tangential_damping:.3f} | {linear.tangential_damping:.3f} | {resolved.dt:.3g} |")
    return rows


def impact(resolved, speed, pair):
    """A head-on impact at ``speed``, on the wall or of two particles: (contact time, e_n)."""
    gap = 5.5 * speed * resolved.dt
    if pair:
        r = resolved.radius
        pos, vel = np.array([[-r - gap / 2, 0.0], [r + gap / 2, 0.0]]), np.array([[speed / 2, 0.0], [-speed / 2, 0.0]])
    else:
        pos, vel = np.array([[0.0, -(resolved.centre_radius - gap)]]), np.array([[0.0, -speed]])
    traj = engine.simulate(resolved, pos, vel, np.zeros(pos.shape[0])).trajectory
    if pair:
        d = traj.position[:, 1] - traj.position[:, 0]
        overlap = 2.0 * resolved.radius - np.hypot(d[:, 0], d[:, 1])
        e_n = (traj.velocity[-1, 1, 0] - traj.velocity[-1, 0, 0]) / speed
    else:
        overlap = np.hypot(traj.position[:, 0, 0], traj.position[:, 0, 1]) + resolved.radius - resolved.drum_radius
        e_n = traj.velocity[-1, 0, 1] / speed
    t = traj.time
    inside = np.nonzero(overlap > 0)[0]
    first, last = inside[0], inside[-1]
    t_in = t[first - 1] + (t[first] - t[first - 1]) * -overlap[first - 1] / (overlap[first] - overlap[first - 1])
    t_out = t[last] + (t[last + 1] - t[last]) * overlap[last] / (overlap[last] - overlap[last + 1])
    return t_out - t_in, e_n


def mindlin_table() -> list[str]:
    """Hertz-Mindlin from E = 1e7 Pa, nu = 0.3: wall and pair impacts, each contact's own k_h."""
    material = {"contact.normal": "hertz", "contact.youngs_modulus": 1.0e7, "contact.poisson_ratio": 0.3,
                "contact.tangential": "spring", "contact.wall_friction": 0.0, "gravity": 0.0,
                "time.dt": 5e-6, "time.sample_interval": 5e-6, "time.end": 0.004}
    rows = ["| contact | k_h [N/m^1.5] | impact speed [m/s] | t_c closed form [ms] | t_c measured [ms] "
            "| e_n measured (0.9) |", "|---|---|---|---|---|---|"]
    for pair in (False, True):
        # (the drum turns at its default 20 rad/s only so that the speed guard admits 3 m/s; mu_w = 0)
        resolved = scene(**material, **({"particles.count": 2, "time.settle_time": 0.0} if pair else {}))
        stiffness, m_eff = ((resolved.hertz_stiffness_pair, 0.5 * resolved.mass) if pair
                            else (resolved.hertz_stiffness, resolved.mass))
        for speed in (0.1, 0.3, 1.0, 3.0):
            duration, restitution = impact(resolved, speed, pair)
            expected = hertz_contact(stiffness, m_eff, resolved.hertz_damping_factor, speed)[0]
            rows.append(f"| {'pair' if pair else 'wall'} | {stiffness:.5g} | {speed:g} | {1e3 * expected:.4f} "
                        f"| {1e3 * duration:.4f} | {restitution:.5f} |")
    resolved = scene(**material)
    big, r = resolved.drum_radius, resolved.radius
    rows.append("")
    rows.append(f"k_h wall / pair = {resolved.hertz_stiffness / resolved.hertz_stiffness_pair:.4f} "
                f"(sqrt(2 R / (R - r)) = {math.sqrt(2 * big / (big - r)):.4f} for D/d = 10); Mindlin k_t / "
                f"(k_h sqrt h) = {resolved.mindlin_ratio:.4f}, its dashpot {resolved.mindlin_damping_scale:.4f} x "
                f"the Hertz one (zeta_t = {resolved.tangential_damping_ratio:.5f})")
    static = scene(**{"contact.normal": "hertz"})
    pos, _, _ = engine.one_particle_start(static)
    rows.append(f"one-particle start under the Hertz law (k_h = 5.7e5): overlap "
                f"{1e6 * (math.hypot(*pos[0]) + static.radius - static.drum_radius):.3f} um = (m g / k_h)^(2/3); "
                f"the linear law's m g / k_n = {1e6 * static.mass * static.gravity / static.stiffness:.3f} um")
    return rows


def clamp_table() -> list[str]:
    """e_n with f_n clamped at 0 (clamp_normal_force): closed form and a radial wall impact at 0.5 m/s."""
    rows = ["| configured e_n | law | clamped: closed form | clamped: measured | unclamped: measured |",
            "|---|---|---|---|---|"]
    for restitution in (0.9, 0.5, 0.3):
        for normal in ("linear", "hertz"):
            measured = {}
            for clamp in (True, False):
                resolved = scene(**{"contact.normal": normal, "contact.restitution": restitution,
                                    "contact.clamp_normal_force": clamp, "contact.wall_friction": 0.0,
                                    "gravity": 0.0, "time.dt": 1e-6, "time.sample_interval": 1e-6,
                                    "time.end": 0.003})
                measured[clamp] = impact(resolved, 0.5, False)[1]
            closed = clamped_restitution(restitution) if normal == "linear" else hertz_impact(
                hertz_damping_factor(restitution), 2.5e-4, True)[0]
            rows.append(f"| {restitution:g} | {normal} | {closed:.5f} | {measured[True]:.5f} | {measured[False]:.5f} |")
    return rows


def slip_table() -> list[str]:
    """The two slip rules in the rotating drum (one non-rotating particle, mu_w = 0.47, the spring law):
    the oscillation the paper's Fig. 1 measures, and the spring force a contact keeps on slip."""
    rows = ["| Omega [rad/s] | slip_rule | mean phi [deg] | amplitude [deg] | state |", "|---|---|---|---|---|"]
    for omega in (2.0, 10.0, 20.0):
        for rule in ("spring", "spring_and_dashpot"):
            resolved = scene(**{"drum.omega": omega, "contact.tangential": "spring", "contact.slip_rule": rule,
                                "time.end": 5.0})
            outcome = engine.run_scene(resolved, keep_trajectory=False).outcome
            rows.append(f"| {omega:g} | {rule} | {outcome['mean_phi_deg']:.3f} | {outcome['amplitude_deg']:.3f} "
                        f"| {outcome['state']} |")
    resolved = scene(**{"contact.tangential": "spring"})
    cap = resolved.wall_friction * resolved.mass * resolved.gravity
    speed = resolved.omega * resolved.drum_radius
    rows.append("")
    rows.append(f"Omega = {resolved.omega:g} rad/s: a contact sliding at the wall speed {speed:g} m/s under its weight "
                f"keeps, under spring_and_dashpot, a spring force cap - gamma_s v_t = {cap:.4g} - "
                f"{resolved.tangential_damping * speed:.4g} N = {cap - resolved.tangential_damping * speed:.4g} N "
                f"({(cap - resolved.tangential_damping * speed) / cap:.1f} x the cap, pointing along the slip)")
    return rows


def friction_cap_table() -> list[str]:
    """The paper's law with friction_cap compressive (no friction in tension) against its default
    absolute: the pinned reference scenes (tests/reference_runs.py)."""
    rows = ["| scene | outcome | absolute (the default, pinned) | compressive |", "|---|---|---|---|"]
    keys = ("state", "mean_phi_deg", "amplitude_deg", "orbit_rate", "steps")

    def same(a, b) -> bool:
        return a == b or (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b))

    for name, changes in reference_runs.SCENES.items():
        outcomes = {}
        for cap in ("absolute", "compressive"):
            config = Scene.model_validate({**changes, "contact": {**changes.get("contact", {}), "friction_cap": cap}})
            outcomes[cap] = engine.run_scene(resolve(config), keep_trajectory=False).outcome
        differ = [key for key in keys if not same(outcomes["absolute"][key], outcomes["compressive"][key])]
        for key in differ:
            a, c = outcomes["absolute"][key], outcomes["compressive"][key]
            rows.append(f"| {name} | {key} | {a:.6g} | {c:.6g} |" if isinstance(a, float)
                        else f"| {name} | {key} | {a} | {c} |")
        if not differ:
            rows.append(f"| {name} | {', '.join(keys)} | same | same |")
    return rows


def pile_table() -> list[str]:
    """A settled pile's start forces (10 particles, spring law, mu = mu_w = 0.5, epsd mu_r = 0.1): with its
    contacts' settled history, and fresh."""
    rows = ["| particles | start | max |F| / m g | max |T| / m g r |", "|---|---|---|---|"]
    for rotating in (False, True):
        resolved = scene(**AT_REST, **{"particles.count": 10, "particles.rotating": rotating,
                                       "contact.friction": 0.5, "contact.wall_friction": 0.5,
                                       "contact.tangential": "spring", "time.settle_time": 2.0, "time.end": 0.1,
                                       **({"contact.rolling_friction": 0.1} if rotating else {})})
        pos, vel, spin, contacts = engine.start_with_contacts(resolved)
        weight = resolved.mass * resolved.gravity
        for label, history in (("settled history", contacts), ("fresh", engine.ContactState.fresh(resolved.count))):
            params, iparams = engine.kernel_parameters(resolved)
            work = engine.contact_workspace(pos, params, iparams)
            history.copy().load(work, pos, params)
            k.start_many(pos.copy(), vel.copy(), spin.copy(), params, iparams, False, engine.contact_laws(resolved),
                         k.MONODISPERSE, work)
            torque = f"{np.abs(work.torque).max() / (weight * resolved.radius):.2e}" if rotating else "–"
            rows.append(f"| {10} {'rotating' if rotating else 'non-rotating'} | {label} "
                        f"| {np.hypot(work.force[:, 0], work.force[:, 1]).max() / weight:.2e} | {torque} |")
    return rows


TABLES = {
    "hold": ("Hold angle of the spring law", hold_table),
    "dashpot": ("The spring law's dashpot", dashpot_table),
    "period": ("Tangential spring period", period_table),
    "slip": ("Slip rules in the drum", slip_table),
    "pile": ("A settled pile's start", pile_table),
    "rolling": ("Rolling hold angle", rolling_table),
    "hertz_damping": ("The Hertz law's gamma_s", hertz_damping_table),
    "hertz": ("Hertz impacts", hertz_table),
    "mindlin": ("Hertz-Mindlin from E and nu", mindlin_table),
    "clamp": ("Clamping the normal force", clamp_table),
    "friction_cap": ("No friction in tension under the paper's law", friction_cap_table),
    "sliding": ("Sliding to rolling", rolling_speed_table),
}


def main(names: list[str]) -> None:
    for name in names or list(TABLES):
        title, table = TABLES[name]
        print(f"### {title}\n")
        print("\n".join(table()))
        print()


if __name__ == "__main__":
    main(sys.argv[1:])
