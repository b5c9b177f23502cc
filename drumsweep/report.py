"""One self-contained HTML page about a sweep folder: ``drumsweep report OUTDIR``.

Downstream of ``drumsweep.analysis`` (the tables) and ``drumsweep.plot`` (the figures); the
page is written into the folder as ``report.html`` through ``drumsweep.store`` (atomically).

Contract: the page needs nothing but itself.  Figures are the ones ``drumsweep plot`` draws
(``plot.make_figures``, drawn into a temporary folder; when they cannot be drawn the page
says why instead) plus a histogram of the per-run wall
times, embedded as base64 PNG ``data:`` URIs; the style sheet is inline; there is no script
and no reference to any other file or to the network.  Sections, in order:

1. the summary table (``analysis.summary_frame``: summary.csv, or one scene's outcome);
2. the figures;
3. failures: every run whose status is not ok, with its swept parameters and failure_reason;
4. run-time statistics: runs by status and state, the runs' summed wall time and its
   distribution (min, median, 90th percentile, max, and the histogram), simulated time and
   steps, and the stop reasons;
5. provenance: the sweep's name, kind, drumsweep and model versions (from sweep.yaml), the
   git commit and machine that wrote the report, when, and the resolved config as YAML.

All text from the folder is HTML-escaped.
"""
from __future__ import annotations

import base64
import datetime
import html
import os
import platform
import re
import tempfile
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd
import yaml

from .analysis import COLUMN_UNITS, SweepData, load_sweep, summary_frame, summary_title
from .result import format_number

#: The file written into the output folder.
REPORT_NAME = "report.html"
#: Most failed runs listed one by one (the rest are counted).
MAX_FAILURES_LISTED = 200
#: Per-run figures of this many representative runs (``plot.make_figures(run_limit=...)``).
RUN_FIGURES = 2

STYLE = """
body { font-family: "DejaVu Sans", Helvetica, Arial, sans-serif; margin: 2em auto; max-width: 1100px;
       color: #1a1a1a; background: #ffffff; line-height: 1.4; }
h1 { font-size: 1.6em; border-bottom: 3px solid #1f4e9c; padding-bottom: 0.2em; }
h2 { font-size: 1.25em; color: #1f4e9c; margin-top: 1.6em; }
table { border-collapse: collapse; margin: 0.6em 0; font-size: 0.85em; }
th, td { border: 1px solid #c8ccd4; padding: 0.25em 0.6em; text-align: right; }
th { background: #e8eef8; }
td.text { text-align: left; }
tr:nth-child(even) td { background: #f6f7f9; }
figure { display: inline-block; margin: 0.5em 1em 0.5em 0; vertical-align: top; }
figure img { max-width: 520px; border: 1px solid #dde; }
figcaption { font-size: 0.8em; color: #555; }
.wide { overflow-x: auto; }
pre { background: #f3f4f6; padding: 0.8em; font-size: 0.78em; overflow-x: auto; }
.ok { color: #2e8b57; } .bad { color: #c0392b; font-weight: bold; }
"""


def write_report(outdir: str | Path) -> Path:
    """Write ``OUTDIR/report.html`` for a sweep folder and return its path.

    Raises ``store.StoreError`` for a folder that is not an output folder (bad input),
    ``plot.PlotError`` when a figure cannot be drawn, ``store.WriteFailed`` when the page
    cannot be written.
    """
    from .store import atomic_write_text

    data = load_sweep(outdir)
    page = render(data)
    path = data.root / REPORT_NAME
    atomic_write_text(path, page)
    return path


def render(data: SweepData) -> str:
    """The page as text (see the module docstring)."""
    title = f"drumsweep report: {data.name}"
    parts = [
        "<!DOCTYPE html>", '<html lang="en">', "<head>", '<meta charset="utf-8">',
        f"<title>{_e(title)}</title>", f"<style>{STYLE}</style>", "</head>", "<body>",
        f"<h1>{_e(title)}</h1>",
        f"<p>{_e(summary_title(data))}</p>",
        "<h2>Summary</h2>", _summary_section(data),
        "<h2>Figures</h2>", _figures_section(data),
        "<h2>Failures</h2>", _failures_section(data),
        "<h2>Run time</h2>", _runtime_section(data),
        "<h2>Provenance</h2>", _provenance_section(data),
        "</body>", "</html>", "",
    ]
    return "\n".join(parts)


# --------------------------------------------------------------------------- sections
def _summary_section(data: SweepData) -> str:
    frame = summary_frame(data)
    if frame.empty:
        return "<p>No rows yet.</p>"
    note = ("<p>summary.csv, one row per curve point.</p>" if data.summary is not None
            else "<p>The runs and their main outcomes (no summary.csv).</p>")
    return note + f'<div class="wide">{table(frame)}</div>'


def _figures_section(data: SweepData) -> str:
    from .plot import PlotError, make_figures

    with tempfile.TemporaryDirectory(prefix="drumsweep-report-") as tmp:
        try:
            paths = make_figures(data, Path(tmp), "png", run_limit=RUN_FIGURES)
        except PlotError as err:  # the page is most needed when a sweep went wrong: say why, go on
            return f'<p class="bad">The figures cannot be drawn: {_e(err)}</p>'
        figures = [(p.stem.replace("_", " "), p.read_bytes()) for p in paths]
    if not figures:
        return "<p>No figure fits this folder.</p>"
    return "\n".join(figure(png, caption) for caption, png in figures)


def _failures_section(data: SweepData) -> str:
    results = data.results
    if "status" not in results:
        return "<p>results.csv has no status column.</p>"
    failed = results[results["status"] != "ok"]
    if failed.empty:
        return f'<p class="ok">No failed runs: all {len(results)} runs have status ok.</p>'
    reasons = failed["failure_reason"].astype(str) if "failure_reason" in failed else pd.Series(dtype=str)
    counts = reasons.replace("", "(no reason given)").value_counts()
    shown = failed[[c for c in ["run_id", *data.parameter_columns, "status", "failure_reason"] if c in failed]]
    more = len(shown) - MAX_FAILURES_LISTED
    return (f'<p class="bad">{len(failed)} of {len(results)} runs failed.</p>'
            + table(counts.rename_axis("failure_reason").reset_index(name="runs"))
            + table(shown.head(MAX_FAILURES_LISTED))
            + (f"<p>... and {more} more (results.csv lists them all).</p>" if more > 0 else ""))


def _runtime_section(data: SweepData) -> str:
    results = data.results
    rows: list[tuple[str, str]] = [("runs", str(len(results)))]
    for column in ("status", "state"):
        if column in results:
            counts = results[column].astype(str).value_counts()
            rows.append((f"runs by {column}", ", ".join(f"{k}: {v}" for k, v in counts.items())))
    wall = _numbers(results, "wall_time_s")
    if wall.size:
        rows += [
            ("wall time, all runs [s]", format_number(wall.sum(), 4)),
            ("wall time per run [s]: min / median / 90 % / max",
             " / ".join(format_number(v, 4)
                        for v in (wall.min(), np.median(wall), np.percentile(wall, 90), wall.max()))),
        ]
    for column, what in (("simulated_time_s", "simulated time, all runs [s]"), ("steps", "steps, all runs"),
                         ("skipped_time_s", "simulated time skipped by early stops [s]")):
        values = _numbers(results, column)
        if values.size:
            rows.append((what, format_number(values.sum(), 4)))
    text = table(pd.DataFrame(rows, columns=["quantity", "value"]))
    if "stop_reason" in results:
        reasons = results["stop_reason"].astype(str).replace("", "(none)").value_counts()
        text += "<p>Why the runs stopped:</p>" + table(reasons.rename_axis("stop_reason").reset_index(name="runs"))
    if wall.size >= 2:
        text += figure(_wall_time_histogram(wall), "wall time per run")
    return text


def _provenance_section(data: SweepData) -> str:
    from .store import git_commit, package_version

    record = data.record
    rows = [
        ("sweep", data.name), ("kind", data.kind),
        ("drumsweep version (sweep.yaml)", str(record.get("drumsweep_version", "unknown"))),
        ("model version (sweep.yaml)", str(record.get("model_version", "unknown"))),
        ("report written by drumsweep", package_version()),
        ("git commit of that drumsweep", git_commit() or "not a git checkout"),
        ("machine", f"{platform.node()}: {platform.platform()}, {os.cpu_count()} cores, "
                    f"Python {platform.python_version()}"),
        ("report written", datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M:%S UTC")),
    ]
    config = yaml.safe_dump(data.config, sort_keys=False, allow_unicode=True)
    return (table(pd.DataFrame(rows, columns=["", "value"]))
            + "<p>The resolved config (sweep.yaml, every default filled in):</p>"
            + f"<pre>{_e(config)}</pre>")


# --------------------------------------------------------------------------- pieces
def table(frame: pd.DataFrame) -> str:
    """An HTML table of ``frame``: numbers right-aligned as ``drumsweep summary`` prints them
    (shortest text that reads back), text left-aligned, units in the headers, all escaped."""
    numeric = [pd.api.types.is_numeric_dtype(frame[c]) and not pd.api.types.is_bool_dtype(frame[c])
               for c in frame.columns]
    head = "".join(f"<th>{_e(_header(str(c)))}</th>" for c in frame.columns)
    body = []
    for row in frame.itertuples(index=False, name=None):
        tds = "".join(f"<td>{_e(format_number(v))}</td>" if n else f'<td class="text">{_e(format_number(v))}</td>'
                      for v, n in zip(row, numeric, strict=True))
        body.append(f"<tr>{tds}</tr>")
    return f"<table><thead><tr>{head}</tr></thead><tbody>{''.join(body)}</tbody></table>"


def _header(column: str) -> str:
    unit = COLUMN_UNITS.get(column)
    return f"{column} [{unit}]" if unit else column


def figure(png: bytes, caption: str) -> str:
    """An ``<img>`` holding ``png`` as a base64 ``data:`` URI, with its caption."""
    encoded = base64.b64encode(png).decode("ascii")
    return (f'<figure><img alt="{_e(caption)}" src="data:image/png;base64,{encoded}">'
            f"<figcaption>{_e(caption)}</figcaption></figure>")


def _wall_time_histogram(wall: np.ndarray) -> bytes:
    import io

    from .plot import new_figure, paper_style

    with paper_style():
        fig, ax = new_figure((3.4, 2.2))
        ax.hist(wall, bins=min(30, max(5, wall.size // 3)), color="#1f4e9c", edgecolor="white")
        ax.set_xlabel("wall time per run (s)")
        ax.set_ylabel("runs")
        image = io.BytesIO()
        fig.savefig(image, format="png")
    return image.getvalue()


def _numbers(results: pd.DataFrame, column: str) -> np.ndarray:
    if column not in results:
        return np.empty(0)
    values = pd.to_numeric(results[column], errors="coerce").to_numpy(dtype=float)
    return values[np.isfinite(values)]


def _e(text: Any) -> str:
    return html.escape(str(text), quote=True)


#: Flags of a headless Chromium that loads one local page, talks to no server and leaves
#: nothing behind (``--user-data-dir`` is added per call).
CHROMIUM_FLAGS = ("--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                  "--disable-background-networking", "--disable-component-update", "--disable-sync")


def screenshot(page: str | Path, png: str | Path, size: tuple[int, int] = (1200, 2000),
               chromium: str = "chromium", timeout_s: float = 120.0) -> Path:
    """Render ``page`` in headless Chromium and save what it shows as ``png``: how a reader's
    browser displays the report.  ``RuntimeError`` if the browser writes no picture."""
    import subprocess

    png = Path(png).resolve()
    png.unlink(missing_ok=True)
    with tempfile.TemporaryDirectory(prefix="drumsweep-chromium-") as profile:
        done = subprocess.run(
            [chromium, *CHROMIUM_FLAGS, f"--user-data-dir={profile}", f"--screenshot={png}",
             f"--window-size={size[0]},{size[1]}", Path(page).resolve().as_uri()],
            capture_output=True, text=True, timeout=timeout_s,
        )
    if not png.is_file():
        raise RuntimeError(f"{chromium} wrote no screenshot (exit {done.returncode}): {done.stderr[-500:]}")
    return png


def page_references(page: str) -> list[str]:
    """Every ``src=`` / ``href=`` / ``url(`` target of a page that is not a ``data:`` URI (a
    self-contained page has none)."""
    found = re.findall(r"""(?:src|href)\s*=\s*["']([^"']*)["']|url\(\s*["']?([^)"']*)""", page)
    return [target for target in (a or b for a, b in found) if not target.startswith("data:")]
