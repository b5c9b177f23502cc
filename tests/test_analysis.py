"""Tests of drumsweep.analysis: reading sweep folders, the summary table, per-run series.

The sweeps are tiny real ones, made once per test session by the ``sweeps`` fixture of
tests/conftest.py (shared with tests/test_plot.py).
"""
from __future__ import annotations

import math
import re
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner

from drumsweep import analysis
from drumsweep.cli import main
from drumsweep.outcome import oscillation, turning_points
from drumsweep.result import Trajectory
from drumsweep.store import OutputFolder, StoreError


# --------------------------------------------------------------------------- reading folders
def test_load_sweep_knows_each_kind(sweeps, sweep_configs):
    expected = {"critical_omega": "critical_omega", "critical_n": "critical_n", "grid_1d": "grid",
                "grid_2d": "grid", "grid_many": "grid", "scene": "scene"}
    for key, kind in expected.items():
        data = analysis.load_sweep(sweeps[key])
        assert data.kind == kind
        assert len(data.results) >= 1
        assert data.summary is not None
        assert data.name == sweep_configs[key]["name"]


def test_parameter_columns(sweeps):
    assert analysis.load_sweep(sweeps["critical_omega"]).parameter_columns == ["protocol", "ramp_rate", "wall_friction",
                                                                                "omega"]
    assert analysis.load_sweep(sweeps["critical_n"]).parameter_columns == ["protocol", "ramp_rate", "friction",
                                                                            "wall_friction", "count", "seed"]
    assert analysis.load_sweep(sweeps["grid_2d"]).parameter_columns == ["contact.wall_friction", "drum.omega"]
    assert analysis.load_sweep(sweeps["scene"]).parameter_columns == []
    # without sweep.yaml's list, the columns before the outcomes
    frame = pd.DataFrame(columns=["run_id", "a.b", "seed", "status", "centrifugal"])
    assert analysis.parameter_columns(frame) == ["a.b", "seed"]


def test_geometry_from_the_config(sweeps):
    geometry = analysis.load_sweep(sweeps["critical_omega"]).geometry
    assert geometry == {"drum_diameter": 0.10, "particle_diameter": 0.01, "gravity": 9.81}


def test_missing_folder_and_files_are_store_errors(tmp_path):
    with pytest.raises(StoreError, match="no such output folder"):
        analysis.load_sweep(tmp_path / "nope")
    (tmp_path / "empty").mkdir()
    with pytest.raises(StoreError, match="sweep.yaml"):
        analysis.load_sweep(tmp_path / "empty")
    with pytest.raises(StoreError, match="not found"):
        analysis.load_run(tmp_path / "runs" / "0123.h5")


# --------------------------------------------------------------------------- summary helpers
def test_parse_fraction_bounds():
    assert analysis.parse_fraction_bounds("12:0.4385-1;2:0-0.4345") == [(2, 0.0, 0.4345), (12, 0.4385, 1.0)]
    assert analysis.parse_fraction_bounds(float("nan")) == []
    with pytest.raises(StoreError, match="N:low-high"):
        analysis.parse_fraction_bounds("4:0.2")


def test_parse_fractions_and_spread():
    assert analysis.parse_fractions("4:0;7:0.5;10:1") == [(4, 0.0), (7, 0.5), (10, 1.0)]
    assert analysis.parse_fractions(float("nan")) == []
    assert analysis.fraction_spread("4:0;7:0.5;8:0.4;10:1;28:0.8") == (7.0, 10.0)
    assert all(math.isnan(v) for v in analysis.fraction_spread("28:0"))
    with pytest.raises(StoreError):
        analysis.parse_fractions("4-0.5")


def test_parse_values():
    assert analysis.parse_values(float("nan")) == []
    assert analysis.parse_values("") == []
    assert analysis.parse_values(15.0) == [15.0]
    assert analysis.parse_values("17.5;20") == [17.5, 20.0]


def test_regime_spans_and_boundaries():
    summary = pd.DataFrame({"wall_friction": [0.60, 0.62, 0.64, 0.66, 0.68, 0.70],
                            "regime": ["I", "I", "II", "II", "III", "III"]})
    spans = analysis.regime_spans(summary)
    assert [r for _, _, r in spans] == ["I", "II", "III"]
    assert spans[0][0] == pytest.approx(0.59) and spans[-1][1] == pytest.approx(0.71)
    assert analysis.regime_boundaries(summary) == pytest.approx({"I/II": 0.63, "II/III": 0.67})
    direct = pd.DataFrame({"wall_friction": [0.6, 0.7], "regime": ["I", "III"]})
    assert analysis.regime_boundaries(direct) == pytest.approx({"I/II": 0.65, "II/III": 0.65})


@pytest.mark.parametrize("value", [0.1 + 0.2, 15.625, 1e-7, 12.0, 2.0 / 3.0, 0.41500000000000004])
def test_format_number_round_trips(value):
    assert float(analysis.format_number(value)) == value


def test_format_number_rounds_and_marks_missing():
    assert analysis.format_number(float("nan")) == "-"
    assert analysis.format_number(None) == "-"
    assert analysis.format_number(12.0) == "12"
    assert analysis.format_number(2.0 / 3.0, digits=3) == "0.667"
    assert analysis.format_number(True) == "True"


# --------------------------------------------------------------------------- summary as printed
def _parse_table(text: str) -> tuple[list[str], list[list[str]]]:
    """The aligned table printed by `drumsweep summary`: (headers, rows) cut at the dash line."""
    lines = text.splitlines()
    rule = next(i for i, line in enumerate(lines) if line.startswith("-") and set(line) <= {"-", " "})
    spans = [m.span() for m in re.finditer(r"-+", lines[rule])]

    def cut(line: str) -> list[str]:
        line = line.ljust(spans[-1][1])
        return [line[a:b].strip() for a, b in spans[:-1]] + [line[spans[-1][0]:].strip()]

    return cut(lines[rule - 1]), [cut(line) for line in lines[rule + 1:] if line.strip()]


def _csv_cells(path: Path) -> pd.DataFrame:
    return pd.read_csv(path, dtype=str, keep_default_na=False)


def _assert_same_cell(printed: str, stored: str, where: str) -> None:
    if stored == "":
        assert printed == "-", where
        return
    try:
        number = float(stored)
    except ValueError:
        assert printed == stored, where
        return
    if stored in ("True", "False"):
        assert printed == stored, where
    else:
        assert float(printed) == number, f"{where}: printed {printed}, summary.csv {stored}"


@pytest.mark.parametrize("key", ["critical_omega", "critical_n", "grid_2d", "scene"])
def test_printed_summary_equals_summary_csv(sweeps, key):
    result = CliRunner().invoke(main, ["summary", str(sweeps[key])])
    assert result.exit_code == 0, result.output
    headers, rows = _parse_table(result.output)
    stored = _csv_cells(OutputFolder(sweeps[key]).summary_csv)
    assert [h.split(" [")[0] for h in headers] == list(stored.columns)
    assert len(rows) == len(stored)
    checked = 0
    for i, row in enumerate(rows):
        for j, column in enumerate(stored.columns):
            _assert_same_cell(row[j], stored.iloc[i, j], f"row {i}, {column}")
            checked += stored.iloc[i, j] not in ("", "True", "False")
    assert checked > 0


def test_summary_markdown_and_csv(sweeps):
    folder = sweeps["critical_omega"]
    result = CliRunner().invoke(main, ["summary", str(folder), "--format", "csv"])
    assert result.exit_code == 0
    assert result.output == OutputFolder(folder).summary_csv.read_text()
    result = CliRunner().invoke(main, ["summary", str(folder), "--format", "markdown"])
    assert result.exit_code == 0
    lines = result.output.splitlines()
    assert lines[0].startswith("| protocol | ramp_rate [rad/s^2] | wall_friction | omega_c [rad/s]")
    stored = _csv_cells(OutputFolder(folder).summary_csv)
    body = [[c.strip() for c in line.strip("|").split("|")] for line in lines[2:]]
    for i, row in enumerate(body):
        for j, column in enumerate(stored.columns):
            _assert_same_cell(row[j], stored.iloc[i, j], f"markdown row {i}, {column}")


def test_summary_digits_rounds(sweeps):
    result = CliRunner().invoke(main, ["summary", str(sweeps["critical_omega"]), "--digits", "3"])
    assert result.exit_code == 0
    headers, rows = _parse_table(result.output)
    column = [h.split(" [")[0] for h in headers].index("omega_c")
    stored = pd.read_csv(OutputFolder(sweeps["critical_omega"]).summary_csv)["omega_c"]
    for row, value in zip(rows, stored, strict=True):
        if not math.isnan(value):
            assert row[column] == f"{value:.3g}"


def test_summary_of_a_missing_folder_is_bad_input(tmp_path):
    result = CliRunner().invoke(main, ["summary", str(tmp_path / "nope")])
    assert result.exit_code == 2
    assert "no such output folder" in result.output


# --------------------------------------------------------------------------- runs
def test_load_run_and_representative_runs(sweeps):
    data = analysis.load_sweep(sweeps["critical_omega"])
    ids = analysis.representative_runs(data)
    assert 1 <= len(ids) <= 4
    regimes = set()
    for run_id in ids:
        run = analysis.load_run(data.run_path(run_id))
        assert run.run_id == run_id
        assert run.trajectory is not None and run.count == 1
        regimes.add(run.outcome["regime"])
    assert {"I", "III"} <= regimes
    assert analysis.representative_runs(analysis.load_sweep(sweeps["grid_2d"])) == []  # no trajectories


def test_run_without_trajectory_raises_missing_data(sweeps):
    data = analysis.load_sweep(sweeps["grid_2d"])
    run = analysis.load_run(data.run_path(data.results["run_id"].iloc[0]))
    assert run.trajectory is None
    with pytest.raises(analysis.MissingData, match="no trajectory"):
        run.require_trajectory()


def _circle_trajectory(rate: float = 3.0, radius: float = 0.045, samples: int = 1200) -> Trajectory:
    t = np.linspace(0.0, 8.0, samples)
    phi = 0.4 * np.sin(rate * t)  # phi(t), counter-clockwise from the downward vertical
    phidot = 0.4 * rate * np.cos(rate * t)
    x, y = radius * np.sin(phi), -radius * np.cos(phi)
    vx, vy = radius * np.cos(phi) * phidot, radius * np.sin(phi) * phidot
    ones = np.ones((samples, 1))
    return Trajectory(time=t, step=np.arange(samples), position=np.stack([x, y], -1)[:, None, :],
                      velocity=np.stack([vx, vy], -1)[:, None, :], spin=0 * ones, phi=phi[:, None],
                      phi_unwrapped=phi[:, None], wall_contact=ones.astype(bool), wall_normal_force=ones,
                      drum_angle=t * 1.0)


def test_orbital_rate_and_oscillation_of_a_known_motion():
    traj = _circle_trajectory()
    expected = 0.4 * 3.0 * np.cos(3.0 * traj.time)
    assert np.allclose(analysis.orbital_rate(traj)[:, 0], expected, atol=1e-12)
    run = analysis.RunData(path=Path("x.h5"), run_id="x", scene={"drum": {"omega": 1.0}}, outcome={},
                           trajectory=traj)
    osc = analysis.steady_oscillation(run, since=0.0)
    assert osc["max_deg"] == pytest.approx(math.degrees(0.4), abs=1e-3)
    assert osc["min_deg"] == pytest.approx(-math.degrees(0.4), abs=1e-3)
    assert osc["omega_rad_s"] == pytest.approx(3.0, rel=1e-3)
    assert osc["mean_deg"] == pytest.approx(0.0, abs=0.05)
    assert analysis.rate_on_first_rise(run, 0.2) == pytest.approx(
        0.4 * 3.0 * math.cos(math.asin(0.5)), rel=1e-2)
    assert math.isnan(analysis.rate_on_first_rise(run, 1.0))


def test_a_mean_over_no_time_is_the_plain_mean_not_a_division_by_zero():
    from drumsweep.outcome import trapezoid_mean

    assert trapezoid_mean(np.array([2.0]), np.array([0.5])) == 0.5
    assert trapezoid_mean(np.array([1.0, 1.0]), np.array([0.2, 0.4])) == pytest.approx(0.3)
    assert trapezoid_mean(np.array([0.0, 1.0, 2.0]), np.array([0.0, 1.0, 0.0])) == pytest.approx(0.5)


def test_oscillation_of_a_sinusoid():
    """<phi> = 0.3 + 0.05 sin(2 pi 1.7 t), 1 ms samples over 10 s: the known mean, amplitude,
    extremes and angular frequency, over the second half by default."""
    t = np.arange(0.0, 10.0005, 1e-3)
    omega = 2 * math.pi * 1.7
    osc = oscillation(t, 0.3 + 0.05 * np.sin(omega * t))
    assert osc.mean == pytest.approx(0.3, abs=5e-5)  # whole cycles, cut at sampled maxima
    assert osc.amplitude == pytest.approx(0.05, rel=1e-8)
    assert osc.maximum == pytest.approx(0.35, rel=1e-8)
    assert osc.minimum == pytest.approx(0.25, rel=1e-8)
    assert osc.omega == pytest.approx(omega, rel=1e-8)
    degrees = osc.degrees()
    assert degrees["mean_deg"] == pytest.approx(math.degrees(0.3), abs=3e-3)
    assert degrees["amplitude_deg"] == pytest.approx(math.degrees(0.05), rel=1e-8)
    assert degrees["omega_rad_s"] == osc.omega
    # a window that starts and ends at a minimum: cycles from minimum to minimum, same numbers
    since, until = 5.0, 7.0  # 8.5 to 11.9 cycles: minima at 8.75 ... 11.75 cycles
    window = (t >= since) & (t <= until)
    _, _, kinds = turning_points(t[window], 0.3 + 0.05 * np.sin(omega * t[window]))
    assert list(kinds) == [-1, 1, -1, 1, -1, 1, -1]
    late = oscillation(t, 0.3 + 0.05 * np.sin(omega * t), since=since, until=until)
    assert late.mean == pytest.approx(0.3, abs=5e-5)
    assert late.amplitude == pytest.approx(0.05, rel=1e-8)
    assert late.omega == pytest.approx(omega, rel=1e-8)


def test_oscillation_windows():
    """Amplitude 0.1 up to t = 8 s, then 0.05 (about 0.2, 2 Hz): since/until and the last
    cycles select either part; without whole cycles only the plain mean is left."""
    t = np.arange(0.0, 10.0005, 1e-3)
    omega = 2 * math.pi * 2.0
    angle = 0.2 + np.where(t < 8.0, 0.1, 0.05) * np.sin(omega * t)
    early = oscillation(t, angle, since=1.0, until=7.0)
    assert early.amplitude == pytest.approx(0.1, rel=1e-8)
    assert early.mean == pytest.approx(0.2, abs=5e-5)
    assert early.omega == pytest.approx(omega, rel=1e-8)
    last = oscillation(t, angle, last_cycles=3)  # maxima at 8.125 ... 9.625 s: the last 3 cycles
    assert last.amplitude == pytest.approx(0.05, rel=1e-8)
    assert last.mean == pytest.approx(0.2, abs=1e-12)
    assert last.omega == pytest.approx(omega, rel=1e-8)
    mixed = oscillation(t, angle)  # 5..10 s: three cycles of each amplitude
    assert mixed.amplitude == pytest.approx(0.08, rel=1e-8)
    ramp = oscillation(t, 0.1 * t)
    assert ramp.mean == pytest.approx(0.75)
    assert math.isnan(ramp.amplitude) and math.isnan(ramp.omega) and math.isnan(ramp.maximum)
    assert all(math.isnan(x) for x in oscillation(t[:2], angle[:2]))


def test_steady_oscillation_is_the_outcome_rule():
    traj = _circle_trajectory()
    run = analysis.RunData(path=Path("x.h5"), run_id="x", scene={}, outcome={}, trajectory=traj)
    assert analysis.steady_oscillation(run, since=1.0, until=6.0) == oscillation(
        traj.time, traj.mean_phi, since=1.0, until=6.0).degrees()


def test_one_particle_run_follows_the_fixpoint(sweeps):
    data = analysis.load_sweep(sweeps["scene"])
    run = analysis.load_run(data.run_path(data.results["run_id"].iloc[0]))
    osc = analysis.steady_oscillation(run, since=0.3)
    assert osc["mean_deg"] == pytest.approx(math.degrees(math.atan(0.47)), abs=0.5)
    # stuck on the wall at the start: dphi/dt = Omega (D/2)/R
    assert analysis.rate_on_first_rise(run, 0.1) == pytest.approx(0.05 / 0.045, rel=0.02)
