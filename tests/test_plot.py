"""Tests of drumsweep.plot, drumsweep.animate and the `plot` / `animate` commands.

Every figure must be a real image: a PNG of more than a few KB that PIL opens and that is
not blank (many distinct colours, ink on the page).  The sweeps are the tiny real ones of
the ``sweeps`` fixture in tests/conftest.py.
"""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pandas as pd
import pytest
from click.testing import CliRunner
from PIL import Image

from drumsweep import analysis, plot
from drumsweep.animate import animate_run, frame_indices
from drumsweep.cli import main

MIN_BYTES = 5_000


def assert_real_image(path: Path) -> None:
    assert path.is_file(), path
    assert path.stat().st_size > MIN_BYTES, f"{path} is only {path.stat().st_size} bytes"
    with Image.open(path) as image:
        image.load()
        rgb = np.asarray(image.convert("RGB"), dtype=float)
    assert min(rgb.shape[:2]) > 150, f"{path}: {rgb.shape[:2]} pixels"
    assert rgb.std() > 10, f"{path} looks blank"
    ink = (rgb.mean(axis=2) < 200).mean()
    assert 0.005 < ink < 0.9, f"{path}: {ink:.3f} of the pixels are dark"
    colours = len(np.unique(rgb.reshape(-1, 3)[::7], axis=0))
    assert colours > 20, f"{path}: only {colours} colours"


def run_cli(*args: str) -> str:
    result = CliRunner().invoke(main, list(args))
    assert result.exit_code == 0, result.output
    return result.output


def written(output: str) -> list[Path]:
    return [Path(line.strip()) for line in output.splitlines() if line.startswith("  ")]


# --------------------------------------------------------------------------- drumsweep plot
@pytest.mark.slow
def test_plot_critical_omega(sweeps):
    out = run_cli("plot", str(sweeps["critical_omega"]))
    files = written(out)
    assert files[0].name == "regime_map.png"
    assert files[0].parent == sweeps["critical_omega"] / "figures"
    assert any(f.name.endswith("_phase_space.png") for f in files)
    assert any(f.name.endswith("_snapshots.png") for f in files)
    for f in files:
        assert_real_image(f)


@pytest.mark.slow
def test_plot_critical_n(sweeps, tmp_path):
    files = written(run_cli("plot", str(sweeps["critical_n"]), "-o", str(tmp_path / "figs")))
    names = {f.name for f in files}
    assert {"critical_n.png", "critical_n_fractions.png"} <= names
    assert all(f.parent == tmp_path / "figs" for f in files)
    for f in files:
        assert_real_image(f)


@pytest.mark.slow
def test_plot_grids(sweeps, tmp_path):
    files = written(run_cli("plot", str(sweeps["grid_2d"]), "-o", str(tmp_path / "g2")))
    assert [f.name for f in files] == ["grid_centrifugal.png"]  # outcomes only: no per-run figures
    files += written(run_cli("plot", str(sweeps["grid_2d"]), "-o", str(tmp_path / "g2"), "--column", "regime"))
    files += written(run_cli("plot", str(sweeps["grid_1d"]), "-o", str(tmp_path / "g1"), "--runs", "1"))
    names = {f.name for f in files}
    assert {"grid_regime.png", "grid_mean_phi_deg.png", "overlay_phase_space.png", "overlay_angle.png"} <= names
    files += written(run_cli("plot", str(sweeps["grid_many"]), "-o", str(tmp_path / "g3"), "--runs", "0"))
    assert "overlay_snapshots.png" in {f.name for f in files}
    for f in files:
        assert_real_image(f)


@pytest.mark.slow
def test_plot_one_run_file_with_times_and_formats(sweeps, tmp_path):
    data = analysis.load_sweep(sweeps["scene"])
    run_file = data.run_path(str(data.results["run_id"].iloc[0]))
    files = written(run_cli("plot", str(run_file), "--times", "0,0.5,1.5"))
    assert {f.parent for f in files} == {sweeps["scene"] / "figures"}
    assert len(files) == 3
    for f in files:
        assert_real_image(f)
    for fmt in ("pdf", "svg"):
        files = written(run_cli("plot", str(run_file), "-o", str(tmp_path), "--format", fmt))
        assert files and all(f.suffix == f".{fmt}" and f.stat().st_size > MIN_BYTES for f in files)


def test_plot_bad_input_is_exit_2(sweeps, tmp_path):
    result = CliRunner().invoke(main, ["plot", str(sweeps["grid_2d"]), "--column", "no_such_column"])
    assert result.exit_code == 2
    assert "--column no_such_column" in result.output
    result = CliRunner().invoke(main, ["plot", str(tmp_path / "missing")])
    assert result.exit_code == 2 and "no such output folder" in result.output
    result = CliRunner().invoke(main, ["plot", str(sweeps["scene"]), "--times", "soon"])
    assert result.exit_code == 2
    data = analysis.load_sweep(sweeps["grid_2d"])
    no_trajectory = data.run_path(str(data.results["run_id"].iloc[0]))
    result = CliRunner().invoke(main, ["plot", str(no_trajectory)])
    assert result.exit_code == 2 and "no trajectory stored" in result.output
    assert "Traceback" not in result.output


# --------------------------------------------------------------------------- library functions
def test_plot_functions_return_axes_on_a_new_figure():
    summary = pd.DataFrame({
        "wall_friction": [0.6, 0.65, 0.7, 0.8, 0.9], "omega_c": [math.nan, 40.0, 18.0, 16.0, 15.5],
        "omega_low": [80.0, 39.5, 17.75, 15.75, 15.25], "omega_high": [math.nan, 40.0, 18.0, 16.0, 15.5],
        "regime": ["I", "II", "II", "III", "III"], "non_monotone": [math.nan, "45;50", math.nan, math.nan, math.nan],
    })
    ax = plot.plot_regime_map(summary, omega_max=80.0)
    assert ax.get_xlabel().startswith("wall friction")
    assert ax.get_ylabel() == "$\\Omega_c$ (rad/s)"
    labels = ax.get_legend_handles_labels()[1]
    assert any("non-monotone" in text for text in labels)
    assert any("sqrt{g/R}" in text for text in labels)
    counts = pd.DataFrame({"friction": [0.25, 0.25], "wall_friction": [0.4, 0.6], "n_c": [14.0, math.nan],
                           "fractions": ["12:0;14:0.6;16:1", "28:0"]})
    ax = plot.plot_critical_n(counts, count_max=28)
    assert ax.get_ylabel() == "critical number $N_c$"
    assert ax.figure.get_size_inches()[0] == pytest.approx(plot.COLUMN_WIDTH_IN)


def _bars(ax) -> list[tuple[float, float, float]]:
    """(x, y from, y to) of every vertical error bar drawn by ``errorbar`` on ``ax``, sorted."""
    segments = [seg for c in ax.containers for coll in c.lines[2] for seg in coll.get_segments()]
    return sorted((float(s[0][0]), float(min(s[0][1], s[1][1])), float(max(s[0][1], s[1][1]))) for s in segments)


def test_critical_n_error_bars_span_n_c_low_to_n_c_high():
    counts = pd.DataFrame({
        "friction": [0.25, 0.25, 0.25], "wall_friction": [0.4, 0.5, 0.6], "n_c": [14, 12, pd.NA],
        "n_c_low": [11, 12, 20], "n_c_high": [17, pd.NA, pd.NA],
        "fractions": ["11:0.4;14:0.6;17:1", "12:0.6;28:0.6", "20:nan;28:0.2"],
    })
    ax = plot.plot_critical_n(counts, count_max=28)
    assert _bars(ax) == [(0.4, 11.0, 17.0), (0.5, 12.0, 28.0)]  # open top: up to count.max ...
    carets = [line for line in ax.lines if line.get_marker() == "^" and line.get_markersize() < 3]
    assert [tuple(xy) for line in carets for xy in line.get_xydata()] == [(0.5, 28.0), (0.6, 28.0)]  # ... caret
    in_errorbars = {id(coll) for c in ax.containers for coll in c.lines[2]}
    bare = [seg for coll in ax.collections if id(coll) not in in_errorbars
            for seg in getattr(coll, "get_segments", lambda: [])()]
    assert [(s[0][0], s[0][1], s[1][1]) for s in bare] == [(0.6, 20.0, 28.0)]  # no N_c, but n_c_low
    # a summary written before the interval columns: the seed spread, as before
    old = counts.drop(columns=["n_c_low", "n_c_high"])
    assert _bars(plot.plot_critical_n(old, count_max=28))[0] == (0.4, 11.0, 17.0)


def test_count_fractions_ring_cells_whose_interval_holds_the_threshold():
    counts = pd.DataFrame({
        "friction": [0.0, 0.0], "wall_friction": [0.4, 0.6], "n_c": [14, 10], "n_c_low": [12, 10], "n_c_high": [16, 10],
        "fractions": ["12:0.4;14:0.6;16:1;28:1", "9:0;10:1;28:1"],
        "fraction_bounds": ["12:0.2-0.7;14:0.3-0.8;16:0.57-1;28:0.57-1", "9:0-0.43;10:0.57-1;28:0.57-1"],
    })
    ax = plot.plot_count_fractions(counts, 0.0, success_fraction=0.5)
    ring = next(line for line in ax.lines if line.get_label() == "interval holds 0.5")
    assert sorted(map(tuple, ring.get_xydata())) == [(0.4, 12.0), (0.4, 14.0)]
    assert _bars(ax) == [(0.4, 12.0, 16.0), (0.6, 10.0, 10.0)]


def test_regime_map_error_bars_are_the_omega_brackets():
    summary = pd.DataFrame({
        "wall_friction": [0.6, 0.7, 0.9, 1.0], "omega_c": [math.nan, 18.0, 15.5, 5.0],
        "omega_low": [80.0, 17.5, 15.25, math.nan], "omega_high": [math.nan, 18.0, 15.5, 5.0],
        "regime": ["I", "II", "III", "III"], "non_monotone": ["", "", "", ""],
    })
    ax = plot.plot_regime_map(summary, omega_max=80.0)
    assert _bars(ax) == [(0.7, 17.5, 18.0), (0.9, 15.25, 15.5), (1.0, 5.0, 5.0)]


def test_axis_labels_use_rad_per_second():
    for key in ("drum.omega", "omega", "oscillation_omega_rad_s"):
        assert "rad/s" in plot.label(key)
        assert "Hz" not in plot.label(key)


def test_unknown_column_and_format_are_plot_input_errors(sweeps, tmp_path):
    data = analysis.load_sweep(sweeps["grid_2d"])
    with pytest.raises(plot.PlotInputError):
        plot.plot_grid(data.results, "nope")
    with pytest.raises(plot.PlotInputError):
        plot.make_figures(data, tmp_path, fmt="bmp")


# --------------------------------------------------------------------------- animation
def test_frame_indices_cap_and_stride():
    indices, raised = frame_indices(1001, None, max_frames=100)
    assert len(indices) <= 101 and indices[0] == 0 and indices[-1] == 1000 and not raised
    indices, raised = frame_indices(1001, 2, max_frames=100)
    assert raised and len(indices) <= 101
    indices, raised = frame_indices(50, 5, max_frames=100)
    assert indices[:3] == [0, 5, 10] and indices[-1] == 49 and not raised


def test_animate_writes_a_gif_with_frames(sweeps, tmp_path):
    data = analysis.load_sweep(sweeps["grid_many"])
    run_file = data.run_path(str(data.results["run_id"].iloc[-1]))
    gif = tmp_path / "run.gif"
    out = run_cli("animate", str(run_file), "-o", str(gif), "--max-frames", "12", "--stride", "1", "--dpi", "60")
    assert "stride raised" in out
    with Image.open(gif) as image:
        assert image.n_frames > 1
        assert image.n_frames <= 13
        first = np.asarray(image.convert("RGB"), dtype=float)
        image.seek(image.n_frames - 1)
        last = np.asarray(image.convert("RGB"), dtype=float)
    assert first.std() > 10
    assert np.abs(first - last).mean() > 0.1  # the drum turned and the particles moved
    info = animate_run(run_file, tmp_path / "b.gif", max_frames=5, dpi=40)
    assert info.frames <= 6 and info.end_s > info.start_s


def test_animate_needs_a_gif_name_and_a_trajectory(sweeps, tmp_path):
    data = analysis.load_sweep(sweeps["grid_many"])
    run_file = data.run_path(str(data.results["run_id"].iloc[0]))
    result = CliRunner().invoke(main, ["animate", str(run_file), "-o", str(tmp_path / "run.mp4")])
    assert result.exit_code == 2 and ".gif" in result.output
    data = analysis.load_sweep(sweeps["grid_2d"])
    result = CliRunner().invoke(main, ["animate", str(data.run_path(str(data.results["run_id"].iloc[0])))])
    assert result.exit_code == 2 and "no trajectory stored" in result.output


def test_new_commands_have_help_with_an_example():
    for command in ("plot", "summary", "animate"):
        result = CliRunner().invoke(main, [command, "--help"])
        assert result.exit_code == 0
        assert "Example" in result.output and f"drumsweep {command}" in result.output


def test_workers_fork_only_where_it_is_safe(monkeypatch):
    """No worker is forked from a process with other threads (one may hold a lock the child needs)."""
    import threading

    from drumsweep import forking

    monkeypatch.setattr(threading, "active_count", lambda: 1)
    assert forking.fork_is_safe() == forking.fork_available()
    monkeypatch.setattr(threading, "active_count", lambda: 2)
    assert not forking.fork_is_safe()


def test_drawing_a_regime_map_imports_neither_numba_nor_scipy_optimize(sweeps):
    """`drumsweep plot` of a critical_omega sweep (regime map, its analytic curves, the run
    figures) needs neither numba (0.4 s to import, more to load kernels) nor scipy.optimize
    (0.9 s): a fresh process that plots must not have imported them."""
    import subprocess
    import sys

    script = ("import sys; from drumsweep.cli import main\n"
              "try:\n    main(['plot', sys.argv[1]])\nexcept SystemExit as stop:\n    assert not stop.code, stop.code\n"
              "print(sorted(m for m in ('numba', 'scipy.optimize') if m in sys.modules))")
    done = subprocess.run([sys.executable, "-c", script, str(sweeps["critical_omega"])], capture_output=True,
                          text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.splitlines()[-1] == "[]", done.stdout
