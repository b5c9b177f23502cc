"""Figures: phase diagrams of a sweep and the per-run plots of one run file.

Every ``plot_*`` function draws on an ``ax`` it is given (or on a new figure of paper size,
about 3.4 in wide with 8 pt text, when ``ax`` is None) and returns the Axes, so notebooks
can compose figures.  matplotlib is imported inside the functions and figures are made
with ``matplotlib.figure.Figure`` (the Agg canvas), never with pyplot: nothing needs a
display and no global backend is changed.

:func:`make_figures` picks the figures that fit a sweep (``sweep.kind`` in sweep.yaml) and
writes them; :func:`make_run_figures` writes the per-run set of one run file.  Drum speeds
are labelled in rad/s (the paper's "Hz" means rad/s).
"""
from __future__ import annotations

import contextlib
import math
from collections.abc import Iterator, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import pandas as pd

from . import analytic
from .analysis import (
    RunData,
    SweepData,
    drum_omega_series,
    fraction_spread,
    has_trajectory,
    load_run,
    nearest_sample,
    orbital_rate,
    parameter_columns,
    parse_fraction_bounds,
    parse_fractions,
    parse_values,
    regime_spans,
    representative_runs,
    revolution_rate,
    runs_with_trajectories,
)
from .config import dotted_get
from .result import format_number

#: Width of one paper column [in] and the default figure size.
COLUMN_WIDTH_IN = 3.4
FIGSIZE = (COLUMN_WIDTH_IN, 2.55)
#: Resolution of raster output [dots per inch].
DPI = 200
FORMATS = ("png", "pdf", "svg")

#: rcParams of every figure made here: 8 pt text, thin lines, no top/right spines.
PAPER_STYLE: dict[str, Any] = {
    "font.size": 8, "axes.labelsize": 8, "axes.titlesize": 8, "xtick.labelsize": 7,
    "ytick.labelsize": 7, "legend.fontsize": 6.5, "legend.frameon": False,
    "lines.linewidth": 1.0, "lines.markersize": 3.5, "axes.linewidth": 0.6,
    "xtick.major.width": 0.6, "ytick.major.width": 0.6, "xtick.direction": "in",
    "ytick.direction": "in", "axes.spines.top": True, "axes.spines.right": True,
    "savefig.dpi": DPI, "savefig.bbox": None,
    "mathtext.fontset": "dejavusans", "image.cmap": "viridis",
}

#: Axis labels (with units) of results.csv columns.
LABELS: dict[str, str] = {
    "wall_friction": "wall friction $\\mu_w$", "contact.wall_friction": "wall friction $\\mu_w$",
    "friction": "particle friction $\\mu$", "contact.friction": "particle friction $\\mu$",
    "omega": "drum speed $\\Omega$ (rad/s)", "drum.omega": "drum speed $\\Omega$ (rad/s)",
    "count": "particles $N$", "particles.count": "particles $N$", "seed": "seed",
    "contact.stiffness": "$k_n$ (N/m)", "contact.restitution": "$e_n$",
    "contact.tangential_damping": "$\\gamma_s$ (N s/m)", "drum.spin_up_time": "spin-up time (s)",
    "time.steps_per_contact": "steps per contact", "drum.diameter": "drum diameter $D$ (m)",
    "centrifugal": "fraction centrifugal", "t_centrifugal_s": "$t_\\mathrm{centrifugal}$ (s)",
    "revolutions_to_centrifugal": "drum revolutions to centrifugal", "regime": "regime",
    "free_flight": "fraction with free flight", "t_free_flight_s": "first free flight (s)",
    "first_turning_point_deg": "first turning point $\\Delta\\varphi$ (deg)",
    "phi_max_deg": "$\\varphi_\\max$ (deg)", "phi_min_deg": "$\\varphi_\\min$ (deg)",
    "mean_phi_deg": "$\\langle\\varphi\\rangle$ (deg)", "amplitude_deg": "amplitude (deg)",
    "oscillation_omega_rad_s": "oscillation $\\omega$ (rad/s)", "orbit_rate": "$\\langle w\\rangle/\\Omega$",
    "spin_rate": "spin / $\\Omega$", "steps": "steps", "simulated_time_s": "simulated time (s)",
    "wall_time_s": "wall time (s)", "stopped_early": "fraction stopped early",
    "skipped_time_s": "skipped time (s)", "rate": "ramp rate $|\\dot\\Omega|$ (rad/s$^2$)",
    "omega_up": "$\\Omega_\\uparrow$ (rad/s)", "omega_down": "$\\Omega_\\downarrow$ (rad/s)",
    "fill": "filling degree", "particles.fill": "filling degree", "froude": "Froude number $\\Omega^2 D / 2g$",
    "dynamic_angle_deg": "dynamic angle of repose (deg)", "centrifuged_fraction": "centrifuged fraction",
}

#: Symbol and unit of a swept parameter, for legends ("Ω = 5 rad/s").
SYMBOLS: dict[str, tuple[str, str]] = {
    "drum.omega": ("$\\Omega$", "rad/s"), "omega": ("$\\Omega$", "rad/s"),
    "contact.wall_friction": ("$\\mu_w$", ""), "wall_friction": ("$\\mu_w$", ""),
    "contact.friction": ("$\\mu$", ""), "friction": ("$\\mu$", ""),
    "particles.count": ("$N$", ""), "count": ("$N$", ""), "seed": ("seed", ""),
    "contact.stiffness": ("$k_n$", "N/m"), "contact.restitution": ("$e_n$", ""),
    "rate": ("$|\\dot\\Omega|$", "rad/s$^2$"),
    "fill": ("fill", ""), "particles.fill": ("fill", ""),
}

#: Marker and colour of each form of motion in the bed behaviour diagram.
FORM_STYLES: dict[str, dict[str, Any]] = {
    "slipping": {"marker": "<", "color": "#7f8c8d"},
    "slumping": {"marker": "v", "color": "#8e44ad"},
    "rolling": {"marker": "o", "color": "#1f4e9c"},
    "cascading": {"marker": "s", "color": "#2e8b57"},
    "cataracting": {"marker": "D", "color": "#e67e22"},
    "centrifuging": {"marker": "^", "color": "#c0392b"},
}
#: Froude ranges of the forms of motion after Mellmann (2001), for the behaviour diagram.
MELLMANN_FROUDE = {"slumping": (1e-5, 1e-3), "rolling": (1e-4, 1e-2), "cascading": (1e-3, 1e-1),
                   "cataracting": (1e-1, 1.0), "centrifuging": (1.0, math.inf)}

REGIME_COLOURS = {"I": "#e6e6e6", "II": "#fbe3c8", "III": "#d9e8f6"}
SERIES_STYLES = [
    {"color": "#1f4e9c", "marker": "o", "mfc": "white"},
    {"color": "#c0392b", "marker": "s", "mfc": "white"},
    {"color": "#222222", "marker": "o", "mfc": "#222222"},
    {"color": "#2e8b57", "marker": "D", "mfc": "white"},
    {"color": "#8e44ad", "marker": "^", "mfc": "white"},
]
LINE_STYLES = ["-", "--", "-.", ":", (0, (5, 1, 1, 1, 1, 1))]
LINE_COLOURS = ["#1f4e9c", "#c0392b", "#2e8b57", "#e67e22", "#8e44ad", "#222222", "#7f8c8d", "#b8860b"]


class PlotError(Exception):
    """A figure cannot be drawn from the data given (the message says why)."""


class PlotInputError(PlotError, ValueError):
    """An option asks for something the data do not have (e.g. an unknown ``--column``)."""


def default_figure_dir(path: str | Path) -> Path:
    """Where figures of ``path`` go by default: OUTDIR/figures for an output folder or for a
    run file in OUTDIR/runs/, else a ``figures`` folder next to the run file."""
    path = Path(path)
    if path.suffix == ".h5":
        parent = path.parent
        return (parent.parent if parent.name == "runs" else parent) / "figures"
    return path / "figures"


# --------------------------------------------------------------------------- helpers
@contextlib.contextmanager
def paper_style() -> Iterator[None]:
    """Apply :data:`PAPER_STYLE` (use around figure creation *and* saving)."""
    import matplotlib

    with matplotlib.rc_context(PAPER_STYLE):
        yield


def new_figure(figsize: tuple[float, float] = FIGSIZE, nrows: int = 1, ncols: int = 1, **kw):
    """A pyplot-free Figure (Agg canvas) with a grid of Axes: (fig, axes)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=figsize, layout="constrained")
    axes = fig.subplots(nrows, ncols, squeeze=True, **kw)
    return fig, axes


def _axes(ax, figsize: tuple[float, float] = FIGSIZE):
    if ax is not None:
        return ax
    _, ax = new_figure(figsize)
    return ax


def label(column: str) -> str:
    return LABELS.get(column, column.replace("_", " "))


def value_label(column: str, value: Any) -> str:
    """``Ω = 5 rad/s`` for a swept parameter and its value."""
    symbol, unit = SYMBOLS.get(column, (column, ""))
    text = f"{value:g}" if isinstance(value, (int, float, np.number)) else str(value)
    return f"{symbol} = {text}" + (f" {unit}" if unit else "")


def save(fig, path: str | Path) -> Path:
    """Write ``fig`` (format from the suffix), creating the folder; returns the path."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    with paper_style():
        fig.savefig(path)
    return path


def _pi_ticks(ax, axis: str = "x", step: float = math.pi / 4) -> None:
    """Ticks at multiples of ``step`` labelled as fractions of pi."""
    from fractions import Fraction

    from matplotlib.ticker import FuncFormatter, MultipleLocator

    def fmt(value, _pos):
        frac = Fraction(value / math.pi).limit_denominator(16)
        if frac == 0:
            return "0"
        num, den = frac.numerator, frac.denominator
        top = "π" if abs(num) == 1 else f"{abs(num)}π"
        sign = "−" if num < 0 else ""
        return f"{sign}{top}" if den == 1 else f"{sign}{top}/{den}"

    target = ax.xaxis if axis == "x" else ax.yaxis
    target.set_major_locator(MultipleLocator(step))
    target.set_major_formatter(FuncFormatter(fmt))


def _break_wraps(phi: np.ndarray, *others: np.ndarray) -> tuple[np.ndarray, ...]:
    """Insert NaN where a wrapped angle jumps by more than pi, so lines do not cross the plot."""
    jumps = np.nonzero(np.abs(np.diff(phi)) > math.pi)[0] + 1
    return tuple(np.insert(np.asarray(a, dtype=float), jumps, np.nan) for a in (phi, *others))


def _geometry(drum_diameter: float, particle_diameter: float, gravity: float) -> tuple[float, float, float]:
    """(R = (D - d)/2, wall radius D/2, g)."""
    return analytic.centre_radius(drum_diameter, particle_diameter), 0.5 * drum_diameter, gravity


# --------------------------------------------------------------------------- sweep figures
def plot_regime_map(summary: pd.DataFrame, ax=None, *, drum_diameter: float = 0.10,
                    particle_diameter: float = 0.01, gravity: float = analytic.GRAVITY,
                    omega_max: float | None = None, reference: dict | None = None,
                    legend: bool = True):
    """Omega_c(mu_w) of a critical_omega summary with regimes I/II/III shaded.

    Points: Omega_c with its bisection bracket [omega_low, omega_high] (summary.csv) as error
    bar, with no lower part where already omega.min was centrifugal (omega_low nan); mu_w
    without a centrifugal state up to Omega_max (regime I) as triangles at Omega_max;
    non-monotone points (a non-centrifugal run above Omega_c) ringed.  Lines: sqrt(g/R), the
    wall-contact-over-the-top speed sqrt(gR)/(D/2) and the stick-all-round speed of
    :func:`analytic.omega_stick_all_round`; verticals at the mu_w where the full-sliding
    turning angle is 90 deg and at 1/sqrt(2).  ``reference`` = {"x", "y", "label"} overlays
    other data (e.g. the paper's digitised points).
    """
    ax = _axes(ax)
    curves = protocol_curves(summary.sort_values("wall_friction"))
    frame = curves[0][1]  # the regimes are the first protocol's (impulsive, the paper's, when it is run)
    if omega_max is None:
        values = np.concatenate([rows[c].to_numpy(float) for _, rows in curves
                                 for c in ("omega_c", "omega_low", "omega_high") if c in rows])
        omega_max = float(values[np.isfinite(values)].max()) if np.isfinite(values).any() else 80.0
    radius, wall_radius, g = _geometry(drum_diameter, particle_diameter, gravity)
    top = 1.08 * omega_max

    spans = regime_spans(frame)
    for start, stop, regime in spans:
        ax.axvspan(start, stop, color=REGIME_COLOURS.get(regime, "white"), lw=0, zorder=0)
        ax.text(0.5 * (start + stop), 0.97 * top, regime, ha="center", va="top", fontsize=8, zorder=1)
    x_range = (spans[0][0], spans[-1][1]) if spans else (0.5, 1.0)
    grid = np.linspace(max(x_range[0], 1e-3), x_range[1], 300)
    ax.axhline(analytic.omega_centrifugal_threshold(radius, g), color="0.35", ls="-.", lw=0.8,
               label=f"$\\sqrt{{g/R}}$ = {analytic.omega_centrifugal_threshold(radius, g):.1f} rad/s")
    over_top = analytic.omega_contact_over_top(radius, wall_radius, g)
    ax.axhline(over_top, color="0.35", ls=":", lw=0.9, label=f"contact over top, {over_top:.1f} rad/s")
    ax.plot(grid, [analytic.omega_stick_all_round(m, radius, wall_radius, g) for m in grid], color="0.35",
            ls="--", lw=0.8, label="stick all round")
    markers = {analytic.critical_friction_for_90deg(): "$\\Delta\\varphi$=90°",
               analytic.SLIDING_LIMIT_FRICTION: "$1/\\sqrt{2}$"}
    for x in markers:
        ax.axvline(x, color="#7f8c8d", lw=0.7, ls=(0, (4, 2)), zorder=1)
    top_axis = ax.secondary_xaxis("top")
    top_axis.set_xticks(list(markers), list(markers.values()), fontsize=6)
    top_axis.tick_params(direction="out", length=2, pad=1)

    if reference is not None:
        ax.plot(reference["x"], reference["y"], ls="none", marker="s", ms=3.2, mfc="none", mec="#777777",
                mew=0.7, label=reference.get("label", "reference"), zorder=3)
    spacing = np.diff(np.sort(frame["wall_friction"].unique())).min() if frame["wall_friction"].nunique() > 1 else 0.02
    for i, (protocol, rows) in enumerate(curves):
        name = "$\\Omega_c$ (drumsweep)" if len(curves) == 1 else f"$\\Omega_c$, {protocol}"
        shift = (i - 0.5 * (len(curves) - 1)) * 0.12 * spacing
        _omega_c_curve(ax, rows, SERIES_STYLES[i % len(SERIES_STYLES)], name, omega_max, shift)
    mu = frame["wall_friction"].to_numpy(float)
    omega_c = frame["omega_c"].to_numpy(float)
    found = np.isfinite(omega_c)
    if "non_monotone" in frame:
        above = [parse_values(v) for v in frame["non_monotone"]]
        flag = np.array([bool(v) for v in above]) & found
        if flag.any():
            ax.plot(mu[flag], omega_c[flag], ls="none", marker="o", ms=6.5, mfc="none", mec="#c0392b", mew=0.8,
                    label="non-monotone: ringed $\\Omega_c$,\n× not centrifugal above", zorder=5)
            xs = [m for m, v, f in zip(mu, above, flag) if f for _ in v]
            ys = [om for v, f in zip(above, flag) if f for om in v]
            ax.plot(xs, ys, ls="none", marker="x", ms=3.0, color="#c0392b", mew=0.7, zorder=5)
    ax.set_xlim(*x_range)
    ax.set_ylim(0, top)
    ax.set_xlabel(label("wall_friction"))
    ax.set_ylabel("$\\Omega_c$ (rad/s)")
    if legend:
        ax.legend(loc="center right", fontsize=6, handlelength=1.8, borderaxespad=0.3)
    return ax


def protocol_curves(summary: pd.DataFrame) -> list[tuple[str, pd.DataFrame]]:
    """The rows of each protocol of a critical sweep's summary, in the order they first appear,
    each labelled with its name and its ramp rate ("" for a summary without protocols)."""
    if "protocol" not in summary or summary.empty:
        return [("", summary)]
    curves = []
    for name in dict.fromkeys(summary["protocol"].astype(str)):
        rows = summary[summary["protocol"].astype(str) == name]
        rates = _numbers(rows["ramp_rate"]) if "ramp_rate" in rows else np.array([])
        rate = f" ({format_number(float(np.nanmax(rates)), 3)} rad/s²)" if np.isfinite(rates).any() else ""
        curves.append((f"{name}{rate}", rows))
    return curves


def _omega_c_curve(ax, rows: pd.DataFrame, style: dict[str, Any], name: str, omega_max: float,
                   shift: float = 0.0) -> None:
    """One curve of Omega_c(mu_w) with its bisection bracket as error bar (omega_low, nan when
    already omega.min is centrifugal, .. omega_high), and triangles at omega_max where none was
    found; ``shift`` moves it along mu_w, so that the curves of several protocols stay apart."""
    mu = rows["wall_friction"].to_numpy(float) + shift
    omega_c = rows["omega_c"].to_numpy(float)
    low = rows["omega_low"].to_numpy(float) if "omega_low" in rows else omega_c
    high = rows["omega_high"].to_numpy(float) if "omega_high" in rows else omega_c
    found = np.isfinite(omega_c)
    below = np.nan_to_num(omega_c[found] - low[found], nan=0.0)
    above = np.nan_to_num(high[found] - omega_c[found], nan=0.0)
    if found.any():
        ax.errorbar(mu[found], omega_c[found], yerr=[np.clip(below, 0, None), np.clip(above, 0, None)],
                    ls="-", lw=0.7, color=style["color"], marker=style["marker"], mfc=style["mfc"], mec=style["color"],
                    ms=3.2, elinewidth=0.6, capsize=1.2, label=name, zorder=4)
    if (~found).any():
        ax.plot(mu[~found], np.full((~found).sum(), omega_max), ls="none", marker="^", ms=3.2, color=style["color"],
                label=f"{name}: none up to {omega_max:g} rad/s", zorder=4)


def plot_critical_n(summary: pd.DataFrame, ax=None, *, drum_diameter: float = 0.10,
                    particle_diameter: float = 0.01, count_max: int | None = None,
                    reference: Sequence[dict] | None = None, legend: bool = True):
    """N_c(mu_w) per particle friction mu, with its error bar and the analytic mu = 0 line.

    Error bars run from ``n_c_low`` to ``n_c_high`` (summary.csv): the smallest N whose 95 %
    interval of the centrifugal fraction reaches success_fraction with its upper bound, and
    with its lower bound.  Where no N up to ``count_max`` has its lower bound there, the bar
    runs to ``count_max`` and ends in a caret; where N_c itself is missing but n_c_low is
    not, a bare bar runs from n_c_low to ``count_max``.  A summary without these columns (a
    folder written before they existed) gets the seed spread instead: the lowest N at which
    any seed went centrifugal to the lowest N at which every seed did, among the N the search
    evaluated (``fractions``).  Curves without any N_c up to ``count_max`` are triangles
    above the axis.  Lines: the bound of eq. n_c,
    (D/d)(pi/2 - arctan mu_w) + 1/2, and the integer N_c above it.  ``reference`` is a list
    of {"x", "y", "label"} (and optional "yerr", "marker", "mfc") series to overlay.
    """
    ax = _axes(ax)
    frame = summary.sort_values(["friction", "wall_friction"])
    curves = [(protocol, rows, mu) for protocol, rows in protocol_curves(frame)
              for mu in sorted(rows["friction"].dropna().unique())]
    frictions = sorted(frame["friction"].dropna().unique())
    spacing = np.diff(np.sort(frame["wall_friction"].unique())).min() if frame["wall_friction"].nunique() > 1 else 0.02
    mu_grid = np.linspace(frame["wall_friction"].min(), frame["wall_friction"].max(), 300)
    ax.plot(mu_grid, [analytic.critical_count_bound(m, drum_diameter, particle_diameter) for m in mu_grid],
            color="k", lw=0.9, label="eq. n_c bound ($\\mu$ = 0)")
    ax.step(mu_grid, [analytic.critical_count(m, drum_diameter, particle_diameter) for m in mu_grid],
            where="mid", color="k", lw=0.6, ls=":", label="analytic $N_c$ (integer)")
    if reference:
        for ref in reference:
            ax.errorbar(ref["x"], ref["y"], yerr=ref.get("yerr"), ls="none", marker=ref.get("marker", "s"),
                        ms=3.0, mfc=ref.get("mfc", "none"), mec="#888888", ecolor="#aaaaaa", elinewidth=0.5,
                        mew=0.6, label=ref.get("label", "reference"))
    offsets = (np.arange(len(curves)) - 0.5 * (len(curves) - 1)) * 0.12 * spacing
    for i, ((protocol, protocol_rows, mu), offset) in enumerate(zip(curves, offsets)):
        rows = protocol_rows[np.isclose(protocol_rows["friction"], mu)]
        style = SERIES_STYLES[i % len(SERIES_STYLES)]
        name = f"$\\mu$ = {mu:g}" + (f", {protocol}" if len(curves) > len(frictions) else "")
        x = rows["wall_friction"].to_numpy(float) + offset
        n_c = _numbers(rows["n_c"])
        ok = np.isfinite(n_c)
        if "n_c_low" in rows and "n_c_high" in rows:
            lo, hi = _numbers(rows["n_c_low"]), _numbers(rows["n_c_high"])
            open_top = np.isfinite(lo) & ~np.isfinite(hi) & (count_max is not None)
            hi = np.where(open_top, float(count_max or 0), hi)
            lo, hi = np.where(np.isfinite(lo), lo, n_c), np.where(np.isfinite(hi), hi, n_c)
        else:
            spread = np.array([fraction_spread(t) for t in rows["fractions"]]) if "fractions" in rows \
                else np.column_stack([n_c, n_c])
            lo = np.where(np.isfinite(spread[:, 0]), spread[:, 0], n_c)
            hi = np.where(np.isfinite(spread[:, 1]), spread[:, 1], n_c)
            open_top = np.zeros(len(rows), dtype=bool)
        if ok.any():
            ax.errorbar(x[ok], n_c[ok], yerr=[np.clip(n_c[ok] - lo[ok], 0, None), np.clip(hi[ok] - n_c[ok], 0, None)],
                        ls="-", lw=0.6, color=style["color"], marker=style["marker"], mfc=style["mfc"],
                        mec=style["color"], ms=3.2, elinewidth=0.5, capsize=1.2, label=name)
            for bar in ax.containers[-1].lines[2]:
                bar.set_alpha(0.55)
        bare = ~ok & np.isfinite(lo) & np.isfinite(hi) & (hi > lo)
        if bare.any():
            ax.vlines(x[bare], lo[bare], hi[bare], color=style["color"], lw=0.5, alpha=0.55)
        if open_top.any():
            ax.plot(x[open_top], hi[open_top], ls="none", marker="^", ms=2.4, color=style["color"], alpha=0.8)
        if (~ok).any() and count_max is not None:
            text = f"{name}: none up to $N$ = {count_max}" if not ok.any() else None
            ax.plot(x[~ok], np.full((~ok).sum(), count_max + 0.6), ls="none", marker="^", ms=3,
                    color=style["color"], label=text)
    ax.set_xlabel(label("wall_friction"))
    ax.set_ylabel("critical number $N_c$")
    if count_max is not None:
        ax.set_ylim(0, count_max + 1.5)
    if legend:
        ax.legend(loc="lower left", fontsize=6, handlelength=1.6)
    return ax


def plot_count_fractions(summary: pd.DataFrame, friction: float, ax=None, colorbar: bool = True, *,
                         success_fraction: float = 0.5):
    """Fraction of seeds ending centrifugal per (mu_w, N) for one particle friction mu, N_c marked.

    Grey cells are N the search did not evaluate (the bisection skips most of them).  With
    summary.csv ``fraction_bounds``, an evaluated cell whose 95 % interval holds
    ``success_fraction`` (lower bound below it, upper bound at or above it) carries a small
    ring, and N_c has an error bar from ``n_c_low`` to ``n_c_high`` where both are known.
    """
    ax = _axes(ax)
    rows = summary[np.isclose(summary["friction"], friction)].sort_values("wall_friction")
    mus = rows["wall_friction"].to_numpy(float)
    table = [dict(parse_fractions(t)) for t in rows["fractions"]]
    evaluated = sorted({n for t in table for n in t})
    if not evaluated:
        raise PlotError(f"no fractions for mu = {friction:g} in summary.csv")
    counts = list(range(evaluated[0], evaluated[-1] + 1))
    grid = np.full((len(counts), len(mus)), np.nan)
    for j, t in enumerate(table):
        for n, f in t.items():
            grid[counts.index(n), j] = f
    x_edges = _edges(mus)
    y_edges = _edges(np.array(counts, dtype=float))
    ax.set_facecolor("#d9d9d9")  # N the search did not evaluate
    mesh = ax.pcolormesh(x_edges, y_edges, np.ma.masked_invalid(grid), cmap="Blues", vmin=0, vmax=1)
    n_c = _numbers(rows["n_c"])
    if "n_c_low" in rows and "n_c_high" in rows:
        lo, hi = _numbers(rows["n_c_low"]), _numbers(rows["n_c_high"])
        both = np.isfinite(n_c) & np.isfinite(lo) & np.isfinite(hi)
        ax.errorbar(mus[both], n_c[both], yerr=[n_c[both] - lo[both], hi[both] - n_c[both]], ls="none",
                    color="#c0392b", elinewidth=0.6, capsize=1.2)
    ax.plot(mus, n_c, color="#c0392b", marker="o", ms=2.5, lw=0.8, label="$N_c$")
    if "fraction_bounds" in rows:
        held = [(mu, n) for mu, text in zip(mus, rows["fraction_bounds"])
                for n, low, high in parse_fraction_bounds(text) if low < success_fraction <= high]
        if held:
            ax.plot(*zip(*held), ls="none", marker="o", ms=3.2, mfc="none", mec="#555555", mew=0.5,
                    label=f"interval holds {success_fraction:g}")
    ax.set_title(f"$\\mu$ = {friction:g}")
    ax.set_xlabel(label("wall_friction"))
    ax.set_ylabel("particles $N$")
    if colorbar:
        ax.figure.colorbar(mesh, ax=ax, label="fraction centrifugal", shrink=0.9)
    return ax


def _numbers(column: pd.Series) -> np.ndarray:
    """A summary column as floats, NA (missing N_c) as nan."""
    return pd.to_numeric(column, errors="coerce").astype(float).to_numpy()


def plot_hysteresis_thresholds(summary: pd.DataFrame, ax=None, *, omega_max: float | None = None,
                               legend: bool = True):
    """omega_up and omega_down of a hysteresis summary against the ramp rate, one colour per mu_w.

    Filled markers and dashed lines: omega_down (the loss on the falling branch); open markers
    and solid lines: omega_up (the onset on the rising branch); rates without an onset up to
    ``omega_max`` as open triangles at omega_max.  The contact-over-the-top bound
    sqrt(g R)/(D/2) of ``summary.omega_down_bound`` is a dotted line.  Only summary.csv is needed.
    """
    ax = _axes(ax)
    frame = summary.sort_values(["wall_friction", "rate"])
    rates = frame["rate"].to_numpy(float)
    for i, mu in enumerate(sorted(frame["wall_friction"].dropna().unique())):
        rows = frame[np.isclose(frame["wall_friction"], mu)]
        colour = LINE_COLOURS[i % len(LINE_COLOURS)]
        x = rows["rate"].to_numpy(float)
        down = rows["omega_down"].to_numpy(float)
        up = rows["omega_up"].to_numpy(float)
        ax.plot(x, down, ls="--", marker="o", color=colour, mfc=colour, ms=3.2, lw=0.8,
                label=f"$\\Omega_\\downarrow$, $\\mu_w$ = {mu:g}")
        if np.isfinite(up).any():
            ax.plot(x, up, ls="-", marker="o", color=colour, mfc="white", ms=3.2, lw=0.8,
                    label=f"$\\Omega_\\uparrow$, $\\mu_w$ = {mu:g}")
        if omega_max is not None and (~np.isfinite(up)).any():
            shift = 1.0 + 0.03 * i  # side by side, not on top of each other
            ax.plot(x[~np.isfinite(up)] * shift, np.full((~np.isfinite(up)).sum(), omega_max), ls="none", marker="^",
                    color=colour, mfc="white", ms=3.5,
                    label=f"$\\mu_w$ = {mu:g}: no onset up to {omega_max:g} rad/s")
    if "omega_down_bound" in frame:
        bound = frame["omega_down_bound"].to_numpy(float)
        bound = bound[np.isfinite(bound)]
        if bound.size:
            ax.axhline(bound[0], color="0.35", ls=":", lw=0.9,
                       label=f"contact over the top, $\\sqrt{{gR}}/(D/2)$ = {bound[0]:.2f} rad/s")
    if rates.size and np.nanmax(rates) > 3 * np.nanmin(rates):
        from matplotlib.ticker import FixedLocator, NullFormatter, NullLocator

        ax.set_xscale("log")
        ticks = sorted(set(rates[np.isfinite(rates)].tolist()))
        ax.xaxis.set_major_locator(FixedLocator(ticks))
        ax.xaxis.set_major_formatter(lambda value, _pos: f"{value:g}")
        ax.xaxis.set_minor_locator(NullLocator())
        ax.xaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel(label("rate"))
    ax.set_ylabel("threshold $\\Omega$ (rad/s)")
    if legend:  # below the axes: the markers span the whole plot
        ax.legend(fontsize=5.5, loc="upper center", bbox_to_anchor=(0.5, -0.2), ncol=2, handlelength=1.8)
    return ax


def plot_hysteresis_loop(runs: RunData | Sequence[RunData], ax=None, *, labels: Sequence[str] | None = None,
                         revolutions: float = 1.0, legend: bool = True):
    """The riding state against Omega(t) of ramp runs: the hysteresis loop.

    y is the mean orbital advance over the last ``revolutions`` drum revolutions per drum turn
    (:func:`drumsweep.analysis.revolution_rate`): about (D/2)/R = 1.1 while the particles
    ride with the wall, about 0 while they oscillate at the bottom.  Solid: Omega rising;
    dashed: Omega falling; the run's omega_up (triangle up) and omega_down (triangle down)
    are marked at the riding level.  Needs stored trajectories.
    """
    runs = [runs] if isinstance(runs, RunData) else list(runs)
    ax = _axes(ax)
    ratio = runs[0].drum_radius / runs[0].centre_radius if runs else 1.0
    for i, run in enumerate(runs):
        traj = run.require_trajectory()
        omega = drum_omega_series(run)
        y = revolution_rate(traj, revolutions)
        change = np.diff(omega, prepend=omega[0])
        colour = LINE_COLOURS[i % len(LINE_COLOURS)]
        text = labels[i] if labels is not None else run.label
        rising = np.where(change > 0, y, np.nan)
        falling = np.where(change < 0, y, np.nan)
        ax.plot(omega, rising, color=colour, ls="-", lw=0.9, label=f"{text}, $\\Omega$ rising")
        ax.plot(omega, falling, color=colour, ls="--", lw=0.9, label=f"{text}, $\\Omega$ falling")
        for key, marker in (("omega_up_rad_s", "^"), ("omega_down_rad_s", "v")):
            value = run.outcome.get(key, math.nan)
            if isinstance(value, (int, float)) and math.isfinite(value):
                ax.plot([value], [ratio], ls="none", marker=marker, color=colour, ms=4.5, zorder=5)
    ax.axhline(ratio, color="0.4", lw=0.6, ls=":")
    ax.text(0.01, ratio, f" stuck to the wall: (D/2)/R = {ratio:.2f}", transform=ax.get_yaxis_transform(),
            fontsize=5.5, va="bottom", color="0.3")
    ax.set_xlabel("drum speed $\\Omega(t)$ (rad/s)")
    ax.set_ylabel("orbit / drum turn, last revolution")
    if legend:
        ax.legend(fontsize=5.5, loc="center right", handlelength=1.8)
    return ax


def _edges(values: np.ndarray) -> np.ndarray:
    """Cell edges around sorted centres (half-way between, half a step beyond the ends)."""
    v = np.asarray(values, dtype=float)
    if v.size == 1:
        return np.array([v[0] - 0.5, v[0] + 0.5]) if v[0] == 0 else np.array([v[0] * 0.95, v[0] * 1.05])
    mid = 0.5 * (v[1:] + v[:-1])
    return np.concatenate([[v[0] - (mid[0] - v[0])], mid, [v[-1] + (v[-1] - mid[-1])]])


def default_grid_column(results: pd.DataFrame) -> str:
    """``centrifugal`` if any run got there, else ``mean_phi_deg``."""
    if "centrifugal" in results and results["centrifugal"].astype(str).str.lower().eq("true").any():
        return "centrifugal"
    return "mean_phi_deg"


def _numeric_column(results: pd.DataFrame, column: str) -> pd.Series:
    if column not in results:
        choices = ", ".join(c for c in results.columns if c != "run_id")
        raise PlotInputError(f"--column {column}: no such column in results.csv; choose one of: {choices}")
    values = results[column]
    if column == "regime":
        return values.map({"I": 1.0, "II": 2.0, "III": 3.0})
    if values.dtype == object:
        lowered = values.astype(str).str.lower()
        if lowered.isin(["true", "false"]).all():
            return lowered.eq("true").astype(float)
        converted = pd.to_numeric(values, errors="coerce")
        if converted.notna().sum() == 0:
            raise PlotInputError(f"--column {column}: not a numeric column, it cannot be drawn as a map")
        return converted
    return values.astype(float)


def grid_axes(results: pd.DataFrame, parameters: Sequence[str]) -> list[str]:
    """Swept parameters with more than one value, mu_w first, seeds last (they are averaged)."""
    axes = [c for c in parameters if results[c].nunique() > 1 and c != "seed"]
    axes.sort(key=lambda c: (0 if "wall_friction" in c else 1))
    return axes


def plot_grid(results: pd.DataFrame, column: str | None = None, ax=None, *,
              parameters: Sequence[str] | None = None, scene: dict | None = None,
              analytic_overlay: bool = True, colorbar: bool = True):
    """One outcome column of a grid sweep: lines over one swept axis, a map over two.

    Runs that share the plotted axes (seeds, further axes) are averaged; for one axis their
    min-max range is shaded.  Booleans (e.g. ``centrifugal``) show as fractions, the regime
    as 1/2/3 = I/II/III.  Known closed forms are overlaid on 1-D plots of one particle:
    the turning angle of eq. one_part3 over mu_w and arctan mu_w for the mean angle
    (``scene``, the config-shaped base scene of the sweep, supplies the fixed values).
    """
    column = column or default_grid_column(results)
    parameters = list(parameters) if parameters is not None else parameter_columns(results)
    ok = results[results["status"] == "ok"] if "status" in results else results
    values = _numeric_column(ok, column)
    axes = grid_axes(ok, parameters)
    if not axes:
        raise PlotError("the grid has no axis with more than one value")
    frame = ok[axes].copy()
    frame["_y"] = values.to_numpy()
    ax = _axes(ax)
    if len(axes) == 1:
        x = axes[0]
        grouped = frame.groupby(x)["_y"]
        mean, lo, hi = grouped.mean(), grouped.min(), grouped.max()
        xs = mean.index.to_numpy(float)
        if (hi - lo).abs().max() > 0:
            ax.fill_between(xs, lo.to_numpy(), hi.to_numpy(), color="#1f4e9c", alpha=0.15, lw=0,
                            label="range over seeds")
        ax.plot(xs, mean.to_numpy(), color="#1f4e9c", marker="o", mfc="white", ms=3.2, lw=0.8, label="drumsweep")
        if analytic_overlay:
            _overlay_closed_form(ax, ok, x, column, xs, scene or {})
        ax.set_xlabel(label(x))
        ax.set_ylabel(label(column))
        if len(ax.get_legend_handles_labels()[0]) > 1:
            ax.legend(fontsize=6.5)
        return ax
    x, y = axes[0], axes[1]
    table = frame.groupby([y, x])["_y"].mean().unstack(x)
    xs, ys = table.columns.to_numpy(float), table.index.to_numpy(float)
    cmap = "Blues" if column in ("centrifugal", "free_flight", "stopped_early") else "viridis"
    mesh = ax.pcolormesh(_edges(xs), _edges(ys), np.ma.masked_invalid(table.to_numpy(float)), cmap=cmap)
    ax.set_xlabel(label(x))
    ax.set_ylabel(label(y))
    if len(axes) > 2:
        ax.set_title("averaged over " + ", ".join(axes[2:]), fontsize=7)
    if colorbar:
        ax.figure.colorbar(mesh, ax=ax, label=label(column), shrink=0.9)
    return ax


def _fixed(results: pd.DataFrame, scene: dict, dotted: str, default: Any = None) -> list:
    """Values of a scene key in a grid: the swept ones, else the base scene's."""
    if dotted in results:
        return list(results[dotted].unique())
    value = dotted_get(scene, dotted)
    return [value if value is not None else default]


def _overlay_closed_form(ax, results: pd.DataFrame, x: str, column: str, xs: np.ndarray, scene: dict) -> None:
    if _fixed(results, scene, "particles.count", 1) != [1]:
        return
    if x.endswith("wall_friction"):
        grid = np.linspace(max(xs.min(), 1e-3), xs.max(), 300)
        if column == "first_turning_point_deg":
            grid = np.linspace(max(xs.min(), 1e-3), min(max(xs.max(), 0.7), analytic.SLIDING_LIMIT_FRICTION - 1e-4),
                               400)
            ax.plot(grid, [analytic.turning_angle_deg(m) for m in grid], color="k", lw=0.8,
                    label="analytic, eq. one_part3")
            ax.axhline(90, color="0.5", ls=":", lw=0.7)
        elif column == "mean_phi_deg":
            ax.plot(grid, np.degrees(np.arctan(grid)), color="k", lw=0.8, ls="--", label="arctan $\\mu_w$")
    elif x.endswith("omega") and column == "mean_phi_deg":
        mus = _fixed(results, scene, "contact.wall_friction")
        if len(mus) == 1 and mus[0] is not None:
            ax.axhline(math.degrees(math.atan(mus[0])), color="k", ls="--", lw=0.8, label="arctan $\\mu_w$")


# --------------------------------------------------------------------------- per-run figures
def _annotate_run(ax, run: RunData) -> None:
    ax.set_title(run.label, fontsize=7)


def plot_angle(run: RunData, ax=None, *, unwrapped: bool = True, every_particle: bool = True):
    """phi(t) [deg] of one particle, or <phi>(t) with the particles faint for N > 1.

    The fixpoint arctan mu_w is dotted; the start of the centrifugal window is marked, and
    for a centrifugal run the angle axis ends one turn above the angles reached before it,
    so that the oscillations stay visible while the turns run off the top.
    """
    traj = run.require_trajectory()
    ax = _axes(ax)
    phi = traj.phi_unwrapped if unwrapped else traj.phi
    t = traj.time
    if run.count == 1:
        ax.plot(t, np.degrees(phi[:, 0]), color="k", lw=0.8, label="drumsweep")
        ax.set_ylabel("$\\varphi$ (deg)")
    else:
        if every_particle:
            for i in range(phi.shape[1]):
                ax.plot(t, np.degrees(phi[:, i]), color=LINE_COLOURS[i % len(LINE_COLOURS)], lw=0.4, alpha=0.35)
        ax.plot(t, np.degrees(phi.mean(axis=1)), color="k", lw=0.9, label="$\\langle\\varphi\\rangle$")
        ax.set_ylabel("$\\varphi$, $\\langle\\varphi\\rangle$ (deg)")
    ax.axhline(math.degrees(math.atan(run.wall_friction)), color="#c0392b", ls=":", lw=0.9,
               label="arctan $\\mu_w$")
    t_c = run.outcome.get("t_centrifugal_s", math.nan)
    if isinstance(t_c, float) and math.isfinite(t_c):
        ax.axvline(t_c, color="#1f4e9c", ls="--", lw=0.7, label=f"centrifugal from {t_c:.2f} s")
        if unwrapped:  # keep the oscillations before it readable: the turns run off the top
            before = np.degrees(phi[t <= t_c + 1e-12])
            if before.size:
                low, high = float(before.min()), float(before.max())
                ax.set_ylim(low - 0.05 * (high - low + 360.0), high + 360.0)
                turns = float(phi.mean(axis=1)[-1] - phi.mean(axis=1)[0]) / (2.0 * math.pi)
                ax.annotate(f"{turns:.0f} turns by {t[-1]:.2g} s", xy=(0.98, 0.96), xycoords="axes fraction",
                            ha="right", va="top", fontsize=6, color="#1f4e9c")
    ax.set_xlabel("$t$ (s)")
    ax.set_xlim(t[0], t[-1])
    ax.legend(fontsize=6, loc="best")
    _annotate_run(ax, run)
    return ax


def plot_mean_angle(run: RunData, ax=None):
    """<phi>(t) [deg] averaged over the particles (the paper's Fig. 6a), no per-particle lines."""
    return plot_angle(run, ax, every_particle=False)


def plot_phase_space(runs: RunData | Sequence[RunData], ax=None, *, normalized: bool = False,
                     labels: Sequence[str] | None = None, t_max: float | None = None, legend: bool = True):
    """Phase space (phi, dphi/dt) or, ``normalized``, (phi, dphi/dt / Omega) of <phi>.

    phi is wrapped to (-pi, pi] (lines are broken where it wraps).  Normalized plots mark
    dphi/dt = Omega (the paper's sticking line) and Omega (D/2)/R (a non-rotating particle
    stuck to the DEM wall, whose surface moves at Omega D/2).
    """
    runs = [runs] if isinstance(runs, RunData) else list(runs)
    ax = _axes(ax)
    lo, hi = math.inf, -math.inf
    for i, run in enumerate(runs):
        traj = run.require_trajectory()
        keep = traj.time <= t_max if t_max is not None else slice(None)
        mean_phi = traj.phi_unwrapped.mean(axis=1)[keep]
        wrapped = np.angle(np.exp(1j * mean_phi))
        rate = orbital_rate(traj).mean(axis=1)[keep]
        y = rate / run.omega if normalized else rate
        x, y = _break_wraps(wrapped, y)
        text = labels[i] if labels is not None else f"$\\Omega$ = {run.omega:g} rad/s"
        ax.plot(x, y, color=LINE_COLOURS[i % len(LINE_COLOURS)], ls=LINE_STYLES[i % len(LINE_STYLES)], lw=0.8,
                label=text)
        lo, hi = min(lo, np.nanmin(x)), max(hi, np.nanmax(x))
    if normalized:
        ratio = runs[0].drum_radius / runs[0].centre_radius
        ax.axhline(1.0, color="0.4", lw=0.6, ls=":")
        ax.axhline(ratio, color="0.4", lw=0.6, ls="--")
        ax.text(lo, ratio, f" stuck: $\\Omega D/(2R)$ = {ratio:.2f}$\\Omega$", fontsize=5.5, va="bottom",
                color="0.3")
        ax.set_ylabel("$\\dot\\varphi/\\Omega$")
    else:
        ax.set_ylabel("$\\dot\\varphi$ (rad/s)")
    ax.axvline(math.atan(runs[0].wall_friction), color="#c0392b", ls=":", lw=0.7)
    span = hi - lo
    _pi_ticks(ax, "x", math.pi / 8 if span < 2.2 else math.pi / 2)
    ax.set_xlabel("$\\varphi$ (rad, wrapped)")
    if legend and len(runs) > 1:
        ax.legend(fontsize=6, loc="lower left", handlelength=1.4)
    elif len(runs) == 1:
        _annotate_run(ax, runs[0])
    return ax


def draw_drum(ax, run: RunData, index: int, *, marks: int = 8) -> dict[str, Any]:
    """Draw the drum wall, its rotation marks and the particles at sample ``index``.

    The wall is a thick circle of diameter D; ``marks`` ticks on the rim turn with the
    drum (the first one red, at the bottom at t = 0).  Returns the artists, so an animation
    can move them (:func:`update_drum`).
    """
    from matplotlib.lines import Line2D
    from matplotlib.patches import Circle

    traj = run.require_trajectory()
    wall = run.drum_radius
    ax.add_patch(Circle((0, 0), wall, fill=False, lw=1.6, color="k"))
    ax.add_patch(Circle((0, 0), 0.012 * wall, color="k"))
    ticks = []
    for k in range(marks):
        line = Line2D([], [], color="#c0392b" if k == 0 else "0.3", lw=2.4 if k == 0 else 1.0,
                      solid_capstyle="butt")
        ax.add_line(line)
        ticks.append(line)
    discs = []
    for _ in range(traj.position.shape[1]):
        disc = Circle((0, 0), run.particle_radius, facecolor="#9aa5b1", edgecolor="k", lw=0.5)
        ax.add_patch(disc)
        discs.append(disc)
    lifters = draw_lifters(ax, run, float(traj.drum_angle[index]))
    stamp = ax.text(0.5, 0.0, "", transform=ax.transAxes, ha="center", va="top", fontsize=6.5)
    lim = 1.13 * wall
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_axis_off()
    artists = {"ticks": ticks, "discs": discs, "stamp": stamp, "wall": wall, "lifters": lifters}
    update_drum(artists, run, index)
    return artists


def draw_lifters(ax, run: RunData, angle: float) -> list:
    """The lifter bars of a lifted shell (none for a smooth one) at drum angle ``angle`` [rad], as
    filled polygons; :func:`move_lifters` turns them."""
    from matplotlib.patches import Polygon

    shape = run.scene.lifters
    if shape is None:
        return []
    patches = [Polygon(outline, closed=True, facecolor="#5d6d7e", edgecolor="k", lw=0.5) for outline in
               shape.outline(angle)]
    for patch in patches:
        ax.add_patch(patch)
    return patches


def move_lifters(patches: list, run: RunData, angle: float) -> None:
    """Turn the lifters of :func:`draw_lifters` to drum angle ``angle`` [rad]."""
    if patches:
        for patch, outline in zip(patches, run.scene.lifters.outline(angle), strict=True):
            patch.set_xy(outline)


def update_drum(artists: dict[str, Any], run: RunData, index: int) -> list:
    """Move the artists of :func:`draw_drum` to sample ``index``; returns what changed."""
    traj = run.require_trajectory()
    wall = artists["wall"]
    turned = float(traj.drum_angle[index])
    for k, line in enumerate(artists["ticks"]):
        # phi measured from the downward vertical, counter-clockwise: position (sin a, -cos a)
        a = turned + 2.0 * math.pi * k / len(artists["ticks"])
        inner, outer = (1.0, 1.13) if k == 0 else (1.0, 1.07)
        line.set_data([inner * wall * math.sin(a), outer * wall * math.sin(a)],
                      [-inner * wall * math.cos(a), -outer * wall * math.cos(a)])
    for disc, xy in zip(artists["discs"], traj.position[index]):
        disc.center = (float(xy[0]), float(xy[1]))
    move_lifters(artists.get("lifters", []), run, turned)
    t = float(traj.time[index])
    revolutions = turned / (2.0 * math.pi)
    artists["stamp"].set_text(f"t = {t:.2f} s, {revolutions:.1f} rev.")
    return [*artists["ticks"], *artists["discs"], *artists.get("lifters", []), artists["stamp"]]


def plot_snapshot(run: RunData, time: float | None = None, ax=None):
    """The particles in the drum at ``time`` [s] (default: the last stored sample), like the paper's Fig. 5."""
    traj = run.require_trajectory()
    ax = _axes(ax, (1.7, 1.7))
    index = nearest_sample(traj, [traj.time[-1] if time is None else time])[0]
    draw_drum(ax, run, index)
    return ax


def snapshot_figure(runs: RunData | Sequence[RunData], times: Sequence[float] | None = None,
                    titles: Sequence[str] | None = None):
    """A row of snapshots: one run at several ``times`` or several runs at their last sample (or ``times[0]``)."""
    runs = [runs] if isinstance(runs, RunData) else list(runs)
    if len(runs) == 1:
        traj = runs[0].require_trajectory()
        times = list(times) if times else [traj.time[0], 0.5 * traj.time[-1], traj.time[-1]]
        panels = [(runs[0], t) for t in times]
    else:
        panels = [(run, times[0] if times else None) for run in runs]
    fig, axes = new_figure((1.15 * len(panels) + 0.1, 1.35), 1, len(panels))
    axes = np.atleast_1d(axes)
    for i, (ax, (run, t)) in enumerate(zip(axes, panels)):
        plot_snapshot(run, t, ax)
        if titles is not None:
            ax.set_title(titles[i], fontsize=7)
        elif len(runs) > 1:
            ax.set_title(f"N = {run.count}", fontsize=7)
    return fig


# --------------------------------------------------------------------------- beds
def is_bed_results(results: pd.DataFrame) -> bool:
    """Whether a results table holds beds (runs with a form of motion)."""
    if "form_of_motion" not in results:
        return False
    forms = results["form_of_motion"].dropna().astype(str)
    return bool(forms.isin(list(FORM_STYLES)).any())


def plot_bed_forms(results: pd.DataFrame, ax=None, *, fill_column: str | None = None, mellmann: bool = True):
    """The bed behaviour diagram: the form of motion of each run over the Froude number and the fill.

    ``results`` needs ``froude``, ``form_of_motion`` and a fill column (``particles.fill`` of a
    grid, ``fill`` of a critical_omega sweep; found if not given).  Failed runs are crosses.
    ``mellmann`` shades the Froude ranges of Mellmann (2001) above the plot, one band per form.
    """
    ax = _axes(ax, (COLUMN_WIDTH_IN, 2.8))
    if fill_column is None:
        fill_column = next((c for c in ("particles.fill", "fill") if c in results), None)
    if fill_column is None or "froude" not in results:
        raise PlotError("a bed diagram needs the froude column and a fill column (particles.fill or fill)")
    froude = pd.to_numeric(results["froude"], errors="coerce")
    fill = pd.to_numeric(results[fill_column], errors="coerce")
    forms = results["form_of_motion"].fillna("").astype(str)
    for form, style in FORM_STYLES.items():
        keep = (forms == form).to_numpy()
        if keep.any():
            ax.plot(froude[keep], fill[keep], ls="none", ms=4.0, mfc="white", mew=0.9, mec=style["color"],
                    marker=style["marker"], label=form, zorder=3)
    failed = (results["status"] != "ok").to_numpy() if "status" in results else np.zeros(len(results), bool)
    if failed.any():
        ax.plot(froude[failed], fill[failed], ls="none", marker="x", color="k", ms=4, label="failed", zorder=3)
    ax.set_xscale("log")
    finite = froude[np.isfinite(froude) & (froude > 0)]
    low, high = (float(finite.min()) / 2, float(finite.max()) * 2) if finite.size else (1e-4, 10.0)
    if mellmann:
        for row, (form, (start, stop)) in enumerate(MELLMANN_FROUDE.items()):
            y0 = 1.0 + 0.035 * row
            ax.plot([max(start, low), min(stop, high)], [y0, y0], transform=ax.get_xaxis_transform(),
                    color=FORM_STYLES[form]["color"], lw=2.2, solid_capstyle="butt", clip_on=False)
        ax.text(1.0, 1.0, " Mellmann (2001)", transform=ax.transAxes, fontsize=5.5, va="bottom", ha="left")
    ax.set_xlim(low, high)
    ax.set_xlabel(label("froude"))
    ax.set_ylabel(label("fill"))
    ax.legend(fontsize=6, loc="best", handletextpad=0.3, borderaxespad=0.3)
    return ax


def plot_bed_speeds(run: RunData, time: float | None = None, ax=None, *, colorbar: bool = True):
    """A snapshot of a bed at ``time`` [s] (default: the last stored sample), each particle
    coloured by its speed |v| / (Omega D/2), the wall's speed."""
    from matplotlib.collections import PatchCollection
    from matplotlib.patches import Circle

    traj = run.require_trajectory()
    ax = _axes(ax, (2.4, 2.2))
    index = nearest_sample(traj, [traj.time[-1] if time is None else time])[0]
    wall = run.drum_radius
    ax.add_patch(Circle((0, 0), wall, fill=False, lw=1.4, color="k"))
    speed = np.hypot(traj.velocity[index, :, 0], traj.velocity[index, :, 1])
    scale = abs(run.omega) * wall if run.omega else 1.0
    discs = PatchCollection([Circle((float(x), float(y)), float(r))
                             for (x, y), r in zip(traj.position[index], run.particle_radii)],
                            cmap="viridis", lw=0.1, edgecolor="k")
    discs.set_array(speed / scale)
    discs.set_clim(0.0, max(1.0, float(np.percentile(speed / scale, 99))))
    ax.add_collection(discs)
    draw_lifters(ax, run, float(traj.drum_angle[index]))
    lim = 1.05 * wall
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_title(f"t = {float(traj.time[index]):.2f} s, $\\Omega$ = {run.omega:g} rad/s, N = {run.count}", fontsize=6.5)
    if colorbar:
        bar = ax.figure.colorbar(discs, ax=ax, fraction=0.045, pad=0.02)
        bar.set_label("$|v| / (\\Omega D/2)$", fontsize=6.5)
        bar.ax.tick_params(labelsize=6)
    return ax


def plot_charge(run: RunData, time: float | None = None, ax=None):
    """A bed's snapshot (:func:`plot_bed_speeds`) with its toe and shoulder marked: the run's
    ``toe_angle_deg`` and ``shoulder_angle_deg`` (drumsweep.mill: where the charge meets and leaves the
    shell over the observation window), as rays from the axis, labelled in drumsweep's convention (phi from
    the downward vertical, positive in the turning direction) and in Morrell's (counter-clockwise from 3
    o'clock)."""
    from .mill import morrell_angle

    ax = plot_bed_speeds(run, time, ax, colorbar=False)
    wall = run.drum_radius
    direction = 1.0 if run.omega >= 0 else -1.0
    for name, column, colour in (("toe", "toe_angle_deg", "#c0392b"), ("shoulder", "shoulder_angle_deg", "#2471a3")):
        phi = float(run.outcome.get(column, math.nan))
        if math.isnan(phi):
            continue
        a = math.radians(direction * phi)
        ax.plot([0.0, 1.08 * wall * math.sin(a)], [0.0, -1.08 * wall * math.cos(a)], color=colour, lw=1.0, ls="--")
        ax.text(1.12 * wall * math.sin(a), -1.12 * wall * math.cos(a),
                f"{name}\n$\\varphi$ = {phi:.0f}°\n({morrell_angle(phi):.0f}° M.)", color=colour, fontsize=5.5,
                ha="left" if math.sin(a) >= 0 else "right", va="center")
    lim = 1.45 * wall
    ax.set_xlim(-lim, lim)
    ax.set_ylim(-lim, lim)
    return ax


def plot_power_curve(results: pd.DataFrame, ax=None, *, fill_column: str = "fill", drum_radius: float | None = None,
                     particle_diameter: float | None = None, particle_mass: float | None = None,
                     gravity: float = 9.81):
    """The power draw ``power_w`` against ``fraction_of_critical``, one line per fill (``fill_column``), and,
    given the drum's radius [m] and a particle's diameter [m] and mass [kg], the rigid flat-bed torque-arm
    estimate of each run, Omega M g x_c with x_c the segment's centroid arm times sin of the run's
    ``dynamic_angle_deg`` (``mill.flat_bed_torque``; dashed)."""
    from .mill import flat_bed_torque

    ax = _axes(ax, (3.2, 2.3))
    estimated = drum_radius is not None and particle_diameter is not None and particle_mass is not None
    frame = results.copy()
    for column in ("fraction_of_critical", "power_w", fill_column):
        frame[column] = pd.to_numeric(frame[column], errors="coerce")
    for i, (fill, rows) in enumerate(frame.groupby(fill_column)):
        rows = rows.sort_values("fraction_of_critical")
        colour = f"C{i}"
        ax.plot(rows["fraction_of_critical"], rows["power_w"], "o-", color=colour, ms=2.5, lw=0.9,
                label=f"J = {fill:g}")
        if estimated and "dynamic_angle_deg" in rows:
            centre = drum_radius - 0.5 * particle_diameter
            omega = rows["fraction_of_critical"].to_numpy(float) * math.sqrt(gravity / centre)
            estimate = [w * flat_bed_torque(float(fill), drum_radius, particle_mass * float(n), gravity,
                                            math.radians(float(angle))) if np.isfinite(angle) else math.nan
                        for w, n, angle in zip(omega, rows["count"], pd.to_numeric(rows["dynamic_angle_deg"],
                                                                                   errors="coerce"))]
            ax.plot(rows["fraction_of_critical"], estimate, ls="--", color=colour, lw=0.8)
    if estimated:
        ax.plot([], [], ls="--", color="0.4", lw=0.8, label="rigid flat bed")
    ax.set_xlabel("fraction of critical speed $\\Omega / \\sqrt{g/R}$")
    ax.set_ylabel("power draw (W)")
    ax.set_ylim(bottom=0.0)
    ax.legend(fontsize=6, loc="best", handlelength=1.6)
    return ax


def plot_critical_omega_lifters(summary: pd.DataFrame, ax=None, *, drum_diameter: float = 0.10,
                                particle_diameter: float = 0.01, gravity: float = 9.81, fit: bool = True,
                                first_colour: int = 0):
    """Omega_c of a critical_omega summary with a lifter height axis as a fraction of the critical speed
    sqrt(g/R) against the lifter height in % of D, one line per (mu_w, fill) (colours from C``first_colour``),
    and, with ``fit``, the empirical fit for a 1-m model mill (``mill.empirical_critical_fraction``) at each
    fill (dotted; a summary without fills: at 30 %)."""
    from .mill import empirical_critical_fraction

    ax = _axes(ax)
    critical = math.sqrt(gravity / (0.5 * (drum_diameter - particle_diameter)))
    frame = summary.copy()
    for column in ("lifter_height", "omega_c", "wall_friction", *(("fill",) if "fill" in frame else ())):
        frame[column] = pd.to_numeric(frame[column], errors="coerce")
    keys = ["wall_friction", "fill"] if "fill" in frame else ["wall_friction"]
    fills = set()
    for i, (key, rows) in enumerate(frame.groupby(keys)):
        key = key if isinstance(key, tuple) else (key,)
        rows = rows.sort_values("lifter_height")
        label = f"$\\mu_w$ = {key[0]:g}" + (f", J = {key[1]:g}" if len(key) > 1 else ", one particle")
        ax.plot(100.0 * rows["lifter_height"] / drum_diameter, rows["omega_c"] / critical, "o-",
                color=f"C{first_colour + i}", ms=3, lw=0.9, label=label)
        if fit:
            fills.add(key[1] if len(key) > 1 else 0.3)
    heights = np.linspace(0.0, float(frame["lifter_height"].max()), 50)
    for fill in sorted(fills):
        ax.plot(100.0 * heights / drum_diameter, [empirical_critical_fraction(fill, h, drum_diameter) for h in heights],
                ls=":", color="0.35", lw=0.9, label=f"empirical fit (1-m mill), J = {fill:g}")
    ax.axhline(1.0, color="0.6", lw=0.6)
    ax.set_xlabel("lifter height (% of D)")
    ax.set_ylabel("$\\Omega_c / \\sqrt{g/R}$")
    ax.legend(fontsize=5.5, loc="best")
    return ax


def plot_critical_omega_fill(summary: pd.DataFrame, ax=None, *, exponent: float = -0.25):
    """Omega_c over the filling degree of a bed critical_omega summary, one line per mu_w, with
    the (1 - fill)^exponent scaling (Juarez, Chen & Lueptow 2011: -1/4) through the
    lowest fill's point."""
    ax = _axes(ax)
    frictions = sorted(pd.to_numeric(summary["wall_friction"], errors="coerce").dropna().unique())
    for i, mu in enumerate(frictions):
        rows = summary[np.isclose(pd.to_numeric(summary["wall_friction"], errors="coerce"), mu)].sort_values("fill")
        fill = rows["fill"].to_numpy(float)
        omega_c = rows["omega_c"].to_numpy(float)
        style = SERIES_STYLES[i % len(SERIES_STYLES)]
        low = rows["omega_low"].to_numpy(float) if "omega_low" in rows else omega_c
        below = np.clip(np.nan_to_num(omega_c - low, nan=0.0), 0, None)
        ax.errorbar(fill, omega_c, yerr=[below, np.zeros_like(below)], ls="-", lw=0.8, ms=3.5, capsize=1.2,
                    elinewidth=0.6, label=f"$\\mu_w$ = {mu:g}", **style)
        found = np.isfinite(omega_c)
        if found.any():
            f0, w0 = fill[found][0], omega_c[found][0]
            grid = np.linspace(fill.min(), fill.max(), 100)
            ax.plot(grid, w0 * ((1 - grid) / (1 - f0)) ** exponent, color=style["color"], ls=":", lw=0.8,
                    label=f"$(1 - f)^{{{exponent:g}}}$" if i == 0 else None)
    ax.set_xlabel(label("fill"))
    ax.set_ylabel("$\\Omega_c$ (rad/s), whole bed")
    ax.legend(fontsize=6)
    return ax


def plot_bed_riding(series: dict, ax=None, *, color: str = "C0", label: str | None = None, lw: float = 0.7,
                    level: float | None = None, marks: bool = True):
    """A ramping bed's riding series (``bed.RidingRecorder.series``, or ``store.read_riding_series``):
    the fraction riding with the wall against Omega at each window's middle, the points of a
    rising branch solid, of a falling one dashed; ``marks`` the onset (triangle up) and the loss
    (triangle down) that ``bed.riding_thresholds`` reads at ``level`` (default
    ``bed.CENTRIFUGED_FRACTION``, drawn as a dotted line)."""
    from .bed import CENTRIFUGED_FRACTION, riding_thresholds

    ax = _axes(ax)
    level = CENTRIFUGED_FRACTION if level is None else level
    omega = np.asarray(series["omega"], dtype=float)
    fraction = np.asarray(series["fraction"], dtype=float)
    change = np.asarray(series["omega_change"], dtype=float)
    for branch, ls in ((change > 0, "-"), (change < 0, "--")):
        if branch.any():
            ax.plot(np.where(branch, omega, np.nan), fraction, color=color, ls=ls, lw=lw, label=label)
            label = None
    if marks:
        up, down = riding_thresholds(series, level)
        for value, marker in ((up, "^"), (down, "v")):
            if math.isfinite(value):
                ax.plot([value], [level], marker=marker, color=color, ms=3.5, ls="none", mfc="white", mew=0.8)
    ax.axhline(level, color="0.6", lw=0.5, ls=":")
    ax.set_xlabel("$\\Omega$ at the window's middle (rad/s)")
    ax.set_ylabel("riding with the wall")
    ax.set_ylim(-0.03, 1.05)
    return ax


# --------------------------------------------------------------------------- figure sets
def make_run_figures(run: RunData | str | Path, figdir: str | Path, fmt: str = "png",
                     times: Sequence[float] | None = None, stem: str | None = None) -> list[Path]:
    """The per-run set of one run file: angle(t), phase space (plain and /Omega), snapshots."""
    run = run if isinstance(run, RunData) else load_run(run)
    run.require_trajectory()
    figdir = Path(figdir)
    stem = stem or f"run_{run.run_id}"
    written = []
    with paper_style():
        fig, ax = new_figure()
        plot_angle(run, ax)
        written.append(save(fig, figdir / f"{stem}_angle.{fmt}"))
        fig, (top, bottom) = new_figure((COLUMN_WIDTH_IN, 4.4), 2, 1)
        plot_phase_space(run, top)
        plot_phase_space(run, bottom, normalized=True)
        bottom.set_title("")
        written.append(save(fig, figdir / f"{stem}_phase_space.{fmt}"))
        fig = snapshot_figure(run, times)
        fig.suptitle(run.label, fontsize=7)
        written.append(save(fig, figdir / f"{stem}_snapshots.{fmt}"))
    return written


def make_figures(data: SweepData, figdir: str | Path, fmt: str = "png", column: str | None = None,
                 run_limit: int = 4, times: Sequence[float] | None = None) -> list[Path]:
    """Write the figures that fit the sweep in ``figdir``; returns the paths written.

    critical_omega: ``regime_map`` (with a fill axis: ``critical_omega_fill`` and the beds'
    figures); critical_n: ``critical_n`` and ``critical_n_fractions``; hysteresis: the
    thresholds and loops; grid: ``grid_<column>`` and, for at most 8 runs with trajectories,
    overlays of angle(t), phase space and snapshots (a bed grid without ``column``: the beds'
    figures); every kind: the per-run set of a few representative runs
    (:func:`drumsweep.analysis.representative_runs`).
    """
    if fmt not in FORMATS:
        raise PlotInputError(f"unknown format {fmt!r}: use one of {', '.join(FORMATS)}")
    figdir = Path(figdir)
    if data.kind in ("critical_omega", "critical_n", "hysteresis") and data.summary is None:
        raise PlotError(f"{data.root}: summary.csv is missing; rerun the sweep to write it")
    if data.kind == "grid" and not (is_bed_results(data.results) and column is None):
        column = column or default_grid_column(data.results)
        _numeric_column(data.results, column)  # an unknown --column is bad input even without a map
    paths = [data.run_path(run_id) for run_id in representative_runs(data, run_limit)]
    with paper_style():
        if data.kind == "critical_omega":
            written = _critical_omega_figures(data, figdir, fmt)
        elif data.kind == "critical_n":
            written = _critical_n_figures(data, figdir, fmt)
        elif data.kind == "hysteresis":
            written = _hysteresis_figures(data, figdir, fmt)
        elif data.kind == "grid":
            written = _grid_figures(data, figdir, fmt, column, times)
        else:
            written = []
        for path in paths:
            written.extend(make_run_figures(path, figdir, fmt, times))
    return written


def _critical_omega_figures(data: SweepData, figdir: Path, fmt: str) -> list[Path]:
    """``regime_map``; for beds (a fill axis) ``critical_omega_fill`` and the beds' figures; with a lifter
    height axis ``critical_omega_lifters``."""
    if "lifter_height" in data.summary:
        fig, ax = new_figure()
        plot_critical_omega_lifters(data.summary, ax, **data.geometry)
        return [save(fig, figdir / f"critical_omega_lifters.{fmt}")]
    if "fill" in data.summary:
        fig, ax = new_figure()
        plot_critical_omega_fill(data.summary, ax)
        return [save(fig, figdir / f"critical_omega_fill.{fmt}"), *_bed_figures(data, figdir, fmt)]
    omega_max = ((data.config.get("sweep") or {}).get("omega") or {}).get("max")
    fig, ax = new_figure((COLUMN_WIDTH_IN, 2.7))
    plot_regime_map(data.summary, ax, omega_max=omega_max, **data.geometry)
    return [save(fig, figdir / f"regime_map.{fmt}")]


def _critical_n_figures(data: SweepData, figdir: Path, fmt: str) -> list[Path]:
    """``critical_n`` (N_c against mu_w) and ``critical_n_fractions`` (the fraction per N)."""
    geometry = data.geometry
    count = ((data.config.get("sweep") or {}).get("count") or {}).get("max")
    if count is None:
        count = analytic.ring_capacity(geometry["drum_diameter"], geometry["particle_diameter"])
    fig, ax = new_figure((COLUMN_WIDTH_IN, 2.7))
    plot_critical_n(data.summary, ax, count_max=int(count), drum_diameter=geometry["drum_diameter"],
                    particle_diameter=geometry["particle_diameter"])
    written = [save(fig, figdir / f"critical_n.{fmt}")]
    frictions = sorted(data.summary["friction"].dropna().unique())
    if "fractions" in data.summary and frictions:
        fig, axes = new_figure((min(2.3 * len(frictions) + 0.6, 7.0), 2.3), 1, len(frictions), sharey=True)
        success = data.config["sweep"]["success_fraction"]  # the resolved config has every key
        for ax, mu in zip(np.atleast_1d(axes), frictions):
            plot_count_fractions(data.summary, mu, ax, colorbar=(mu == frictions[-1]), success_fraction=success)
        written.append(save(fig, figdir / f"critical_n_fractions.{fmt}"))
    return written


def _grid_figures(data: SweepData, figdir: Path, fmt: str, column: str | None,
                  times: Sequence[float] | None) -> list[Path]:
    """A bed grid without ``column``: the beds' figures; else ``grid_<column>`` and the overlays."""
    if is_bed_results(data.results) and column is None:
        return _bed_figures(data, figdir, fmt)
    written = []
    if grid_axes(data.results, data.parameter_columns):  # a one-point grid has no map, only runs
        fig, ax = new_figure()
        plot_grid(data.results, column, ax, parameters=data.parameter_columns, scene=data.config.get("scene"))
        written.append(save(fig, figdir / f"grid_{column}.{fmt}"))
    return written + _grid_overlays(data, figdir, fmt, times)


def _bed_figures(data: SweepData, figdir: Path, fmt: str) -> list[Path]:
    """``bed_forms`` (the behaviour diagram over Froude number and fill) and ``bed_speeds``
    (snapshots coloured by speed) of up to four runs with trajectories, one per form of motion."""
    written = []
    results = data.results
    if any(c in results for c in ("particles.fill", "fill")):
        fig, ax = new_figure((COLUMN_WIDTH_IN, 2.8))
        plot_bed_forms(results, ax)
        written.append(save(fig, figdir / f"bed_forms.{fmt}"))
    ids = set(runs_with_trajectories(data))
    picked = []
    for form in FORM_STYLES:
        rows = results[(results["form_of_motion"].astype(str) == form) & results["run_id"].astype(str).isin(ids)]
        if len(rows):
            picked.append(str(rows["run_id"].iloc[len(rows) // 2]))
    if picked:
        picked = picked[:4]
        fig, axes = new_figure((2.0 * len(picked) + 0.3, 2.0), 1, len(picked))
        by_id = results.set_index(results["run_id"].astype(str))
        for ax, run_id in zip(np.atleast_1d(axes), picked):
            plot_bed_speeds(load_run(data.run_path(run_id)), ax=ax)
            ax.set_title(f"{by_id.loc[run_id, 'form_of_motion']}, Fr = {float(by_id.loc[run_id, 'froude']):.2g}",
                         fontsize=6.5)
        written.append(save(fig, figdir / f"bed_speeds.{fmt}"))
    return written


def _hysteresis_figures(data: SweepData, figdir: Path, fmt: str) -> list[Path]:
    """``hysteresis_thresholds`` from summary.csv; ``hysteresis_loop_mu<mu_w>`` per mu_w whose runs
    stored a trajectory."""
    omega = (data.config.get("sweep") or {}).get("omega") or {}
    omega_max = omega.get("max")
    written = []
    fig, ax = new_figure((COLUMN_WIDTH_IN, 2.7))
    plot_hysteresis_thresholds(data.summary, ax, omega_max=omega_max)
    written.append(save(fig, figdir / f"hysteresis_thresholds.{fmt}"))
    results = data.results
    if not {"wall_friction", "rate", "run_id"} <= set(results):
        return written
    if "status" in results:
        results = results[results["status"] == "ok"]
    for mu in sorted(results["wall_friction"].dropna().unique()):
        rows = results[np.isclose(results["wall_friction"], mu)].sort_values("rate", ascending=False)
        ids = [str(i) for i in rows["run_id"] if has_trajectory(data.run_path(str(i)))]
        if not ids:
            continue
        runs = [load_run(data.run_path(i)) for i in ids]
        by_id = rows.set_index("run_id")
        labels = [value_label("rate", float(by_id.loc[r.run_id, "rate"])) for r in runs]
        fig, ax = new_figure((COLUMN_WIDTH_IN, 2.7))
        plot_hysteresis_loop(runs, ax, labels=labels)
        ax.set_title(f"$\\mu_w$ = {mu:g}, $N$ = {runs[0].count}" + (" rotating" if runs[0].rotating else ""),
                     fontsize=7)
        written.append(save(fig, figdir / f"hysteresis_loop_mu{mu:g}.{fmt}"))
    return written


def _grid_overlays(data: SweepData, figdir: Path, fmt: str, times: Sequence[float] | None) -> list[Path]:
    ids = runs_with_trajectories(data)
    if len(ids) < 2:
        return []
    runs = [load_run(data.run_path(i)) for i in ids]
    axes = grid_axes(data.results, data.parameter_columns)
    by_id = data.results.set_index("run_id")

    def text(run):
        return ", ".join(value_label(a, by_id.loc[run.run_id, a]) for a in axes) if axes else run.run_id

    labels = [text(r) for r in runs]
    written = []
    fig, ax = new_figure()
    for i, run in enumerate(runs):
        traj = run.require_trajectory()
        ax.plot(traj.time, np.degrees(traj.mean_phi), color=LINE_COLOURS[i % len(LINE_COLOURS)],
                ls=LINE_STYLES[i % len(LINE_STYLES)], lw=0.8, label=labels[i])
    ax.set_xlabel("$t$ (s)")
    ax.set_ylabel("$\\langle\\varphi\\rangle$ (deg)")
    ax.legend(fontsize=6)
    written.append(save(fig, figdir / f"overlay_angle.{fmt}"))
    fig, (top, bottom) = new_figure((COLUMN_WIDTH_IN, 4.4), 2, 1)
    plot_phase_space(runs, top, labels=labels)
    plot_phase_space(runs, bottom, normalized=True, labels=labels, legend=False)
    written.append(save(fig, figdir / f"overlay_phase_space.{fmt}"))
    if any(r.count > 1 for r in runs):
        fig = snapshot_figure(runs, times, titles=labels)
        written.append(save(fig, figdir / f"overlay_snapshots.{fmt}"))
    return written


# --------------------------------------------------------------------------- calibration
def plot_calibration_fit(fit: pd.DataFrame, ax=None, *, keys: Sequence[str] = (), observe: str = "observed",
                         uncertainty: str | None = None):
    """Target (filled dots, with +-1/sqrt(weight) bars when the weights are 1/sigma^2) against
    the best fit (open circles) over the first key column with more than one value; further
    keys are separate series.  Missing simulated points are left out of the fit markers.

    ``fit`` is fit.csv of a calibration folder: the key columns, observed, weight, simulated.
    """
    ax = _axes(ax)
    varying = [k for k in keys if k in fit and fit[k].nunique() > 1]
    x_key = varying[0] if varying else None
    groups = [((), fit)] if len(varying) < 2 else list(fit.groupby(varying[1:], sort=True))
    for i, (group, rows) in enumerate(groups):
        style = SERIES_STYLES[i % len(SERIES_STYLES)]
        rows = rows.sort_values(x_key) if x_key else rows
        x = rows[x_key].to_numpy(float) if x_key else np.arange(1, len(rows) + 1, dtype=float)
        values = np.atleast_1d(group)
        name = "" if not group else ", ".join(value_label(k, v) for k, v in zip(varying[1:], values, strict=True))
        errors = None
        if uncertainty is not None and uncertainty != "weight" and "weight" in rows:
            errors = 1.0 / np.sqrt(rows["weight"].to_numpy(float))
        ax.errorbar(x, rows["observed"].to_numpy(float), yerr=errors, ls="none", marker="o", ms=3.5,
                    color=style["color"], mfc=style["color"], elinewidth=0.6, capsize=1.5,
                    label=f"target{' ' + name if name else ''}")
        ax.plot(x, rows["simulated"].to_numpy(float), ls="-", lw=0.8, marker="o", mfc="white", ms=4.2,
                color=style["color"], label=f"best fit{' ' + name if name else ''}")
    ax.set_xlabel(label(x_key) if x_key else "target point")
    ax.set_ylabel(label(observe))
    ax.legend()
    return ax


def plot_loss_history(table: pd.DataFrame, ax=None):
    """The loss of every evaluation (dots; uncertainty probes as crosses) and the best loss so
    far (line) against the evaluation number; a log axis when every loss is positive."""
    ax = _axes(ax)
    if table.empty:
        raise PlotError("calibration.csv has no evaluations yet")
    index = table["evaluation"].to_numpy(int)
    loss = table["loss"].to_numpy(float)
    search = (table["purpose"] == "search").to_numpy()
    ax.plot(index[search], loss[search], ls="none", marker="o", mfc="white", color="#1f4e9c", label="evaluation")
    if (~search).any():
        ax.plot(index[~search], loss[~search], ls="none", marker="x", color="#c0392b",
                label="uncertainty probe")
    best = np.minimum.accumulate(np.where(search, loss, np.inf))
    ax.step(index[np.isfinite(best)], best[np.isfinite(best)], where="post", color="k", lw=0.8, label="best so far")
    if np.all(loss > 0):
        ax.set_yscale("log")
    ax.set_xlabel("evaluation")
    ax.set_ylabel("loss $\\sum_i w_i (s_i - y_i)^2$")
    ax.legend()
    return ax


def make_calibration_figures(outdir: str | Path, figdir: str | Path, fmt: str = "png") -> list[Path]:
    """``calibration_fit`` (target against the best fit) and ``calibration_loss`` (the loss
    history) of a calibration folder; the fit figure only once the calibration has finished."""
    from .calibrate import load_calibration

    if fmt not in FORMATS:
        raise PlotInputError(f"unknown format {fmt!r}: use one of {', '.join(FORMATS)}")
    data = load_calibration(outdir)
    figdir = Path(figdir)
    written = []
    uncertainty = ((data.record.get("config") or {}).get("calibrate") or {}).get("uncertainty")
    with paper_style():
        if data.fit is not None:
            fig, ax = new_figure()
            plot_calibration_fit(data.fit, ax, keys=data.keys, observe=data.observe, uncertainty=uncertainty)
            best = data.record.get("best") or {}
            errors = (data.record.get("uncertainty") or {}).get("standard_error") or {}
            ax.set_title("; ".join(f"{label(k)} = {v:.4g}" + (f" $\\pm$ {errors[k]:.2g}"
                                                             if isinstance(errors.get(k), float)
                                                             and math.isfinite(errors[k]) else "")
                                   if isinstance(v, float) else f"{label(k)} = {v}" for k, v in best.items()),
                         fontsize=7)
            written.append(save(fig, figdir / f"calibration_fit.{fmt}"))
        fig, ax = new_figure()
        plot_loss_history(data.table, ax)
        written.append(save(fig, figdir / f"calibration_loss.{fmt}"))
    return written
