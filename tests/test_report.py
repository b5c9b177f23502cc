"""drumsweep.report: one self-contained page per sweep folder, checked in a real browser.

The page is rendered by headless Chromium (Debian's ``chromium``; .ci/run installs it) and the
screenshot must show something: a spread of grey levels and many distinct colours, which a
blank or broken page (white, or an error page) does not have.
"""
from __future__ import annotations

import base64
import io
import os
import re
import shutil

import numpy as np
import pytest
import yaml
from click.testing import CliRunner
from PIL import Image

from drumsweep import report
from drumsweep.cli import main
from drumsweep.config import parse_config
from drumsweep.sweep import execute


def _chromium() -> str:
    path = shutil.which("chromium")
    if path is None:
        if os.environ.get("CI"):
            pytest.fail("chromium is missing: .ci/run installs it (apt-get install -y chromium)")
        pytest.skip("chromium is not installed here (apt-get install -y chromium)")
    return path


@pytest.fixture(scope="module")
def failing_sweep(tmp_path_factory):
    """Two runs, one failing at t = 0 (a start 1e5 rad/s fast trips the stability guard)."""
    folder = tmp_path_factory.mktemp("failing") / "out"
    execute(parse_config({"name": "one-fails", "scene": {"time": {"end": 0.05}},
                          "sweep": {"kind": "grid", "initial.orbital_rate": [0.0, 1.0e5]},
                          "output": {"trajectory": False}}), folder, jobs=1, progress=False)
    return folder


def _images(page: str) -> list[Image.Image]:
    return [Image.open(io.BytesIO(base64.b64decode(data)))
            for data in re.findall(r'src="data:image/png;base64,([A-Za-z0-9+/=]+)"', page)]


def test_the_page_is_self_contained_and_has_every_section(sweeps):
    result = CliRunner().invoke(main, ["report", str(sweeps["critical_omega"])])
    assert result.exit_code == 0, result.output
    path = sweeps["critical_omega"] / "report.html"
    assert result.output == f"drumsweep: wrote {path} ({path.stat().st_size / 1e3:.0f} kB)\n"
    page = path.read_text()
    assert report.page_references(page) == []  # nothing outside the page: no file, no network
    assert "<script" not in page and "http://" not in page and "https://" not in page
    for heading in ("Summary", "Figures", "Failures", "Run time", "Provenance"):
        assert f"<h2>{heading}</h2>" in page
    images = _images(page)
    # the regime map, the per-run figures of two runs (angle, phase space, snapshots) and the histogram
    assert len(images) >= 5 and all(image.format == "PNG" for image in images)
    assert "regime map" in page and "wall time per run" in page
    # the summary table holds summary.csv's values as drumsweep summary prints them
    summary = (sweeps["critical_omega"] / "summary.csv").read_text().splitlines()
    assert len(summary) - 1 == page.split("<h2>Figures</h2>")[0].count("<tr><td")
    config = yaml.safe_load((sweeps["critical_omega"] / "sweep.yaml").read_text())["config"]
    assert f"name: {config['name']}" in page  # the resolved config, as YAML
    assert "All 0" not in page and "No failed runs" in page


def test_failures_are_listed_with_their_reasons(failing_sweep):
    path = report.write_report(failing_sweep)
    page = path.read_text()
    failures = page.split("<h2>Failures</h2>")[1].split("<h2>")[0]
    assert "1 of 2 runs failed" in failures
    assert "faster than the physical bound" in failures
    runtime = page.split("<h2>Run time</h2>")[1]
    assert re.search(r"runs by status</td><td[^>]*>(ok: 1, failed: 1|failed: 1, ok: 1)<", runtime), runtime[:400]
    # a one-point map cannot be drawn: the page says so instead of failing
    assert "The figures cannot be drawn" in page


@pytest.mark.slow
def test_the_page_shows_in_a_browser(sweeps, tmp_path):
    chromium = _chromium()
    path = report.write_report(sweeps["grid_2d"])
    shot = report.screenshot(path, tmp_path / "shot.png", chromium=chromium)
    image = np.asarray(Image.open(shot).convert("RGB"), dtype=float)
    assert image.shape == (2000, 1200, 3)
    grey = image.mean(axis=2)
    assert grey.std() > 10.0  # a blank page has none
    colours = len(np.unique(image.reshape(-1, 3), axis=0))
    assert colours > 50, colours  # text, table shading, the figure's colour map
    assert (grey < 100).mean() > 0.002  # dark text is there
