"""drumsweep.cli: every command teaches through --help; a one-scene run writes the SPEC files."""
import h5py
import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

from drumsweep.cli import main


@pytest.mark.parametrize("name", sorted(main.commands))
def test_every_command_has_help_with_an_example(name):
    result = CliRunner().invoke(main, [name, "--help"])
    assert result.exit_code == 0
    assert "Example" in result.output and f"drumsweep {name}" in result.output


def test_one_scene_run_writes_the_spec_files(tmp_path):
    config = tmp_path / "one.yaml"
    config.write_text(yaml.safe_dump({
        "name": "one",
        "scene": {"drum": {"omega": 20.0}, "contact": {"wall_friction": 0.9}, "time": {"end": 2.0}},
    }))
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["run", str(config), "-o", str(out), "--no-progress"])
    assert result.exit_code == 0, result.output
    resolved = yaml.safe_load((out / "sweep.yaml").read_text())
    assert resolved  # every default filled in, dt included somewhere below
    assert "dt" in yaml.safe_dump(resolved)
    rows = pd.read_csv(out / "results.csv", dtype={"run_id": str})
    assert len(rows) == 1 and bool(rows.loc[0, "centrifugal"]) and rows.loc[0, "regime"] == "III"
    run_file = out / "runs" / f"{rows.loc[0, 'run_id']}.h5"
    with h5py.File(run_file) as f:
        assert list(f["h5md"].attrs["version"]) == [1, 1]
        assert f["particles/all/position/value"].shape[1:] == (1, 3)
        assert "phi" in f["observables"] and "scene_yaml" in f["parameters"].attrs
    again = CliRunner().invoke(main, ["run", str(config), "-o", str(out), "--no-progress"])
    assert again.exit_code == 0 and "1 resumed" in again.output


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
    assert run.trajectory is None and run.scene["drum"]["omega"] in (10.0, 20.0)
    assert run.outcome["state"] == data.results["state"].iloc[0]
    assert not analysis.has_trajectory(data.run_path(run.run_id))
