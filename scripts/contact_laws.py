#!/usr/bin/env python
"""The numbers of docs/contact-laws.md: each contact law beyond the paper's against its closed form.

    python scripts/contact_laws.py            # prints the tables as markdown (~1 min with a warm cache)

One particle in the default drum (d = 1 cm glass sphere, k_n = 1e4 N/m) unless a row says
otherwise; the same scenes as tests/test_contact_laws.py, over more angles and speeds.
"""
from __future__ import annotations

import math

import numpy as np

from drumsweep import engine
from drumsweep.config import Scene, scene_with
from drumsweep.scene import hertz_contact, hertz_damping_factor, hertz_impact, resolve

AT_REST = {"drum.omega": 0.0, "outcome.early_stop": False}


def scene(**changes):
    return resolve(scene_with(Scene(), {"outcome.early_stop": False, **changes}))


def orbit_change_deg(resolved) -> float:
    """phi(end) - phi(0) [deg] of a run from the scene's own start."""
    run = engine.run_scene(resolved)
    phi = np.degrees(run.trajectory.phi_unwrapped[:, 0])
    return float(phi[-1] - phi[0])


def hold_table() -> list[str]:
    rows = ["| law | mu (dynamic / static) | start angle [deg] | tan(angle) | change of phi [deg] |",
            "|---|---|---|---|---|"]
    spring = {**AT_REST, "contact.tangential": "spring", "contact.wall_friction": 0.5,
              "contact.wall_friction_static": 0.6, "contact.tangential_damping": 35.0, "time.end": 0.5}
    for angle in (30.0, 30.5, 30.9, 31.1, 31.5):
        change = orbit_change_deg(scene(**spring, **{"initial.angle": math.radians(angle)}))
        rows.append(f"| spring, gamma_s = 35 N s/m, 0.5 s | 0.5 / 0.6 | {angle:g} "
                    f"| {math.tan(math.radians(angle)):.4f} "
                    f"| {change:.4f} |")
    for angle in (30.0, 30.5):
        change = orbit_change_deg(scene(**{**spring, "contact.tangential_damping": None},
                                        **{"initial.angle": math.radians(angle)}))
        rows.append(f"| spring, default gamma_s, 0.5 s | 0.5 / 0.6 | {angle:g} | {math.tan(math.radians(angle)):.4f} "
                    f"| {change:.4f} |")
    for law in ("viscous", "spring"):
        change = orbit_change_deg(scene(**AT_REST, **{"contact.tangential": law, "contact.wall_friction": 0.6,
                                                       "initial.angle": math.radians(28.0), "time.end": 2.0}))
        rows.append(f"| {law}, default gamma_s, 2 s | 0.6 / 0.6 | 28 | {math.tan(math.radians(28.0)):.4f} "
                    f"| {change:.4f} |")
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
    rows = ["| model | start angle [deg] | tan(angle) (mu_r = 0.2) | change of phi in 0.5 s [deg] |",
            "|---|---|---|---|"]
    base = {**AT_REST, "particles.rotating": True, "contact.tangential": "spring", "contact.wall_friction": 1.0,
            "contact.rolling_friction": 0.2, "time.end": 0.5}
    for model in ("epsd", "constant_torque"):
        for angle in (10.5, 11.0, 11.5, 12.5):
            change = orbit_change_deg(scene(**base, **{"contact.rolling_model": model,
                                                       "initial.angle": math.radians(angle)}))
            rows.append(f"| {model} | {angle:g} | {math.tan(math.radians(angle)):.4f} | {change:.4f} |")
    # the constant-torque law's creep below the cap: dphi/dt = -(m g r sin(phi) / C_r) r / R
    resolved = scene(**{**base, "time.end": 0.4}, **{"contact.rolling_model": "constant_torque",
                                                     "initial.angle": math.radians(10.5)})
    run = engine.run_scene(resolved)
    phi = run.trajectory.phi_unwrapped[:, 0]
    window = slice(len(phi) // 2, None)
    rate = np.polyfit(run.trajectory.time[window], phi[window], 1)[0]
    angle = float(np.mean(phi[window]))
    expected = -(resolved.mass * resolved.gravity * resolved.radius * math.sin(angle) / resolved.rolling_damping_wall
                 * resolved.radius / resolved.centre_radius)
    rows.append("")
    rows.append(f"constant_torque at 10.5 deg: creep dphi/dt = {rate:.5f} rad/s measured over 0.2-0.4 s, "
                f"{expected:.5f} rad/s = -(m g r sin(phi) / C_r) r / R (C_r = {resolved.rolling_damping_wall:.4g} "
                f"N m s/rad); ratio {rate / expected:.4f}")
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
            "| slip / v0 at the end |", "|---|---|---|---|---|---|"]
    for shape, ratio in (("sphere", 5 / 7), ("disk", 2 / 3)):
        for law in ("viscous", "spring"):
            resolved = scene(**AT_REST, **{"particles.rotating": True, "particles.shape": shape, "gravity": 0.0,
                                           "contact.wall_friction": 0.5, "contact.tangential": law,
                                           "initial.orbital_rate": 0.5 / 0.045, "time.end": 0.3})
            traj = engine.run_scene(resolved).trajectory
            x, y = traj.position[-1, 0]
            v_t = (-traj.velocity[-1, 0, 0] * y + traj.velocity[-1, 0, 1] * x) / math.hypot(x, y)
            slip = v_t + traj.spin[-1, 0] * resolved.radius
            # sinking into the wall by h keeps m |x| v_t (the normal force is central): v_t R / (R + h)
            start = 0.5 * resolved.centre_radius / math.hypot(x, y)
            rows.append(f"| {shape} | {law} | {ratio:.5f} | {v_t / 0.5:.5f} | {v_t / start:.5f} | {slip / 0.5:.1e} |")
    return rows


def main() -> None:
    for title, table in (("Hold angle of the spring law", hold_table), ("Tangential spring period", period_table),
                         ("Rolling hold angle", rolling_table), ("Hertz impacts", hertz_table),
                         ("Sliding to rolling", rolling_speed_table)):
        print(f"### {title}\n")
        print("\n".join(table()))
        print()


if __name__ == "__main__":
    main()
