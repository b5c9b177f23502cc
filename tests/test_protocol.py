"""Drive protocols of critical sweeps (``drumsweep.protocol``, ``sweep.protocols``): how each run is
driven, the quasi-static series of rates, the protocol columns, and the co-rotation reading."""
from __future__ import annotations

import math

import pandas as pd
import pytest

from drumsweep import kernels as k
from drumsweep.config import ConfigError, Protocol, Scene, parse_config, scene_with
from drumsweep.engine import run_scene
from drumsweep.protocol import Drive, FixedRate, RateSeries, intervals_overlap
from drumsweep.scene import resolve
from drumsweep.search import CountCurve, OmegaCurve, plan
from drumsweep.sweep import execute

CRITICAL_N = {"scene": {"drum": {"omega": 50.0}, "particles": {"rotating": True},
                        "contact": {"friction": 0.25, "wall_friction": 0.5}, "time": {"end": 2.0, "settle_time": 0.2}},
              "sweep": {"kind": "critical_n", "wall_friction": [0.5], "friction": [0.25],
                        "count": {"min": 4, "max": 12}, "seeds": [1, 2]},
              "output": {"trajectory": False}}


@pytest.mark.unit
def test_each_drive_sets_the_scene_of_a_run():
    assert Drive("i", "impulsive").changes(50.0, 10.0) == {}
    spin_up = Drive.of("up", Protocol(kind="spin_up", rate=5.0), from_omega=0, form_time=0)
    assert spin_up.changes(50.0, 10.0) == {"drum.omega_start": 0.0, "drum.spin_up_time": 10.0, "time.end": 20.0}
    down = Drive.of("down", Protocol(kind="spin_down"), from_omega=75.0, form_time=10.0)  # the sweep's defaults
    assert (down.rate, down.from_omega, down.form_time) == (10.0, 75.0, 10.0)
    assert down.changes(50.0, 10.0) == {"drum.omega_start": 75.0, "drum.hold_time": 10.0, "drum.spin_up_time": 2.5,
                                        "time.end": 22.5}
    with pytest.raises(ValueError, match="below the run's Omega"):
        down.changes(80.0, 10.0)
    quasi = Drive.of("q", Protocol(kind="quasi_static", max_halvings=3), from_omega=0, form_time=0)
    assert quasi.rates() == [20.0, 10.0, 5.0, 2.5]
    assert quasi.changes(50.0, 10.0, rate=2.5)["drum.spin_up_time"] == 20.0


def test_the_scenes_of_the_drives_ramp_as_they_say():
    """A spin-up reaches the run's Omega at the end of its ramp; a spin-down holds at its start
    speed, then falls to the run's Omega; both turn the drum by the profile's integral."""
    scene = resolve(scene_with(Scene(), {**Drive("d", "spin_down", 10.0, 75.0, 2.0).changes(50.0, 1.0),
                                         "drum.omega": 50.0}))
    profile = k.DrumProfile(scene.omega_start, scene.omega, scene.omega_end, scene.hold_time, scene.spin_up_time,
                            scene.ramp_end)
    assert k.drum_omega(1.0, profile) == 75.0 and k.drum_omega(3.25, profile) == pytest.approx(62.5)
    assert k.drum_omega(4.6, profile) == 50.0 and scene.end_time == pytest.approx(5.5)
    assert k.drum_angle(4.5, profile) == pytest.approx(75.0 * 2.0 + 0.5 * (75.0 + 50.0) * 2.5)


@pytest.mark.unit
def test_protocols_are_names_or_definitions_and_refused_in_one_line():
    base = {"kind": "critical_omega", "wall_friction": [0.9]}
    assert list(parse_config({"sweep": base}).sweep.protocols) == ["impulsive"]  # the default
    named = parse_config({"sweep": {**base, "protocols": ["impulsive", "quasi_static"]}}).sweep.protocols
    assert [p.kind for p in named.values()] == ["impulsive", "quasi_static"]
    own = parse_config({"sweep": {**base, "protocols": {"slow": {"kind": "spin_up", "rate": 2.0},
                                                       "from_above": {"kind": "spin_down", "from": 80.0,
                                                                      "rate": 5.0}}}}).sweep.protocols
    assert own["from_above"].from_omega == 80.0 and own["slow"].rate == 2.0
    again = parse_config(parse_config({"sweep": {**base, "protocols": {"x": {"kind": "spin_down", "from": 60.0}}}})
                         .model_dump())  # sweep.yaml's config reads back
    assert again.sweep.protocols["x"].from_omega == 60.0
    for bad, message in ((["fast"], "'fast' is not a protocol name"),
                         ({"x": {"kind": "spin_up", "from": 3.0}}, "x: from: not used by kind spin_up"),
                         ({"x": {"kind": "impulsive", "rate": 3.0}}, "x: rate: not used by kind impulsive"),
                         ({"x y": {"kind": "impulsive"}}, "a protocol's name is letters"),
                         ({"x": {"kind": "spin_up", "rat": 2}}, "sweep.protocols.x.rat: unknown key")):
        with pytest.raises(ConfigError, match=message):
            parse_config({"sweep": {**base, "protocols": bad}})


@pytest.mark.unit
def test_the_impulsive_protocol_keeps_the_run_ids_of_a_sweep_without_protocols():
    data = {"scene": {"time": {"end": 3.0}}, "sweep": {"kind": "critical_omega", "wall_friction": [0.5, 0.9]}}
    default = plan(parse_config(data)).next_round()
    named = plan(parse_config({**data, "sweep": {**data["sweep"], "protocols": ["impulsive", "spin_up"]}})).next_round()
    ids = {run.run_id for run in default}
    assert ids == {run.run_id for run in named if run.params["protocol"] == "impulsive"}
    base = scene_with(parse_config(data).scene, {"particles.count": 1, "particles.rotating": False})
    assert default[0].run_id == resolve(scene_with(base, {"contact.wall_friction": 0.5, "drum.omega": 5.0})).run_id
    ramped = [run for run in named if run.params["protocol"] == "spin_up"]
    assert all(run.params["ramp_rate"] == 10.0 and run.run_id not in ids for run in ramped)
    assert all(math.isnan(run.params["ramp_rate"]) for run in default)


class _Curve:
    """A made-up curve that is done at once with a given threshold."""

    def __init__(self, value):
        self.value, self.done, self.outcomes = value, True, {}

    def advance(self):
        pass

    def pending(self):
        return []

    def runs_estimate(self):
        return 0


@pytest.mark.unit
def test_a_quasi_static_series_halves_the_rate_until_two_rates_agree_or_the_cap():
    thresholds = {20.0: 6, 10.0: 11, 5.0: 11, 2.5: 11}
    series = RateSeries(lambda rate: _Curve(thresholds[rate]), [20.0, 10.0, 5.0, 2.5],
                        lambda a, b: a.value == b.value, lambda c: float(c.value))
    series.advance()
    assert series.done and series.converged and series.rates == [20.0, 10.0, 5.0]
    assert series.final.value == 11 and series.rates_text() == "20:6;10:11;5:11"
    assert "stopped moving between 10 and 5" in series.notes()[0]
    moving = RateSeries(lambda rate: _Curve(rate), [20.0, 10.0, 5.0], lambda a, b: a.value == b.value,
                        lambda c: float(c.value))
    moving.advance()
    assert moving.done and not moving.converged and moving.rates == [20.0, 10.0, 5.0]
    assert "still moved at the slowest rate, 5 rad/s^2" in moving.notes()[0]
    assert FixedRate(_Curve(3), None).pending() == [] and FixedRate(_Curve(3), 2.0).rate == 2.0


@pytest.mark.unit
def test_a_quasi_static_series_that_finds_no_threshold_at_two_rates_says_so():
    # One particle spun up from rest slides at its friction angle and never rides with the wall:
    # two rates without a threshold agree, and the note says there is none rather than a rate.
    none = RateSeries(lambda rate: _Curve(math.nan), [20.0, 10.0, 5.0],
                      lambda a, b: math.isnan(a.value) and math.isnan(b.value), lambda c: c.value)
    none.advance()
    assert none.done and none.converged and none.rates_text() == "20:NA;10:NA"
    assert none.notes() == ["quasi-static: no threshold; the centrifugal state did not form within the sweep's "
                            "range on ramps of 20 nor 10 rad/s^2"]


@pytest.mark.unit
def test_intervals_overlap_with_open_ends():
    assert intervals_overlap(1, 3, 2, 4) and intervals_overlap(1, 3, 3, 5) and not intervals_overlap(1, 2, 3, 4)
    assert intervals_overlap(math.nan, 3, 2, math.nan) and intervals_overlap(5, math.nan, 1, 6)


@pytest.mark.unit
def test_omega_curves_of_two_rates_agree_within_the_tolerance():
    from drumsweep.search import _omega_curves_agree

    def curve(low, high):
        c = OmegaCurve(0.9, [5.0, 40.0], 1.0)
        c.stage, c.low, c.high = "done", low, high
        return c

    assert _omega_curves_agree(curve(14.0, 15.0), curve(14.5, 15.5))
    assert not _omega_curves_agree(curve(14.0, 15.0), curve(16.0, 17.0))
    assert _omega_curves_agree(curve(40.0, None), curve(40.0, None))  # no centrifugal state at either rate
    assert not _omega_curves_agree(curve(14.0, 15.0), curve(40.0, None))


@pytest.mark.unit
def test_the_co_rotation_reading_is_read_off_the_same_runs():
    """Rings that ride but roll (state centrifugal, co-rotation not) from N = 6, rigid from N = 10:
    N_c 6 by the ring, 10 by co-rotation, from the runs the ring search asked for."""
    curve = CountCurve(0.25, 0.5, 2, 12, [1, 2], 0.5)
    while not curve.done:
        curve.advance()
        for n, seed in curve.pending():
            ring = "centrifugal" if n >= 6 else "not_centrifugal"
            co = "centrifugal" if n >= 10 else "not_centrifugal"
            curve.record(n, seed, {"state": ring, "state_co_rotating": co, "orbit_rate": 0.7})
    row = curve.summary_row(0.1, 0.01)
    assert row["n_c"] == 6
    evaluated = curve.evaluated()
    assert row["n_c_co_rotating"] == min(n for n in evaluated if n >= 10)
    assert row["fractions_co_rotating"].startswith(f"{evaluated[0]}:0")


@pytest.mark.unit
def test_check_prints_each_protocols_drive():
    lines = plan(parse_config({**CRITICAL_N, "sweep": {**CRITICAL_N["sweep"],
                                                       "protocols": ["impulsive", "spin_down"]}})).describe()
    text = "\n".join(lines)
    assert "protocol impulsive: the drum at Omega from t = 0, 2 s" in text
    assert "protocol spin_down: 75 rad/s for 2 s (the centrifugal state must form there), then Omega falls at " \
           "10 rad/s^2" in text


def test_a_spin_down_whose_state_never_forms_is_undecided():
    """mu_w 0.5: one particle never rides at 40 rad/s, so the hold ends without the state: the
    run is undecided (stop reason not_formed), and stops there."""
    changes = {"contact.wall_friction": 0.5, "drum.omega": 20.0, "time.end": 2.0,
               **Drive("d", "spin_down", 10.0, 40.0, 2.0).changes(20.0, 2.0)}
    out = run_scene(resolve(scene_with(Scene(), changes)), keep_trajectory=False).outcome
    assert out["state"] == "undecided" and out["stop_reason"] == "not_formed" and out["regime"] == ""
    assert out["simulated_time_s"] == pytest.approx(2.0, abs=2e-3)  # it stopped at the hold's end
    formed = {**changes, "contact.wall_friction": 0.9}
    out = run_scene(resolve(scene_with(Scene(), formed)), keep_trajectory=False).outcome
    assert out["state"] == "centrifugal" and out["stop_reason"] != "not_formed"


def test_a_critical_n_sweep_runs_one_curve_per_protocol(tmp_path):
    data = {**CRITICAL_N, "sweep": {**CRITICAL_N["sweep"],
                                    "protocols": {"impulsive": {"kind": "impulsive"},
                                                  "quasi": {"kind": "quasi_static", "rate": 20.0, "max_halvings": 1}}}}
    execute(parse_config(data), tmp_path / "out", jobs=1, progress=False)
    summary = pd.read_csv(tmp_path / "out" / "summary.csv")
    results = pd.read_csv(tmp_path / "out" / "results.csv")
    assert list(summary["protocol"]) == ["impulsive", "quasi"]
    assert math.isnan(summary.loc[0, "ramp_rate"]) and summary.loc[1, "ramp_rate"] in (20.0, 10.0)
    assert set(results["protocol"]) == {"impulsive", "quasi"}
    assert set(results.loc[results["protocol"] == "quasi", "ramp_rate"]) <= {20.0, 10.0}
    for column in ("n_c_co_rotating", "n_c_co_rotating_low", "n_c_co_rotating_high", "rates"):
        assert column in summary
    rates = str(summary.loc[1, "rates"])
    assert rates.startswith("20:") and summary.loc[1, "runs"] == (results["protocol"] == "quasi").sum()


@pytest.mark.unit
def test_a_bed_s_onset_and_loss_are_searched_side_by_side_over_fills():
    # critical_omega with a fill axis: each (protocol, fill) is a curve of its own; spin_up runs
    # start the bed from rest, spin_down ones turn it at the top of the Omega range first.
    data = {"scene": {"drum": {"diameter": 0.2}, "particles": {"fill": 0.3, "rotating": True},
                      "contact": {"friction": 0.5, "wall_friction": 0.9}, "time": {"end": 2.0}},
            "sweep": {"kind": "critical_omega", "wall_friction": [0.9], "fill": [0.2, 0.4],
                      "omega": {"min": 10.0, "max": 30.0, "tolerance": 1.0, "coarse_points": 3},
                      "protocols": ["spin_up", "spin_down"]}}
    runs = plan(parse_config(data)).next_round()
    curves = {(run.params["protocol"], run.params["fill"]) for run in runs}
    assert curves == {("spin_up", 0.2), ("spin_up", 0.4), ("spin_down", 0.2), ("spin_down", 0.4)}
    up = next(run.scene for run in runs if run.params["protocol"] == "spin_up" and run.params["omega"] == 20.0)
    down = next(run.scene for run in runs if run.params["protocol"] == "spin_down" and run.params["omega"] == 20.0)
    assert (up.omega_start, up.spin_up_time, up.omega) == (0.0, 2.0, 20.0)
    assert (down.omega_start, down.hold_time, down.spin_up_time, down.omega) == (30.0, 2.0, 1.0, 20.0)
    assert up.count > 1 and up.fill in (0.2, 0.4)
