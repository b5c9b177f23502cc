"""Tests of the ramp thresholds (drumsweep.hysteresis) and the ``hysteresis`` sweep.

First the pure functions on made-up arrays, then one non-rotating particle (D = 0.1 m,
d = 0.01 m) on real ramps between 10 and 20 rad/s at 1 and 0.5 rad/s^2 for mu_w = 0.9 and
1.0, run end to end through ``sweep.execute``.  Each ramp run takes 0.1-0.3 s; the file
about 10 s after the kernels are compiled.
"""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

from drumsweep import analytic, engine
from drumsweep import kernels as k
from drumsweep.cli import main
from drumsweep.config import ConfigError, Scene, Time, parse_config
from drumsweep.hysteresis import ramp_thresholds, top_passes
from drumsweep.scene import resolve
from drumsweep.search import plan
from drumsweep.sweep import execute

SUMMARY_COLUMNS = ["wall_friction", "rate", "omega_up", "omega_down", "omega_down_bound", "runs", "notes"]
BOUND = analytic.omega_contact_over_top(0.045, 0.05)  # one non-rotating particle, D = 0.1 m, d = 0.01 m


# --------------------------------------------------------------------------- made-up arrays
def _ramp(dt: float = 1e-3):
    """Omega 10 -> 20 over 10 s and back over 10 s, then 0.5 s at 10: time, omega, drum angle."""
    time = np.arange(0.0, 20.5 + dt / 2, dt)
    omega = k.drum_omegas(time, k.DrumProfile(10.0, 20.0, 10.0, 0.0, 10.0, 20.0))
    drum = k.drum_angles(time, k.DrumProfile(10.0, 20.0, 10.0, 0.0, 10.0, 20.0))
    return time, omega, drum


def _rider(time, t_on, t_off, rev_per_s=2.0):
    """phi at rest until t_on, then 2 revolutions per second until t_off, then at rest."""
    return 2.0 * math.pi * rev_per_s * (np.clip(time, t_on, t_off) - t_on)


def test_thresholds_of_a_made_up_ride():
    time, omega, drum = _ramp()
    phi = _rider(time, 5.0, 12.0)  # crosses pi at 5.25 s, its last level 27 pi at 11.75 s
    wall = np.ones_like(phi, dtype=bool)
    found = ramp_thresholds(time, phi[:, None], drum, wall[:, None], omega)
    assert found["t_up"] == pytest.approx(5.25, abs=1e-9)
    assert found["omega_up"] == pytest.approx(15.25, abs=1e-9)
    assert found["t_down"] == pytest.approx(11.75, abs=1e-9)
    assert found["omega_down"] == pytest.approx(18.25, abs=1e-9)
    passes = top_passes(time, phi, wall)
    assert len(passes) == 14 and np.allclose(np.diff(passes[:, 1]), 0.5)


def test_a_pass_off_the_wall_does_not_count():
    time, omega, drum = _ramp()
    phi = _rider(time, 5.0, 12.0)
    wall = ~((time > 11.7) & (time < 11.8))  # in flight over the last level
    found = ramp_thresholds(time, phi[:, None], drum, wall[:, None], omega)
    assert found["omega_down"] == pytest.approx(18.75, abs=1e-9)  # the pass before, at 11.25 s


def test_sliding_back_over_a_level_is_one_pass():
    time, omega, drum = _ramp()
    phi = math.pi + 0.2 * np.sin(2.0 * math.pi * time) * (time > 1.0) - 0.5 * (time <= 1.0)
    passes = top_passes(time, phi, np.ones(time.size, dtype=bool))
    assert len(passes) == 1 and passes[0, 1] == pytest.approx(1.0, abs=2e-3)


def test_a_particle_that_rides_to_the_end_of_the_falling_branch_is_not_lost():
    time, omega, drum = _ramp()
    phi = _rider(time, 5.0, 19.9)
    found = ramp_thresholds(time, phi[:, None], drum, np.ones((time.size, 1), dtype=bool), omega)
    assert found["omega_up"] == pytest.approx(15.25, abs=1e-9)
    assert math.isnan(found["omega_down"])


def test_no_pass_gives_nan_and_particles_combine():
    time, omega, drum = _ramp()
    still = 0.3 * np.sin(5.0 * time)
    found = ramp_thresholds(time, still[:, None], drum, np.ones((time.size, 1), dtype=bool), omega)
    assert math.isnan(found["omega_up"]) and math.isnan(found["omega_down"])
    phi = np.column_stack([_rider(time, 5.0, 12.0), _rider(time, 6.0, 11.0)])
    found = ramp_thresholds(time, phi, drum, np.ones(phi.shape, dtype=bool), omega)
    assert found["omega_up"] == pytest.approx(16.25, abs=1e-9)  # the last to join: 6.25 s
    assert found["omega_down"] == pytest.approx(19.25, abs=1e-9)  # the first to drop: 10.75 s


def test_a_constant_drum_has_no_thresholds():
    outcome = engine.run_scene(resolve(Scene(time=Time(end=0.2))), keep_trajectory=False).outcome
    assert math.isnan(outcome["omega_up_rad_s"]) and math.isnan(outcome["omega_down_rad_s"])


# --------------------------------------------------------------------------- config
def _config(order: str = "up_down", **omega):
    return {"name": f"hysteresis-{order}", "scene": {"particles": {"count": 1, "rotating": False}},
            "sweep": {"kind": "hysteresis", "wall_friction": [0.9, 1.0],
                      "omega": {"min": 10.0, "max": 20.0, "rate": [1.0, 0.5], "order": order, **omega}}}


@pytest.mark.unit
@pytest.mark.parametrize("omega,key", [({"min": 20.0}, "sweep.omega: omega.min (20.0) must be below omega.max"),
                                        ({"rate": 0.0}, "sweep.omega.rate: every rate must be > 0"),
                                        ({"rate": [1.0, -2.0]}, "sweep.omega.rate: every rate must be > 0")])
def test_bad_ramp_is_one_line_naming_the_key(tmp_path, omega, key):
    path = tmp_path / "bad.yaml"
    path.write_text(yaml.safe_dump(_config(**omega)))
    result = CliRunner().invoke(main, ["check", str(path)])
    assert result.exit_code == 2, result.output
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and key in lines[0], result.output


@pytest.mark.unit
def test_plan_sets_the_ramp_and_turns_the_early_stop_off():
    search = plan(parse_config(_config(rate=2.0)))
    runs = search.next_round()
    assert len(runs) == 2 and {r.params["rate"] for r in runs} == {2.0}
    scene = runs[0].scene
    assert (scene.omega_start, scene.omega, scene.spin_up_time, scene.spin_down_time) == (10.0, 20.0, 5.0, 5.0)
    assert scene.end_time == pytest.approx(10.5) and not scene.early_stop and scene.n_steps_cap == scene.n_steps
    assert "2 wall_friction values x 1 rates = 2 runs" in search.describe()[0]
    down_up = plan(parse_config(_config("down_up"))).next_round()[0].scene
    assert (down_up.omega_start, down_up.omega) == (20.0, 10.0)
    with pytest.raises(ConfigError):
        parse_config({"sweep": {"kind": "hysteresis", "wall_friction": [0.9], "omega": {"rate": "fast"}}})


# --------------------------------------------------------------------------- real ramps
@pytest.fixture(scope="module")
def ramps(tmp_path_factory):
    """Both orders swept end to end: {order: (summary, results, sweep.yaml record, folder)}."""
    out = {}
    for order in ("up_down", "down_up"):
        folder = tmp_path_factory.mktemp(order)
        report = execute(parse_config(_config(order)), folder, jobs=1, progress=False)
        assert report.runs_total == 4 and report.runs_failed == 0
        out[order] = (pd.read_csv(folder / "summary.csv"), pd.read_csv(folder / "results.csv"),
                      yaml.safe_load((folder / "sweep.yaml").read_text()), folder)
    return out


def test_summary_columns_and_record(ramps):
    summary, results, record, _ = ramps["down_up"]
    assert list(summary.columns) == SUMMARY_COLUMNS
    assert len(summary) == 4 and (summary["runs"] == 1).all()
    assert {"omega_up_rad_s", "omega_down_rad_s"} <= set(results.columns)
    assert list(results.columns[1:3]) == ["wall_friction", "rate"]
    assert record["kind"] == "hysteresis"
    overrides = record["scene_overrides"]
    assert overrides["outcome.early_stop"] is False and overrides["drum.omega_start"] == 20.0
    assert overrides["time.end"] == {"1": 20.5, "0.5": 40.5}
    assert np.allclose(summary["omega_down_bound"], BOUND) and BOUND == pytest.approx(13.29, abs=0.005)


def test_one_particle_is_lost_on_the_way_down_above_the_contact_bound(ramps):
    summary = ramps["down_up"][0].set_index(["wall_friction", "rate"])
    down = summary["omega_down"]
    assert down.notna().all()
    assert (down > BOUND + 1.0).all()  # measured 15.2-15.7 rad/s
    for mu in (0.9, 1.0):
        assert abs(down[(mu, 1.0)] - down[(mu, 0.5)]) < 0.3  # measured 0.06
    assert (down[0.9] > down[1.0]).all()  # more friction keeps the particle riding to a lower Omega
    # below the speed at which sticking all the way round is possible (16.25 and 15.77 rad/s)
    for mu in (0.9, 1.0):
        assert (down[mu] < analytic.omega_stick_all_round(mu, 0.045, 0.05)).all()


def test_no_onset_on_a_slow_ramp_up(ramps):
    """omega_down < omega_up in the strongest sense: on a ramp up to 20 rad/s (above the
    impulsive-start Omega_c of about 15.5 rad/s) the particle never goes over the top.  In full
    sliding its oscillation about arctan mu_w is a closed orbit that does not depend on Omega."""
    for order in ("up_down", "down_up"):
        summary = ramps[order][0]
        assert summary["omega_up"].isna().all(), summary
        assert summary["notes"].str.contains("no pass over the top while Omega rose").all()
    results = ramps["up_down"][1]
    assert results["omega_down_rad_s"].isna().all()
    assert (results["phi_max_deg"] < 110.0).all()  # the first swing of the impulsive start at 10 rad/s


def test_figures_from_the_sweep_and_from_the_summary_alone(ramps, tmp_path):
    from drumsweep.analysis import load_sweep
    from drumsweep.plot import make_figures, new_figure, plot_hysteresis_thresholds

    folder = ramps["down_up"][3]
    written = make_figures(load_sweep(folder), tmp_path, run_limit=0)
    assert sorted(p.name for p in written) == ["hysteresis_loop_mu0.9.png", "hysteresis_loop_mu1.png",
                                              "hysteresis_thresholds.png"]
    _, ax = new_figure()
    assert plot_hysteresis_thresholds(ramps["down_up"][0], ax, omega_max=20.0) is ax
