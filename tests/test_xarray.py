"""drumsweep.analysis.SweepData.to_xarray and the worked example docs/examples/explore_sweep.py."""
from __future__ import annotations

import runpy
import sys
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from drumsweep.analysis import MissingData, load_sweep

xr = pytest.importorskip("xarray")

EXAMPLE = Path(__file__).resolve().parent.parent / "docs" / "examples" / "explore_sweep.py"


def test_a_grid_is_an_array_over_its_swept_keys(sweeps, sweep_configs):
    data = load_sweep(sweeps["grid_2d"])
    ds = data.to_xarray()
    axes = sweep_configs["grid_2d"]["sweep"]
    assert list(ds.dims) == ["contact.wall_friction", "drum.omega"]
    assert ds["contact.wall_friction"].values.tolist() == axes["contact.wall_friction"]
    assert ds["drum.omega"].values.tolist() == axes["drum.omega"]
    assert ds["drum.omega"].attrs["units"] == "rad/s" and ds["mean_phi_deg"].attrs["units"] == "deg"
    assert {"run_id", "centrifugal", "state", "mean_phi_deg", "status"} <= set(ds.data_vars)
    assert ds.attrs["kind"] == "grid" and ds.attrs["name"] == sweep_configs["grid_2d"]["name"]
    # every cell is the row of results.csv at that point
    results = pd.read_csv(sweeps["grid_2d"] / "results.csv", dtype={"run_id": str})
    assert len(results) == ds["run_id"].size == 4
    for _, row in results.iterrows():
        cell = ds.sel({"contact.wall_friction": row["contact.wall_friction"], "drum.omega": row["drum.omega"]})
        assert cell["run_id"].item() == row["run_id"]
        assert cell["mean_phi_deg"].item() == pytest.approx(row["mean_phi_deg"], nan_ok=True)
        assert bool(cell["centrifugal"].item()) == bool(row["centrifugal"])


def test_a_missing_point_is_nan(sweeps, tmp_path):
    import shutil

    folder = tmp_path / "partial"
    shutil.copytree(sweeps["grid_2d"], folder)
    results = pd.read_csv(folder / "results.csv", dtype={"run_id": str})
    results.iloc[1:].to_csv(folder / "results.csv", index=False)  # as if the first run were not done yet
    ds = load_sweep(folder).to_xarray()
    first = results.iloc[0]
    cell = ds.sel({"contact.wall_friction": first["contact.wall_friction"], "drum.omega": first["drum.omega"]})
    assert pd.isna(cell["run_id"].item()) and np.isnan(cell["mean_phi_deg"].item())
    assert int(ds["run_id"].notnull().sum()) == 3


def test_only_grids(sweeps):
    with pytest.raises(MissingData, match="to_xarray needs a grid sweep, this is a critical_omega sweep"):
        load_sweep(sweeps["critical_omega"]).to_xarray()


def test_the_worked_example_runs_on_a_tiny_sweep(sweeps, monkeypatch, capsys):
    monkeypatch.setattr(sys, "argv", [str(EXAMPLE), str(sweeps["grid_2d"])])
    runpy.run_path(str(EXAMPLE), run_name="__main__")
    out = capsys.readouterr().out
    assert "<xarray.Dataset>" in out
    assert "swept: {'contact.wall_friction': [0.5, 0.9], 'drum.omega': [10.0, 20.0]}" in out
    assert "fraction of centrifugal runs over drum.omega, per contact.wall_friction:" in out
    figure = sweeps["grid_2d"] / "explore_sweep.png"
    assert f"wrote {figure}" in out and figure.stat().st_size > 10_000
