"""``describe``: the resolved scene in words, for ``drumsweep check``."""
from __future__ import annotations

import math

from ..lifters import describe as describe_lifters
from .resolved import ResolvedScene
from .stability import contact_assumption


def describe_profile(r: ResolvedScene) -> str:
    """The drum's Omega(t) in words."""
    if r.ramp_end == 0:
        return "constant from t = 0"
    parts = []
    if r.hold_time > 0:
        parts.append(f"{r.omega_start:g} rad/s for {r.hold_time:g} s")
    if r.spin_up_time > 0:
        parts.append(f"from {r.omega_start:g} rad/s to Omega over {r.spin_up_time:g} s")
    if r.spin_down_time > 0:
        parts.append(f"back to {r.omega_start:g} rad/s over {r.spin_down_time:g} s")
    return ", then ".join(parts)


def describe_laws(r: ResolvedScene) -> list[tuple[str, str]]:
    """Rows of ``describe`` for the contact laws: their resolved constants and time scales against dt."""
    rolling = "off" if r.rolling_friction == 0 else r.rolling_model
    rows = [("contact laws", f"normal {r.normal_law}, tangential {r.tangential_law}, rolling {rolling}; friction "
                             f"capped at mu {'|f_n|' if r.friction_cap == 'absolute' else 'max(f_n, 0)'} "
                             f"(friction_cap: {r.friction_cap})")]
    if r.normal_law == "hertz":
        material = "" if r.youngs_modulus == 0 else (
            f" (E = {r.youngs_modulus:.4g} Pa, nu = {r.poisson_ratio:g}: 4/3 E* sqrt(R_eff) per contact, "
            f"{r.hertz_stiffness:.4g} at the wall, {r.hertz_stiffness_pair:.4g} for a pair)")
        rows.append(("Hertz normal law", (
            f"k_h = {r.hertz_stiffness:.4g} N/m^1.5{material}, dashpot alpha sqrt(m_eff k_h) h^0.25 with alpha = "
            f"{r.hertz_damping_factor:.4g} ({r.hertz_damping_wall:.4g} / {r.hertz_damping_pair:.4g} N s/m^1.25 wall "
            f"/ pair); at the largest expected impact speed {r.impact_speed_max:.3g} m/s: t_c = "
            f"{r.contact_time_wall:.4g} / {r.contact_time_pair:.4g} s, largest overlap "
            f"{r.limits['hertz_overlap_wall']:.3g} / {r.limits['hertz_overlap_pair']:.3g} m; "
            f"dt = t_c,min / {r.limits['contact_time_min'] / r.dt:.1f} (t_c grows as v^-0.2 at slower impacts)")))
    if r.tangential_law == "spring":
        rows.append(("tangential spring", describe_spring(r)))
    if r.rolling_friction > 0:
        inertia_wall = r.inertia + r.mass * r.radius**2
        text = (f"mu_r = {r.rolling_friction:g}, cap mu_r r_eff |f_n| (r_eff = r at the wall, r/2 for a pair); "
                f"C_r = {r.rolling_damping_wall:.4g} / {r.rolling_damping_pair:.4g} N m s/rad wall / pair "
                f"({r.rolling_damping:g} x critical of k_r = {r.rolling_stiffness_wall:.4g} / "
                f"{r.rolling_stiffness_pair:.4g} N m/rad)")
        if r.rolling_model == "epsd":
            period_wall = 2.0 * math.pi * math.sqrt(inertia_wall / r.rolling_stiffness_wall)
            period_pair = 2.0 * math.pi * math.sqrt(0.5 * inertia_wall / r.rolling_stiffness_pair)
            text += (f"; rolling spring period 2 pi sqrt(I_r/k_r) wall / pair = {period_wall:.4g} / "
                     f"{period_pair:.4g} s = {min(period_wall, period_pair) / r.dt:.0f} dt")
            rows.append((f"rolling ({r.rolling_model})", text))
            rows.append(("stability limit (rolling)", (
                f"dt <= {r.limits['dt_stability_rolling']:.4g} s for "
                f"{contact_assumption(r.count, r.friction)['normal']}: fastest rolling mode omega0^2 = "
                f"{r.limits['rolling_mode_omega0_sq']:.4g} 1/s^2, damping {r.limits['rolling_mode_rate']:.4g} 1/s")))
        else:
            rows.append((f"rolling ({r.rolling_model})", (
                f"mu_r = {r.rolling_friction:g}, cap mu_r r_eff |f_n| (r_eff = r at the wall, r/2 for a pair); below "
                f"it the torque that stops the relative rolling within a step: this contact's shear torque and "
                f"C_r w_rel, C_r = {r.rolling_damping_wall:.4g} / {r.rolling_damping_pair:.4g} N m s/rad wall / "
                f"pair = {r.rolling_damping_wall * r.dt / r.inertia:.3g} x I_eff / dt (no rolling mode of "
                f"{contact_assumption(r.count, r.friction)['normal']} overshoots)")))
    if r.wall_speed_at != "contact":
        rows.append(("wall speed", (
            f"Omega x {r.wall_speed_radius:.4g} m, at the particle centre's radius R = (D - d)/2 (wall_speed_at: "
            f"{r.wall_speed_at}): a particle riding with the wall orbits at Omega, not Omega D/(2R) = "
            f"{r.drum_radius / r.wall_speed_radius:.4g} Omega")))
    return rows


def describe_spring(r: ResolvedScene) -> str:
    """The tangential spring's row of ``describe``: k_t (or Mindlin's), its dashpot, its slip rule and periods."""
    carries = "spring and dashpot carry" if r.slip_rule == "spring_and_dashpot" else "spring carries"
    sticking = (f"sticking up to mu_w,static = {r.wall_friction_static:g} / mu_static = {r.friction_static:g}, "
                f"sliding at mu_w / mu; on slip the {carries} the cap (slip_rule: {r.slip_rule})")
    ratio = (f"damping ratio zeta_t = {r.tangential_damping_ratio:.4g}" if r.tangential_damping_ratio > 0
             or r.tangential_damping == 0 else "gamma_s given")
    if r.mindlin:
        return (f"Mindlin: k_t = 8 G* sqrt(R_eff h) = {r.mindlin_ratio:.4g} k_h sqrt(h) per contact, dashpot "
                f"{r.mindlin_damping_scale:.4g} x the normal one ({ratio}; at the largest overlap gamma_s wall / "
                f"pair = {r.tangential_damping:.4g} / {r.tangential_damping_pair:.4g} N s/m); {sticking}")
    period_wall = 2.0 * math.pi * math.sqrt(r.tangential_mass_wall / r.tangential_stiffness)
    period_pair = 2.0 * math.pi * math.sqrt(r.tangential_mass_pair / r.tangential_stiffness)
    shortest = period_pair if r.count > 1 else period_wall
    return (f"k_t = {r.tangential_stiffness:.4g} N/m with dashpot gamma_s wall / pair = {r.tangential_damping:.4g} / "
            f"{r.tangential_damping_pair:.4g} N s/m ({ratio}); {sticking}; period 2 pi sqrt(m_t/k_t) wall / pair = "
            f"{period_wall:.4g} / {period_pair:.4g} s = {shortest / r.dt:.0f} dt (the shortest present)")


def describe_sizes(r: ResolvedScene) -> list[tuple[str, str]]:
    """The size distribution's row of ``describe`` (none if monodisperse)."""
    if r.size_distribution is None:
        return []
    what = (f"d uniform in [{2 * r.radius_min:.4g}, {2 * r.radius_max:.4g}] m" if r.size_distribution == "uniform"
            else f"ln d normal about ln {2 * r.radius:g} m, sd {r.size_spread:g}, cut to "
                 f"[{2 * r.radius_min:.4g}, {2 * r.radius_max:.4g}] m")
    radii = r.particle_radii
    return [("size distribution", f"{what} (seed {r.size_seed}); drawn: d from {2 * radii.min():.4g} to "
                                  f"{2 * radii.max():.4g} m, mean {2 * radii.mean():.4g} m; the dashpots scale "
                                  "with sqrt(m_eff) (one e_n for every contact), dt and the limits are the "
                                  "smallest particle's, the neighbour list's reach the largest's")]


def describe_shell(r: ResolvedScene) -> list[tuple[str, str]]:
    """The lifters' and the meter's rows of ``describe`` (none for a smooth, unmetered shell)."""
    rows = []
    if r.lifted:
        rows.append(("lifters", describe_lifters(r.lifters, 2.0 * r.radius)))
    if r.gravity > 0:
        rows.append(("critical speed", f"sqrt(g/R) = {r.critical_omega:.4g} rad/s; Omega = "
                                       f"{r.fraction_of_critical:.4g} of it"))
    if r.metered:
        rows.append(("power", f"the shell's torque, power and the energy and torque balances over "
                              f"{r.observation_start:g} s to the run's end (outcome.power)"))
    return rows


def describe(resolved: ResolvedScene) -> list[tuple[str, str]]:
    """Rows (quantity, value) for ``drumsweep check``."""
    r = resolved
    assumed = contact_assumption(r.count, r.friction)
    gamma_s = max(r.tangential_damping, 1e-300)  # a spring without dashpot (zeta_t = 0) has none
    rows = [
        ("particles", (f"fill {r.fill:g}: " if r.fill is not None else "")
         + f"N = {r.count} {'rotating' if r.rotating else 'non-rotating'} {r.shape}s, "
                      f"d = {2 * r.radius:g} m, m = {r.mass:.4g} kg, I = {r.inertia:.4g} kg m^2"),
        *describe_sizes(r),
        ("drum", f"D = {r.drum_diameter:g} m, Omega = {r.omega:g} rad/s (wall speed {r.wall_speed:.4g} m/s), "
                 + describe_profile(r)),
        *describe_shell(r),
        ("centre radius R", f"{r.centre_radius:g} m; sqrt(g/R) = {math.sqrt(r.gravity / r.centre_radius):.4g} rad/s"
         if r.gravity > 0 else f"{r.centre_radius:g} m"),
        ("contact", f"k_n = {r.stiffness:g} N/m, e_n = {r.restitution:g}, mu_w = {r.wall_friction:g}, "
                    f"mu = {r.friction:g}, clamp f_n >= 0: {r.clamp_normal_force}"),
        ("gamma_n wall / pair", f"{r.damping_wall:.4g} / {r.damping_pair:.4g} N s/m"
         + (" (of the linear law; not used under normal: hertz)" if r.normal_law == "hertz" else "")),
        ("gamma_s", f"{r.tangential_damping:.4g} N s/m (tangential mass wall {r.tangential_mass_wall:.4g} kg, "
                    f"pair {r.tangential_mass_pair:.4g} kg)"),
        ("t_c wall / pair", f"{r.contact_time_wall:.4g} / {r.contact_time_pair:.4g} s"),
        ("dt", f"{r.dt:.4g} s = t_c,min / {r.limits['contact_time_min'] / r.dt:.1f}; "
               f"{r.n_steps} steps to t = {r.end_time:g} s"),
        ("stability limit (normal)", f"dt <= {r.limits['dt_stability_normal']:.4g} s for {assumed['normal']}: "
                                     f"omega0^2 = {r.limits['normal_mode_omega0_sq'] * r.mass / r.stiffness:.3g} "
                                     f"k_n/m"),
        ("stability limit (tangential)", f"dt <= {r.limits['dt_stability_tangential']:.4g} s for "
                                         f"{assumed['tangential']}: fastest shear mode "
                                         f"{r.limits['tangential_mode_rate'] * r.mass / gamma_s:.3g} "
                                         f"gamma_s/m = {r.limits['tangential_mode_rate']:.4g} 1/s"
                                         + (f", with the spring omega0^2 = "
                                            f"{r.limits['tangential_mode_omega0_sq']:.4g} 1/s^2"
                                            if r.tangential_law == "spring" else "")),
        *describe_laws(r),
        ("sample interval", f"{r.sample_interval:g} s = {r.steps_per_sample} steps "
                            f"(at most {r.limits['sample_interval_max']:.3g} s)"),
        ("settling", (f"{r.settle_time:g} s at most with the drum at rest, from "
                      + ("a hexagonal lattice" if r.fill is not None else "random positions")
                      if r.count > 1 else "none (one particle)")),
        ("neighbour search", "cell list" if r.cell_list else "all pairs"),
        ("centrifugal criterion", f"every particle within {r.wall_gap_tolerance:g} m of the wall and advancing "
                                  f">= {r.min_orbit_rate:g} x the drum over {r.window_revolutions:g} revolutions, "
                                  f"held {r.hold_revolutions:g} revolutions beyond the first window"),
        ("undecided", f"held less than that, lost less than that ago, or a ring on the wall whose orbit rate "
                      f"rose > {r.drift_tolerance:g} over the hold; then the run goes on to at most "
                      f"{r.max_end_factor:g} x time.end ({r.n_steps_cap} steps)"),
        ("early stop", f"{'on' if r.early_stop else 'off'} (centrifugal, or {r.periodic_cycles} periodic cycles "
                       f"within {math.degrees(r.periodic_tolerance):g} deg below 90 deg)"),
        ("run id", r.run_id),
    ]
    return rows
