"""drumsweep.cli: every command teaches through --help; a one-scene run writes the files of the output folder."""
import re

import h5py
import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

from drumsweep.cli import main
from drumsweep.config import parse_config
from drumsweep.scene import resolve


@pytest.mark.unit
@pytest.mark.parametrize("name", sorted(main.commands))
def test_every_command_has_help_with_an_example(name):
    result = CliRunner().invoke(main, [name, "--help"])
    assert result.exit_code == 0
    assert "Example" in result.output and f"drumsweep {name}" in result.output


def test_one_scene_run_writes_the_spec_files(tmp_path):
    data = {
        "name": "one",
        "scene": {"drum": {"omega": 20.0}, "contact": {"wall_friction": 0.9}, "time": {"end": 2.0}},
    }
    config = tmp_path / "one.yaml"
    config.write_text(yaml.safe_dump(data))
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["run", str(config), "-o", str(out), "--no-progress"])
    assert result.exit_code == 0, result.output
    assert re.fullmatch(rf"drumsweep: 1 runs in {re.escape(str(out))} \(1 computed, 0 resumed, 0 failed\) "
                        r"in \d+\.\d\d s\n", result.output), result.output
    # sweep.yaml: the config with every default filled in, and the scene as resolved (dt included)
    stored = yaml.safe_load((out / "sweep.yaml").read_text())
    parsed = parse_config(data)
    resolved = resolve(parsed.scene)
    assert stored["kind"] == "scene"
    assert stored["config"] == parsed.model_dump()
    assert stored["config"]["scene"]["time"]["dt"] is None  # not set: derived from steps_per_contact
    assert stored["resolved_scene"] == resolved.to_dict()
    time = stored["resolved_scene"]["time"]
    contact_time = stored["resolved_scene"]["contact"]["contact_time_wall"]
    assert 0.0 < time["dt"] <= contact_time / 50.0  # t_c / steps_per_contact, rounded down to whole samples
    assert time["dt"] * time["steps_per_sample"] == pytest.approx(0.001)
    assert time["dt"] <= min(stored["resolved_scene"]["limits"]["dt_stability_normal"],
                             stored["resolved_scene"]["limits"]["dt_stability_tangential"])
    rows = pd.read_csv(out / "results.csv", dtype={"run_id": str})
    assert len(rows) == 1 and bool(rows.loc[0, "centrifugal"]) and rows.loc[0, "regime"] == "III"
    assert rows.loc[0, "status"] == "ok"
    assert (out / "summary.csv").is_file()
    run_file = out / "runs" / f"{rows.loc[0, 'run_id']}.h5"
    assert sorted(p.name for p in (out / "runs").iterdir()) == [run_file.name]
    with h5py.File(run_file) as f:
        assert list(f["h5md"].attrs["version"]) == [1, 1]
        assert f["particles/all/position/value"].shape[1:] == (1, 3)
        assert "phi" in f["observables"] and "scene_yaml" in f["parameters"].attrs
    # the same command again resumes: nothing recomputed, the run file and the table untouched
    written = run_file.stat().st_mtime_ns
    table = (out / "results.csv").read_text()
    again = CliRunner().invoke(main, ["run", str(config), "-o", str(out), "--no-progress"])
    assert again.exit_code == 0, again.output
    assert "(0 computed, 1 resumed, 0 failed)" in again.output, again.output
    assert run_file.stat().st_mtime_ns == written
    assert (out / "results.csv").read_text() == table


def test_summary_plot_and_load_run_read_a_folder_without_run_files(tmp_path):
    from drumsweep import analysis

    config = tmp_path / "grid.yaml"
    config.write_text(yaml.safe_dump({
        "name": "no-trajectories", "scene": {"time": {"end": 2.0}}, "output": {"trajectory": False},
        "sweep": {"kind": "grid", "contact.wall_friction": [0.5, 0.9], "drum.omega": [10.0, 20.0]},
    }))
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["run", str(config), "-o", str(out), "-j", "1", "--no-progress"])
    assert result.exit_code == 0, result.output
    assert (out / "runs.jsonl").is_file() and not (out / "runs").exists()
    summary = CliRunner().invoke(main, ["summary", str(out)])
    assert summary.exit_code == 0 and "0.9" in summary.output
    plotted = CliRunner().invoke(main, ["plot", str(out)])
    assert plotted.exit_code == 0, plotted.output
    assert list((out / "figures").glob("*.png"))
    data = analysis.load_sweep(out)
    run = analysis.load_run(data.run_path(str(data.results["run_id"].iloc[0])))
    assert run.trajectory is None and run.scene.omega in (10.0, 20.0)
    assert run.outcome["state"] == data.results["state"].iloc[0]
    assert not analysis.has_trajectory(data.run_path(run.run_id))


def test_run_with_plot_draws_the_figures_plot_draws(tmp_path):
    config = tmp_path / "one.yaml"
    config.write_text(yaml.safe_dump({"name": "one", "scene": {"drum": {"omega": 20.0}, "time": {"end": 1.0}}}))
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["run", str(config), "-o", str(out), "--no-progress", "--plot"])
    assert result.exit_code == 0, result.output
    drawn = sorted(path.name for path in (out / "figures").iterdir())
    assert result.output.splitlines()[-1] == f"drumsweep: wrote {len(drawn)} figures to {out / 'figures'}"
    assert any(name.endswith("_angle.png") for name in drawn)
    for path in (out / "figures").iterdir():
        path.unlink()
    plotted = CliRunner().invoke(main, ["plot", str(out)])
    assert plotted.exit_code == 0, plotted.output
    assert sorted(path.name for path in (out / "figures").iterdir()) == drawn
