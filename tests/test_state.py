"""The final, held centrifugal state (kernels.observe_state) on made-up and on simulated runs."""
from __future__ import annotations

import math

import numpy as np
import pytest

from drumsweep import engine
from drumsweep import kernels as k
from drumsweep.config import Scene
from drumsweep.scene import resolve

WINDOW = 4.0 * math.pi  # two revolutions
HOLD = 8.0 * math.pi  # four revolutions
OMEGA = 10.0  # rad/s of the made-up runs
DT = 1.0e-3  # their sample interval [s]


def _replay(phi: np.ndarray, on_wall: np.ndarray, min_rate: float = 0.9, drift: float = 0.02):
    samples = phi.shape[0]
    drum = OMEGA * DT * np.arange(samples)
    return k.replay_states(np.ascontiguousarray(phi), drum, np.ascontiguousarray(on_wall), WINDOW, HOLD, min_rate,
                           drift)


def _samples(seconds: float) -> np.ndarray:
    return np.arange(int(round(seconds / DT)) + 1) * DT


def test_riding_from_the_start_is_centrifugal_once_held_with_its_onset_at_zero():
    t = _samples(8.0)
    phi = (1.05 * OMEGA * t)[:, None]  # a stuck particle orbits a little faster than the drum
    states, onsets, rates = _replay(phi, np.ones_like(phi, dtype=bool))
    held_at = (WINDOW + HOLD) / OMEGA  # 3.77 s
    first = np.argmax(states == k.STATE_CENTRIFUGAL) * DT
    assert first == pytest.approx(held_at, abs=2 * DT)
    assert np.all(states[(t > 0) & (t < held_at - 2 * DT)] == k.STATE_UNDECIDED)  # passing, not yet held
    assert np.all(states[t >= held_at + 2 * DT] == k.STATE_CENTRIFUGAL)
    assert onsets[-1] == 0
    assert rates[-1] == pytest.approx(1.05, rel=1e-12)


def test_a_state_lost_after_it_held_is_not_centrifugal_and_undecided_just_after():
    t = _samples(12.0)
    lost = 6.0
    phi = np.where(t < lost, 1.05 * OMEGA * t, 1.05 * OMEGA * lost + 0.3 * np.sin(t - lost))[:, None]
    on_wall = (t < lost)[:, None]  # it falls off the wall and stays at the bottom
    states, onsets, _ = _replay(phi, on_wall)
    at = lambda seconds: states[int(round(seconds / DT))]  # noqa: E731
    assert at(5.0) == k.STATE_CENTRIFUGAL
    assert at(lost + 0.5 * HOLD / OMEGA) == k.STATE_UNDECIDED  # lost less than a hold ago
    assert at(lost + 1.2 * HOLD / OMEGA) == k.STATE_NOT_CENTRIFUGAL
    assert states[-1] == k.STATE_NOT_CENTRIFUGAL and onsets[-1] == -1


def test_a_ring_on_the_wall_whose_orbit_rate_still_rises_is_undecided():
    t = _samples(12.0)
    rising = 0.6 + 0.02 * t  # orbit rate 0.6 -> 0.84: lags the 0.9 threshold, catching up at 0.02 per s
    steady = np.full_like(t, 0.8)
    on_wall = np.ones((t.size, 1), dtype=bool)
    for rate, expected in ((rising, k.STATE_UNDECIDED), (steady, k.STATE_NOT_CENTRIFUGAL)):
        phi = np.cumsum(rate * OMEGA * DT)[:, None]
        states, _, rates = _replay(phi, on_wall, drift=0.01)
        assert states[-1] == expected
    # the same ring counts as centrifugal under the looser ring criterion
    phi = np.cumsum(rising * OMEGA * DT)[:, None]
    states, _, _ = _replay(phi, on_wall, min_rate=0.5)
    assert states[-1] == k.STATE_CENTRIFUGAL


def _outcome(**changes):
    return engine.run_scene(resolve(Scene.model_validate(changes)), keep_trajectory=False).outcome


def test_centrifugal_while_the_drum_slows_then_lost_is_not_reported_centrifugal():
    # Omega falls from 20 to 5 rad/s over 8 s: the particle (mu_w 0.9) rides with the wall, the
    # state holds (2.09-2.46 s, measured), then it is lost as Omega drops (free flight at 2.8 s).
    scene = resolve(Scene.model_validate({
        "drum": {"omega": 20.0, "omega_start": 5.0, "spin_down_time": 8.0},
        "contact": {"wall_friction": 0.9}, "time": {"end": 6.0},
    }))
    result = engine.run_scene(scene)
    traj = result.trajectory
    states, _, _ = k.replay_states(np.ascontiguousarray(traj.phi_unwrapped), traj.drum_angle, traj.wall_contact,
                                   2 * math.pi * scene.window_revolutions, 2 * math.pi * scene.hold_revolutions,
                                   scene.min_orbit_rate, scene.drift_tolerance)
    assert (states == k.STATE_CENTRIFUGAL).sum() > 100  # it was held for a while
    assert result.outcome["state"] == "not_centrifugal"
    assert result.outcome["centrifugal"] is False
    assert result.outcome["stop_reason"] == "end"  # no early stop while Omega changes
    assert result.outcome["free_flight"]


def test_spin_up_counts_revolutions_as_drum_angle():
    # mu_w 1.5 sticks from the start: during a 0.3 s spin-up to 30 rad/s the drum turns 0.72 rev,
    # so the state sets in within the first drum revolution: regime III.
    out = _outcome(drum={"omega": 30.0, "spin_up_time": 0.3}, contact={"wall_friction": 1.5})
    assert out["state"] == "centrifugal"
    assert out["regime"] == "III"
    assert out["revolutions_to_centrifugal"] < 1.0


def test_no_periodic_stop_while_omega_ramps():
    # mu_w 0.47 oscillates periodically; Omega ramps to 60 rad/s over 20 s: the run may not stop
    # as periodic while Omega(t) still changes (it did at 2.24 s, Omega(t) = 6.7, before).
    out = _outcome(drum={"omega": 60.0, "spin_up_time": 20.0}, contact={"wall_friction": 0.47}, time={"end": 6.0})
    assert out["stop_reason"] == "end"
    assert out["simulated_time_s"] == pytest.approx(6.0)


def test_an_undecided_run_extends_itself_up_to_the_cap():
    # mu_w 0.9, Omega 20: centrifugal from the start, held after 6 revolutions = 1.885 s.
    base = {"drum": {"omega": 20.0}, "contact": {"wall_friction": 0.9}}
    extended = _outcome(**base, time={"end": 1.0})
    assert extended["state"] == "centrifugal" and extended["stop_reason"] == "extended"
    assert extended["simulated_time_s"] == pytest.approx(6 * math.pi / 10.0, abs=2e-3)
    at_cap = _outcome(**base, time={"end": 0.5})  # cap 1.5 s < 1.885 s
    assert at_cap["state"] == "undecided" and at_cap["stop_reason"] == "cap"
    assert at_cap["simulated_time_s"] == pytest.approx(1.5)
    assert at_cap["regime"] == ""
    never = _outcome(**base, time={"end": 1.0}, outcome={"max_end_factor": 1.0})
    assert never["state"] == "undecided" and never["stop_reason"] == "end"
    assert never["simulated_time_s"] == pytest.approx(1.0)


def test_a_stuck_particle_co_rotates_from_the_ring_s_own_onset():
    # mu_w 0.9, Omega 20: the non-rotating particle rides with the wall, orbit rate 1: both
    # readings pass the same windows, so their onsets are the same sample.
    out = _outcome(drum={"omega": 20.0}, contact={"wall_friction": 0.9})
    assert out["state"] == out["state_co_rotating"] == "centrifugal"
    assert out["t_co_rotating_s"] == pytest.approx(out["t_centrifugal_s"], abs=1e-9)


def test_an_early_stop_waits_for_the_co_rotation_reading_and_does_not_change_it():
    # 14 rotating particles at Omega 50, mu_w 0.5, mu 0.25, seed 1: a ring forms within ~1.2 s
    # and lags the wall (orbit rate ~0.8), so the ring criterion passes and co-rotation fails.
    # The early stop comes once both readings are decided; a run of the same length without
    # early stop reads the same states.
    base = {"drum": {"omega": 50.0}, "particles": {"count": 14, "rotating": True},
            "contact": {"friction": 0.25, "wall_friction": 0.5}, "seed": 1}
    stopped = _outcome(**base, time={"end": 15.0})
    assert stopped["stop_reason"] == "centrifugal"
    assert stopped["state"] == "centrifugal" and stopped["state_co_rotating"] == "not_centrifugal"
    assert stopped["orbit_rate"] < 0.9
    full = _outcome(**base, time={"end": stopped["simulated_time_s"]}, outcome={"early_stop": False})
    assert full["stop_reason"] == "end"
    assert (full["state"], full["state_co_rotating"]) == (stopped["state"], stopped["state_co_rotating"])


def test_a_state_carried_down_a_ramp_is_judged_at_the_final_speed_before_an_early_stop():
    # mu_w 1.0: the particle rides with the wall at 30 rad/s (formed in a 2-s hold), then Omega
    # falls over 1.8 s to 10 rad/s, below the contact-over-the-top bound 13.29 rad/s: it drops
    # off.  The held state came down the ramp with it; a run that stopped on it at the ramp's
    # end called it centrifugal.  Stopped early or run to the end, it is not.
    drum = {"omega": 10.0, "omega_start": 30.0, "hold_time": 2.0, "spin_up_time": 1.8}
    base = {"contact": {"wall_friction": 1.0}, "time": {"end": 8.0}}
    early = _outcome(drum=drum, **base)
    full = _outcome(drum=drum, **base, outcome={"early_stop": False})
    assert full["state"] == early["state"] == "not_centrifugal"
    kept = _outcome(drum={**drum, "omega": 20.0}, **base)  # above the bound: it rides on
    assert kept["state"] == "centrifugal" and kept["stop_reason"] == "centrifugal"
    # stopped only once the drum turned a window and a hold (6 revolutions) at 20 rad/s after
    # the ramp's end at 3.8 s
    assert kept["simulated_time_s"] == pytest.approx(3.8 + 6 * 2 * math.pi / 20.0, abs=2e-3)


def test_a_run_whose_windows_would_not_fit_fails_naming_the_settings(monkeypatch):
    # A drum this slow (2 rad/s: 6 revolutions take 19 s) reads its windows over every sample of
    # the run; with a ring limit of 10 kB that is refused before the run, as a failed run.
    monkeypatch.setattr(engine, "RING_MEMORY_LIMIT", 1.0e4)
    out = _outcome(drum={"omega": 2.0}, time={"end": 2.0})
    assert out["status"] == "failed" and "time.sample_interval" in out["failure_reason"]
