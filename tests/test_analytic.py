"""Numbers of Ristow (1998) sections 2, 4, 5 reproduced by drumsweep.analytic, and the rigid-contact
stick-slip reference of the DEM's Omega_c."""
from __future__ import annotations

import math

import numpy as np
import pytest

from drumsweep import analytic as an

pytestmark = pytest.mark.unit

D = 0.10  # drum diameter [m]
d = 0.01  # particle diameter [m]
R = an.centre_radius(D, d)  # 0.045 m
WALL_RADIUS = D / 2


def test_centre_radius():
    assert R == pytest.approx(0.045, abs=1e-15)
    with pytest.raises(ValueError):
        an.centre_radius(0.01, 0.01)


def test_fixpoint_angle():
    assert an.fixpoint_angle(0.47) == pytest.approx(math.atan(0.47))
    assert an.fixpoint_angle(1.0) == pytest.approx(math.pi / 4)


@pytest.mark.parametrize(
    "mu, expected_deg",
    [(0.2, 23.25), (0.47, 60.31), (0.6, 88.97), (0.65, 108.18)],
)
def test_turning_angle_paper_examples(mu, expected_deg):
    assert abs(an.turning_angle_deg(mu) - expected_deg) < 0.01
    assert an.turning_angle(mu) == pytest.approx(math.radians(an.turning_angle_deg(mu)))


@pytest.mark.parametrize("mu, expected_deg", [(0.2, 23.2503), (0.47, 60.3076), (0.6, 88.9700),
                                              (0.65, 108.1792)])
def test_turning_angle_solves_eq_one_part3(mu, expected_deg):
    delta = an.turning_angle(mu)
    lhs = math.sin(delta)
    rhs = (1 - 2 * mu**2) / (3 * mu) * (math.exp(2 * mu * delta) - math.cos(delta))
    assert lhs == pytest.approx(rhs, abs=1e-12)
    assert math.degrees(delta) == pytest.approx(expected_deg, abs=1e-4)


@pytest.mark.parametrize("mu", [0.71, 0.8, an.SLIDING_LIMIT_FRICTION, 0.0, -0.3])
def test_turning_angle_nan_without_solution(mu):
    assert math.isnan(an.turning_angle(mu))
    assert math.isnan(an.turning_angle_deg(mu))


def test_turning_angle_small_friction_and_limit():
    # for μ_w -> 0 the turning angle is ≈ 2 μ_w; just below 1/√2 it approaches π (not ∞)
    assert an.turning_angle(1e-4) == pytest.approx(2e-4, rel=1e-3)
    assert math.pi * 0.95 < an.turning_angle(0.707) < math.pi


def test_critical_friction_for_90deg():
    mu90 = an.critical_friction_for_90deg()
    # measured: 0.603342
    assert mu90 == pytest.approx(0.6, abs=0.005)
    assert mu90 == pytest.approx(0.603342, abs=1e-5)
    assert an.turning_angle(mu90) == pytest.approx(math.pi / 2, abs=1e-10)
    assert an.SLIDING_LIMIT_FRICTION == pytest.approx(1 / math.sqrt(2))


@pytest.mark.parametrize("mu", [0.2, 0.35, 0.47, 0.55])
def test_ode_turning_point_matches_turning_angle(mu):
    t_turn, phi_turn = an.first_turning_point(mu, R)
    assert phi_turn == pytest.approx(an.turning_angle(mu), abs=1e-6)
    assert 0 < t_turn < 2 * math.pi / an.small_oscillation_omega(mu, R)


@pytest.mark.parametrize("mu", [0.2, 0.47, 0.6])
def test_sliding_rate_squared_zero_at_ends_positive_between(mu):
    delta = an.turning_angle(mu)
    scale = an.GRAVITY / R
    assert an.sliding_rate_squared(0.0, mu, R) == pytest.approx(0.0, abs=1e-12 * scale)
    assert an.sliding_rate_squared(delta, mu, R) == pytest.approx(0.0, abs=1e-10 * scale)
    inner = np.linspace(0, delta, 201)[1:-1]
    values = an.sliding_rate_squared(inner, mu, R)
    assert isinstance(values, np.ndarray) and values.shape == inner.shape
    assert np.all(values > 0)
    # beyond the turning point the angle is not reached
    assert an.sliding_rate_squared(delta * 1.01, mu, R) < 0


def test_sliding_rate_squared_matches_ode():
    mu, rate0 = 0.3, 2.0
    t, phi, rate = an.full_sliding_trajectory(mu, R, 0.05, phi_rate0=rate0, max_step=1e-3)
    rising = rate > 0
    expected = an.sliding_rate_squared(phi[rising], mu, R, phi_rate0=rate0)
    np.testing.assert_allclose(rate[rising] ** 2, expected, rtol=1e-7, atol=1e-9)


@pytest.mark.slow
def test_small_oscillation_frequency_from_ode():
    mu = 0.47
    phi_fix = an.fixpoint_angle(mu)
    omega = an.small_oscillation_omega(mu, R)
    assert omega == pytest.approx(math.sqrt(an.GRAVITY / (R * math.cos(phi_fix))))
    period = 2 * math.pi / omega
    t, phi, _ = an.full_sliding_trajectory(
        mu, R, 3.3 * period, phi0=phi_fix + math.radians(0.5), max_step=1e-4
    )
    # interior local maxima, refined by a parabola through the three samples around each
    k = np.nonzero((phi[1:-1] > phi[:-2]) & (phi[1:-1] >= phi[2:]))[0] + 1
    assert len(k) >= 3
    t_max = []
    for i in k:
        coeffs = np.polyfit(t[i - 1:i + 2] - t[i], phi[i - 1:i + 2], 2)
        t_max.append(t[i] - coeffs[1] / (2 * coeffs[0]))
    measured_omega = 2 * math.pi / np.mean(np.diff(t_max))
    assert measured_omega == pytest.approx(omega, rel=1e-3)


def test_small_oscillation_omega_value():
    # μ_w = 0.47, R = 0.045 m: ω = 15.52 rad/s, period 0.405 s
    assert an.small_oscillation_omega(0.47, R) == pytest.approx(15.5203, abs=1e-3)
    assert an.small_oscillation_omega(0.0, R) == pytest.approx(an.omega_centrifugal_threshold(R))


def test_centrifugal_thresholds():
    assert abs(an.omega_centrifugal_threshold(R) - 14.8) < 0.05
    assert abs(an.omega_contact_over_top(R, WALL_RADIUS) - 13.3) < 0.05
    # measured: 16.2468 rad/s
    stick = an.omega_stick_all_round(0.9, R, WALL_RADIUS)
    assert abs(stick - 16.2) < 0.05
    assert stick == pytest.approx(math.sqrt(an.GRAVITY * R * math.sqrt(1 + 1 / 0.81)) / WALL_RADIUS)
    # with the wall at the particle centre radius, contact over the top is the sqrt(g/R) threshold
    assert an.omega_contact_over_top(R, R) == pytest.approx(an.omega_centrifugal_threshold(R))
    # sticking all round is harder than just keeping contact at the top
    assert stick > an.omega_contact_over_top(R, WALL_RADIUS)


def test_stick_all_round_condition_brute_force():
    mu = 0.9
    omega = an.omega_stick_all_round(mu, R, WALL_RADIUS)
    phi = np.linspace(-math.pi, math.pi, 100001)
    g = an.GRAVITY

    def worst(om):
        v2_over_r = (om * WALL_RADIUS) ** 2 / R
        return np.max(g * np.abs(np.sin(phi)) - mu * (v2_over_r + g * np.cos(phi)))

    assert worst(omega) == pytest.approx(0.0, abs=1e-6)
    assert worst(omega * 0.999) > 0
    assert worst(omega * 1.001) < 0


def test_critical_count():
    assert an.critical_count(0.5, D, d) == 12
    assert an.critical_count(0.6, D, d) == 11
    assert an.critical_count_bound(0.5, D, d) == pytest.approx(10 * (math.pi / 2 - math.atan(0.5)) + 0.5)


def test_ring_capacity():
    assert an.ring_capacity(D, d) == 28


def test_rigid_stick_slip_threshold_lies_between_the_analytic_bounds():
    assert not an.rigid_centrifugal(14.0, 0.9, R, WALL_RADIUS)  # above contact over the top, below Omega_c
    assert an.rigid_centrifugal(16.0, 0.9, R, WALL_RADIUS)  # below sticking all round, above Omega_c
    omega_c = an.rigid_critical_omega(0.9, tolerance=0.02, radius=R, wall_radius=WALL_RADIUS)
    assert omega_c == pytest.approx(15.585, abs=0.02)
    assert an.omega_contact_over_top(R, WALL_RADIUS) < omega_c < an.omega_stick_all_round(0.9, R, WALL_RADIUS)
