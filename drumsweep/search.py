"""Sweep search: which runs a config needs, round by round, and what their outcomes mean.

Contract: bookkeeping only.  Nothing here runs a simulation or writes a file.  A search hands
out :class:`PlannedRun` s (swept parameters and a resolved scene), takes their outcomes back
(``record``) and turns them into summary rows; :func:`plan` builds the search of a config,
:func:`trajectory_stride` and :func:`sweep_record` say what goes into the run files and
sweep.yaml.  ``drumsweep.sweep`` runs a search; this module never imports it.

A search proceeds in *rounds*: a round is a list of planned runs that do not depend on each
other; the next round depends on the outcomes of the previous ones.  A config without a
``sweep`` block is one round of its one scene; the four sweep kinds:

* ``grid``: one round, the cartesian product of the axes (``GridSweep.axes()``, dotted scene
  keys -> values), each point ``config.scene_with(scene, point)`` resolved.
* ``critical_omega``: per wall friction mu_w the base scene with ``particles.count = 1`` and
  ``particles.rotating = false`` (overridden, and recorded in sweep.yaml), ``drum.omega``
  varied.  Round 1 is the coarse scan, ``omega.coarse_points`` values evenly spaced over
  [omega.min, omega.max], for every mu_w at once.  If the coarse scan of a mu_w has a
  centrifugal point at index i > 0, its lowest bracket [coarse[i-1], coarse[i]] is bisected,
  one midpoint per mu_w per round, until the bracket is no wider than ``omega.tolerance``;
  Omega_c is the upper end of the final bracket.  Regime (paper Fig. 3a): I if no run up to
  omega.max is centrifugal (Omega_c = nan), III if the run at Omega_c is centrifugal within its
  first drum revolution (run regime "III"), II otherwise.  With a ``fill`` axis the runs are
  beds instead: the scene's particles (as configured, rotating or not) with
  ``particles.fill`` set per fill (N follows, reported as ``count``), one curve per
  (mu_w, fill); a run counts as centrifugal when the whole bed centrifuges (form of motion
  ``centrifuging``: ``bed.CENTRIFUGED_FRACTION`` of the particles ride with the wall; or at
  least ``sweep.min_centrifuged_fraction`` of them, 1 for every particle), and the
  summary adds ``fill``, ``count`` and ``froude_c`` = Omega_c^2 (D/2) / g (regime: I if nothing
  up to omega.max centrifuges, else empty).  If already omega.min is
  centrifugal, Omega_c = omega.min with no lower bracket end (omega_low = nan).  Any
  evaluated Omega above Omega_c whose run was not centrifugal is reported (``non_monotone``):
  bisection assumes one transition inside the bracket and finds one of them if there are
  several.
* ``critical_n``: per (friction mu, wall friction mu_w) the base scene with
  ``contact.friction``, ``contact.wall_friction``, ``particles.count`` = N and ``seed``
  varied.  Per N evaluated, k runs end in state centrifugal and u are undecided or failed
  (neither state may be counted) out of n; the point fraction is k / (n - u) and its 95 %
  interval runs from the Wilson low of (k, n) to the Wilson high of (k + u, n)
  (:class:`drumsweep.stats.Tally`).  Three smallest N in [count.min, count.max] are
  searched (count.max defaults to ``analytic.ring_capacity(D, d)``): N_c, where the point
  fraction reaches ``success_fraction``; n_c_low, where the interval's upper bound does;
  n_c_high, where its lower bound does; none (NA) if not even count.max gets there.  Round 1
  evaluates N = count.max; then one bracket per quantity is bisected over
  (count.min - 1, count.max], assuming each crosses once.  Every settled N narrows every
  bracket it lies inside, and each round every open bracket without a running N inside
  proposes its midpoint.  Seeds: a list runs every seed at every N; ``{start, max}`` runs
  seeds 1..start, then ``start`` more at a time (fewer at the end) at an N whose interval
  still straddles success_fraction, up to 1..max; an N is settled once its seeds are final.
  All runs of a round are independent and all curves advance together.
* ``hysteresis``: per (wall friction mu_w, ramp rate) one run of the base scene (its particles
  as configured) whose drum ramps from omega.min up to omega.max at the rate and straight back
  down (``order: up_down``; ``down_up`` starts at omega.max and goes down first):
  drum.omega_start, drum.omega, drum.spin_up_time = drum.spin_down_time = (max - min)/rate
  and time.end = 2 (max - min)/rate + ``HYSTERESIS_TAIL_S`` are set per rate, and
  outcome.early_stop = false, outcome.max_end_factor = 1, so that no run ends before its ramp
  is done or goes on after it (all recorded in sweep.yaml).  One round.  The summary holds
  each run's ``omega_up_rad_s`` and ``omega_down_rad_s`` (``drumsweep.hysteresis``) and the
  contact-over-the-top bound ``analytic.omega_contact_over_top`` for one non-rotating
  particle (NaN for other scenes).

Runs are identified by ``ResolvedScene.run_id`` (a hash of the resolved physics).  A search
that is given the outcomes it asked for takes the same path every time, so a resumed sweep
(its outcomes read back from the run files) plans the same runs as the first time.
"""
from __future__ import annotations

import functools
import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import pandas as pd

from . import analytic, store
from .bed import CENTRIFUGED_FRACTION, is_bed
from .config import (
    Config,
    ConfigError,
    CriticalNSweep,
    CriticalOmegaSweep,
    GridSweep,
    HysteresisSweep,
    Scene,
    SeedPlan,
    dotted_get,
    linspace,
    scene_with,
    value_list,
)
from .protocol import SPIN_DOWN_FACTOR, Drive, FixedRate, RateSeries, intervals_overlap
from .result import BED_OUTCOMES, MAIN_OUTCOMES, format_number
from .scene import MODEL_VERSION, ResolvedScene, resolve
from .stats import CONFIDENCE, Tally

#: Stored trajectory interval in sweeps when ``output.trajectory_interval`` is null [s].
SWEEP_TRAJECTORY_INTERVAL = 0.05
#: Simulated time after the ramp of a hysteresis run, at the final Omega [s].
HYSTERESIS_TAIL_S = 0.5



@dataclass(frozen=True)
class PlannedRun:
    """One run of a sweep: its swept parameters (results.csv columns) and its resolved scene."""

    params: dict[str, Any]
    scene: ResolvedScene
    run_id: str = field(init=False)  # computed once: a search asks for it many times

    def __post_init__(self) -> None:
        object.__setattr__(self, "run_id", self.scene.run_id)


def _centrifugal(outcome: dict[str, Any]) -> bool:
    return outcome.get("status") == "ok" and bool(outcome.get("centrifugal"))


def _bed_centrifugal(outcome: dict[str, Any], min_fraction: float) -> bool:
    """A bed is centrifugal when the whole bed is: at least ``min_fraction`` of it rides with the
    wall (``bed.CENTRIFUGED_FRACTION``, the form of motion's threshold, unless the sweep sets one)."""
    fraction = outcome.get("centrifuged_fraction", math.nan)
    return outcome.get("status") == "ok" and fraction is not None and fraction >= min_fraction


def _bed_params(scene: ResolvedScene) -> dict[str, Any]:
    """{"count": N} for a bed (results.csv reports the N a fill gave), else nothing."""
    return {"count": scene.count} if scene.fill is not None else {}


def _summary_outcomes(scene: ResolvedScene) -> tuple[str, ...]:
    """The outcome columns a summary repeats for a run: ``MAIN_OUTCOMES``, and ``BED_OUTCOMES`` for a bed."""
    return MAIN_OUTCOMES + BED_OUTCOMES if is_bed(scene) else MAIN_OUTCOMES


def _changed(scene: Scene, changes: dict[str, Any], what: str) -> Scene:
    try:
        return scene_with(scene, changes)
    except ValueError as err:
        raise ConfigError(f"{what}: {err}") from None


# =========================================================================== searches
class Search:
    """A sweep as rounds of runs.  Subclasses fill in the plan and the summary.

    ``next_round()`` returns the runs still needed (all earlier outcomes recorded with
    ``record``); an empty list means the search is finished.  Nothing here runs or writes.
    """

    kind = "scene"
    parameter_columns: tuple[str, ...] = ()
    #: scene keys the sweep sets for every run, whatever the config says (recorded in sweep.yaml)
    overrides: dict[str, Any] = {}

    def next_round(self) -> list[PlannedRun]:
        raise NotImplementedError

    def record(self, run: PlannedRun, outcome: dict[str, Any]) -> None:
        raise NotImplementedError

    def summary_rows(self) -> list[dict[str, Any]]:
        raise NotImplementedError

    def runs_estimate(self) -> int:
        """Upper bound of the number of runs the search will have needed (shrinks as it goes)."""
        raise NotImplementedError

    def swept_values(self) -> dict[str, Any]:
        """The expanded values of each swept quantity, for sweep.yaml."""
        return {}

    def describe(self) -> list[str]:
        """Lines for ``drumsweep check``: what will be run."""
        return [f"{self.kind}: at most {self.runs_estimate()} runs"]


class SingleSceneSearch(Search):
    """A config without a sweep block: its one scene."""

    kind = "scene"

    def __init__(self, scene: Scene):
        resolved = resolve(scene)
        self.run = PlannedRun(_bed_params(resolved), resolved)
        self.outcome: dict[str, Any] | None = None

    def next_round(self) -> list[PlannedRun]:
        return [] if self.outcome is not None else [self.run]

    def record(self, run: PlannedRun, outcome: dict[str, Any]) -> None:
        self.outcome = outcome

    def runs_estimate(self) -> int:
        return 1

    def summary_rows(self) -> list[dict[str, Any]]:
        if self.outcome is None:
            return []
        return [{"run_id": self.run.run_id, **self.run.params,
                 **{k: self.outcome.get(k) for k in _summary_outcomes(self.run.scene)}}]

    def describe(self) -> list[str]:
        return [f"one scene, run id {self.run.run_id}"]


class GridSearch(Search):
    """``kind: grid``: every point of the cartesian product of the axes, in one round."""

    kind = "grid"

    def __init__(self, scene: Scene, sweep: GridSweep):
        axes = sweep.axes()
        self.parameter_columns = tuple(axes)
        self.axes = axes
        self.runs: list[PlannedRun] = []
        for values in itertools.product(*axes.values()):
            point = dict(zip(axes, values))
            where = ", ".join(f"{key} = {value}" for key, value in point.items())
            changed = _changed(scene, point, f"sweep point {where}")
            # the validated value (a range's 3.0 for an integer key like seed becomes 3)
            params = {key: dotted_get(changed, key) for key in point}
            resolved = resolve(changed)
            self.runs.append(PlannedRun({**params, **_bed_params(resolved)}, resolved))
        self.outcomes: dict[int, dict[str, Any]] = {}
        self._index = {id(run): i for i, run in enumerate(self.runs)}

    def next_round(self) -> list[PlannedRun]:
        return [run for i, run in enumerate(self.runs) if i not in self.outcomes]

    def record(self, run: PlannedRun, outcome: dict[str, Any]) -> None:
        self.outcomes[self._index[id(run)]] = outcome

    def runs_estimate(self) -> int:
        return len({run.run_id for run in self.runs})

    def swept_values(self) -> dict[str, Any]:
        return dict(self.axes)

    def summary_rows(self) -> list[dict[str, Any]]:
        rows = []
        for i, run in enumerate(self.runs):
            outcome = self.outcomes.get(i)
            if outcome is not None:
                rows.append({**run.params, "run_id": run.run_id,
                             **{k: outcome.get(k) for k in _summary_outcomes(run.scene)}})
        return rows

    def describe(self) -> list[str]:
        shape = " x ".join(f"{len(v)} {k}" for k, v in self.axes.items())
        return [f"grid: {shape} = {len(self.runs)} points ({self.runs_estimate()} distinct runs)"]


# --------------------------------------------------------------------------- critical Omega
class OmegaCurve:
    """The Omega_c search of one wall friction: coarse scan, then bisection of the lowest bracket.

    Pure bookkeeping over outcomes (dicts with at least ``status``, ``centrifugal``); the
    caller evaluates ``pending()`` and calls ``record`` for each, then ``advance()``.
    """

    def __init__(self, wall_friction: float, coarse: list[float], tolerance: float, centrifugal=_centrifugal):
        self.wall_friction = wall_friction
        self.centrifugal = centrifugal  # outcome -> whether it counts as centrifugal
        self.coarse = list(coarse)
        self.tolerance = tolerance
        self.outcomes: dict[float, dict[str, Any]] = {}
        self.stage = "coarse"  # coarse -> bisect -> done
        self.low: float | None = None  # highest Omega known not centrifugal below omega_high
        self.high: float | None = None  # lowest Omega known centrifugal (bracket top)
        self._mid: float | None = None

    def pending(self) -> list[float]:
        if self.stage == "coarse":
            return [omega for omega in self.coarse if omega not in self.outcomes]
        if self.stage == "bisect":
            return [self._mid] if self._mid not in self.outcomes else []
        return []

    def record(self, omega: float, outcome: dict[str, Any]) -> None:
        self.outcomes[omega] = outcome

    def advance(self) -> None:
        """Move on once the outcomes of the current stage are all in (idempotent otherwise)."""
        if self.pending():
            return
        if self.stage == "coarse":
            first = next((i for i, om in enumerate(self.coarse) if self.centrifugal(self.outcomes[om])), None)
            if first is None:  # regime I: nothing up to omega.max
                self.low, self.high, self.stage = self.coarse[-1], None, "done"
                return
            if first == 0:  # already omega.min is centrifugal
                self.low, self.high, self.stage = None, self.coarse[0], "done"
                return
            self.low, self.high = self.coarse[first - 1], self.coarse[first]
            self.stage = "bisect"
        elif self.stage == "bisect":
            if self.centrifugal(self.outcomes[self._mid]):
                self.high = self._mid
            else:
                self.low = self._mid
        if self.stage == "bisect":
            if self.high - self.low <= self.tolerance * (1 + 1e-12):
                self.stage, self._mid = "done", None
            else:
                self._mid = round(0.5 * (self.low + self.high), 12)

    @property
    def done(self) -> bool:
        return self.stage == "done"

    @property
    def omega_c(self) -> float:
        return self.high if self.done and self.high is not None else math.nan

    def bisection_rounds_left(self) -> int:
        if self.stage == "coarse":
            spacing = (self.coarse[-1] - self.coarse[0]) / max(1, len(self.coarse) - 1)
            return _halvings(spacing, self.tolerance)
        if self.stage == "bisect":
            return _halvings(self.high - self.low, self.tolerance) - (0 if self._mid not in self.outcomes else 1)
        return 0

    def runs_estimate(self) -> int:
        coarse_left = len(self.pending()) if self.stage == "coarse" else 0
        return len(self.outcomes) + coarse_left + self.bisection_rounds_left()

    def regime(self) -> str:
        if not self.done:
            return ""
        if self.high is None:
            return "I"
        return "III" if self.outcomes[self.high].get("regime") == "III" else "II"

    def non_monotone(self) -> list[float]:
        """Evaluated Omega above Omega_c whose runs were not centrifugal (sorted)."""
        omega_c = self.omega_c
        if math.isnan(omega_c):
            return []
        return sorted(om for om, out in self.outcomes.items() if om > omega_c and not self.centrifugal(out))

    def summary_row(self) -> dict[str, Any]:
        at_c = self.outcomes.get(self.high) if self.done and self.high is not None else None
        failed = sorted(om for om, out in self.outcomes.items() if out.get("status") != "ok")
        notes = []
        if self.done and self.high is not None and self.low is None:
            notes.append("centrifugal already at omega.min")
        if failed:
            notes.append("failed runs (counted as not centrifugal) at Omega "
                         + ";".join(format_number(om, 12) for om in failed))
        if not self.done:
            notes.append(f"incomplete ({self.stage})")
        return {
            "wall_friction": self.wall_friction,
            "omega_c": self.omega_c,
            "omega_low": self.low if self.low is not None and (self.done or self.stage == "bisect") else math.nan,
            "omega_high": self.high if self.high is not None else math.nan,
            "regime": self.regime(),
            "non_monotone": ";".join(format_number(om, 12) for om in self.non_monotone()),
            "t_centrifugal_s": at_c["t_centrifugal_s"] if at_c else math.nan,
            "revolutions_to_centrifugal": at_c["revolutions_to_centrifugal"] if at_c else math.nan,
            "runs": len(self.outcomes),
            "complete": self.done,
            "notes": "; ".join(notes),
        }


def _halvings(width: float, tolerance: float) -> int:
    """Bisection steps that bring a bracket of ``width`` to at most ``tolerance``."""
    if width <= tolerance * (1 + 1e-12):
        return 0
    return math.ceil(math.log2(width / tolerance) - 1e-12)


class CriticalOmegaSearch(Search):
    """``kind: critical_omega`` (see the module docstring): one curve per (protocol, mu_w, fill)."""

    kind = "critical_omega"
    parameter_columns = ("protocol", "ramp_rate", "wall_friction", "omega")
    overrides = {"particles.count": 1, "particles.rotating": False}

    def __init__(self, scene: Scene, sweep: CriticalOmegaSweep):
        search = sweep.omega
        self.coarse = linspace(search.min, search.max, search.coarse_points)
        self.tolerance = search.tolerance
        self.wall_frictions = value_list(sweep.wall_friction)
        if not self.wall_frictions:
            raise ConfigError("sweep.wall_friction: give at least one value")
        self.fills: list[float | None] = [None]
        self.centrifugal = _centrifugal
        if sweep.fill is not None:  # beds: the scene's particles, N from each fill
            self.fills = list(dict.fromkeys(value_list(sweep.fill)))
            if not self.fills:
                raise ConfigError("sweep.fill: give at least one value")
            self.overrides = {}
            self.parameter_columns = ("protocol", "ramp_rate", "wall_friction", "fill", "omega")
            self.min_centrifuged_fraction = sweep.min_centrifuged_fraction or CENTRIFUGED_FRACTION
            self.centrifugal = functools.partial(_bed_centrifugal, min_fraction=self.min_centrifuged_fraction)
            self.base = scene
        self.heights: list[float | None] = [None]
        if sweep.lifter_height is not None:  # one curve per lifter height, the scene's lifters otherwise
            if scene.drum.lifters is None:
                raise ConfigError("sweep.lifter_height: give the lifters in the scene (scene.drum.lifters: {count, "
                                  "height, width, face_angle_deg}); the sweep sets their height")
            self.heights = list(dict.fromkeys(value_list(sweep.lifter_height)))
            if not self.heights:
                raise ConfigError("sweep.lifter_height: give at least one value")
            self.parameter_columns = (*self.parameter_columns[:-1], "lifter_height", "omega")
            if sweep.fill is None:  # one particle as the scene has it: a lifted drum is no paper's Fig. 3a
                self.overrides = {"particles.count": 1}
        if sweep.fill is None:
            self.base = _changed(scene, self.overrides, "sweep (critical_omega one-particle scene)")
        self.end = scene.time.end
        self.drives = {name: Drive.of(name, spec, from_omega=search.max, form_time=self.end)
                       for name, spec in sweep.protocols.items()}
        self.curves = {(name, mu, fill, height): self._curve(drive, mu) for name, drive in self.drives.items()
                       for mu in dict.fromkeys(self.wall_frictions) for fill in self.fills for height in self.heights}
        self._runs: dict[tuple, PlannedRun] = {}
        for name, mu, fill, height in self.curves:  # resolve (and so check) every point before anything is written
            drive = self.drives[name]
            self._run(drive, (drive.rates() or [None])[0], mu, fill, self.coarse[-1], height)

    def _curve(self, drive: Drive, mu: float):
        def make(rate: float | None = None) -> OmegaCurve:
            return OmegaCurve(mu, self.coarse, self.tolerance, self.centrifugal)

        if drive.kind != "quasi_static":
            return FixedRate(make(), drive.rate)
        return RateSeries(make, drive.rates(), _omega_curves_agree, lambda curve: curve.omega_c)

    def _run(self, drive: Drive, rate: float | None, mu: float, fill: float | None, omega: float,
             height: float | None = None) -> PlannedRun:
        key = (drive.name, rate, mu, fill, height, omega)
        if key not in self._runs:
            changes = {"contact.wall_friction": mu, "drum.omega": omega}
            params = {"protocol": drive.name, "ramp_rate": math.nan if rate is None else rate,
                      "wall_friction": mu, "omega": omega}
            where = f"sweep.wall_friction = {mu}, omega = {omega}, protocol {drive.name}"
            if fill is not None:
                changes["particles.fill"] = fill
                params = {"protocol": params["protocol"], "ramp_rate": params["ramp_rate"], "wall_friction": mu,
                          "fill": fill, "omega": omega}
                where += f", fill = {fill}"
            if height is not None:
                changes["drum.lifters.height"] = height
                params = {key: value for key, value in params.items() if key != "omega"}
                params.update(lifter_height=height, omega=omega)
                where += f", lifter_height = {height}"
            try:
                changes.update(drive.changes(omega, self.end, rate))
            except ValueError as err:
                raise ConfigError(f"sweep.protocols: {err}") from None
            resolved = resolve(_changed(self.base, changes, where))
            self._runs[key] = PlannedRun({**params, **_bed_params(resolved)}, resolved)
        return self._runs[key]

    def next_round(self) -> list[PlannedRun]:
        runs = []
        for (name, mu, fill, height), curve in self.curves.items():
            curve.advance()
            runs.extend(self._run(self.drives[name], rate, mu, fill, omega, height) for rate, omega in curve.pending())
        return runs

    def record(self, run: PlannedRun, outcome: dict[str, Any]) -> None:
        p = run.params
        rate = None if math.isnan(p["ramp_rate"]) else p["ramp_rate"]
        key = (p["protocol"], p["wall_friction"], p.get("fill"), p.get("lifter_height"))
        self.curves[key].record(rate, p["omega"], outcome)

    def runs_estimate(self) -> int:
        return sum(curve.runs_estimate() for curve in self.curves.values())

    def swept_values(self) -> dict[str, Any]:
        values = {"protocol": list(self.drives), "wall_friction": list(dict.fromkeys(self.wall_frictions)),
                  "omega_coarse": self.coarse}
        if self.fills != [None]:
            values["fill"] = self.fills
            values["count"] = [self._scene_of(fill).count for fill in self.fills]
        if self.heights != [None]:
            values["lifter_height"] = self.heights
        return values

    def _scene_of(self, fill: float | None) -> ResolvedScene:
        """A resolved scene of the sweep at ``fill`` (its N; the impulsive drive's, at omega.max)."""
        return self._run(Drive("count", "impulsive"), None, self.wall_frictions[0], fill, self.coarse[-1],
                         self.heights[0]).scene

    def summary_rows(self) -> list[dict[str, Any]]:
        rows = []
        for (name, mu, fill, height), curve in self.curves.items():
            row = _protocol_columns(name, curve) | curve.final.summary_row()
            if height is not None:  # after the wall friction (and the fill)
                row = {"protocol": row.pop("protocol"), "ramp_rate": row.pop("ramp_rate"),
                       "wall_friction": row.pop("wall_friction"), "lifter_height": height, **row}
            if fill is not None:
                scene = self._scene_of(fill)
                omega_c = row["omega_c"]
                row = {"protocol": row["protocol"], "ramp_rate": row["ramp_rate"], "wall_friction": mu, "fill": fill,
                       "count": scene.count, **{k: v for k, v in row.items()
                                                if k not in ("protocol", "ramp_rate", "wall_friction")}}
                # the paper's II / III are one particle's
                row["regime"] = "I" if curve.final.done and curve.final.high is None else ""
                row["froude_c"] = omega_c**2 * scene.drum_radius / scene.gravity if scene.gravity > 0 else math.nan
            _add_protocol_notes(row, curve)
            rows.append(row)
        return rows

    def describe(self) -> list[str]:
        curve = OmegaCurve(0.0, self.coarse, self.tolerance)
        lines = [
            f"critical_omega: {len(self.curves)} curves ({len(self.drives)} protocols x "
            f"{len(dict.fromkeys(self.wall_frictions))} wall_friction"
            + (f" x {len(self.fills)} fill" if self.fills != [None] else "")
            + (f" x {len(self.heights)} lifter_height" if self.heights != [None] else "") + " values) x "
            f"({len(self.coarse)} coarse Omega in [{self.coarse[0]:g}, {self.coarse[-1]:g}] rad/s + up to "
            f"{curve.bisection_rounds_left()} bisection steps to {self.tolerance:g} rad/s) = at most "
            f"{self.runs_estimate()} runs",
        ]
        if self.fills == [None] and "particles.rotating" in self.overrides:
            lines.append("one non-rotating particle per run (particles.count = 1, particles.rotating = false)")
        elif self.fills == [None]:
            lines.append("one particle per run, rotating as the scene says (particles.count = 1)")
        else:
            counts = ", ".join(f"{fill:g}: N = {self._scene_of(fill).count}" for fill in self.fills)
            lines.append(f"beds of the scene's particles, N from each fill ({counts}); centrifugal = the whole bed "
                         f"riding with the wall (centrifuged_fraction >= {self.min_centrifuged_fraction:g})")
        lines += [f"protocol {drive.describe(self.end)}" for drive in self.drives.values()]
        return lines


def _omega_curves_agree(a: OmegaCurve, b: OmegaCurve) -> bool:
    """Two Omega_c searches of successive ramp rates agree: both without a centrifugal state up to
    omega.max, or Omega_c within the bisection tolerance and their brackets overlapping."""
    if math.isnan(a.omega_c) or math.isnan(b.omega_c):
        return math.isnan(a.omega_c) and math.isnan(b.omega_c)
    low_a, low_b = (math.nan if c.low is None else c.low for c in (a, b))
    return (abs(a.omega_c - b.omega_c) <= a.tolerance * (1 + 1e-12)
            and intervals_overlap(low_a, a.omega_c, low_b, b.omega_c))


def _protocol_columns(name: str, curve: FixedRate | RateSeries) -> dict[str, Any]:
    """The protocol columns of a curve's summary row: its name and the ramp rate of the curve
    the values come from (NaN for impulsive)."""
    rate = curve.rates[-1] if isinstance(curve, RateSeries) else curve.rate
    return {"protocol": name, "ramp_rate": math.nan if rate is None else rate}


def _add_protocol_notes(row: dict[str, Any], curve: FixedRate | RateSeries) -> None:
    """The threshold at each rate a quasi-static curve ran (``rates``), and its notes, last."""
    notes = [note for note in (row.pop("notes", "") or "").split("; ") if note] + curve.notes()
    if isinstance(curve, RateSeries):  # every rate's runs
        row["runs"] = sum(len(sub.outcomes) for sub in curve.curves.values())
    row["rates"] = curve.rates_text()
    row["notes"] = "; ".join(notes)


# --------------------------------------------------------------------------- critical N
class CountBracket:
    """Bisection bracket over N of one predicate of a critical_n curve.

    ``low`` is the largest N known false (n_min - 1: nothing below is searched), ``high`` the
    smallest N known true (None: false at count.max, so no N_c for this predicate).  Only an
    N strictly inside narrows it, so it shrinks whatever order results come in.  ``probe`` is
    the N this bracket asked for last and ``probe_halvings`` its halvings when it did.
    """

    def __init__(self, low: int, high: int | None):
        self.low, self.high = low, high
        self.probe: int | None = None
        self.probe_halvings = 0

    @property
    def closed(self) -> bool:
        return self.high is None or self.high - self.low <= 1

    def inside(self, count: int) -> bool:
        return self.high is not None and self.low < count < self.high

    def narrow(self, count: int, true: bool) -> None:
        if self.inside(count):
            if true:
                self.high = count
            else:
                self.low = count

    def halvings(self) -> int:
        return 0 if self.closed else _halvings(self.high - self.low, 1)

    def propose(self) -> int:
        """The midpoint to evaluate next (remembered as ``probe``)."""
        self.probe, self.probe_halvings = (self.low + self.high) // 2, self.halvings()
        return self.probe

    def proposals_left(self, active: set[int]) -> int:
        """Upper bound of the N this bracket will still propose.

        Between two proposals the bracket halves at least once; while its last probe is still
        running inside it, the next proposal needs one halving less than it had then.
        """
        left = self.halvings()
        if self.probe is not None and self.probe in active and self.inside(self.probe):
            left = min(left, self.probe_halvings - 1)
        return max(left, 0)


#: The three predicates of a critical_n curve over N, in the order their brackets propose N,
#: with the summary column each one decides: the point fraction, the interval's upper bound
#: and the interval's lower bound reach success_fraction.
COUNT_PREDICATES = {"point": "n_c", "upper": "n_c_low", "lower": "n_c_high"}


class CountCurve:
    """The N_c search of one (mu, mu_w): N = count.max first, then bisection over N.

    Bookkeeping only, like :class:`OmegaCurve`; outcomes (dicts with ``state`` and
    ``orbit_rate``) are keyed by (N, seed).  Every N evaluated gets the first ``start`` of
    ``seeds`` (None: all of them); while its interval straddles ``success_fraction`` it gets
    up to ``start`` more, until all of ``seeds`` ran.  An N is *settled* once its seeds are
    final.  Three brackets (:data:`COUNT_PREDICATES`) bisect N on the settled N: each round
    every open bracket with no running N inside proposes its midpoint, so a result inside
    several brackets narrows them all.  Assumes each predicate turns true once as N grows.
    """

    def __init__(self, friction: float, wall_friction: float, n_min: int, n_max: int,
                 seeds: Sequence[int], success_fraction: float, start: int | None = None):
        self.friction, self.wall_friction = friction, wall_friction
        self.n_min, self.n_max = n_min, n_max
        self.seeds = list(seeds)
        self.start = len(self.seeds) if start is None else start  # seeds at every N, and the batch size
        self.success_fraction = success_fraction
        self.outcomes: dict[tuple[int, int], dict[str, Any]] = {}
        self.planned: dict[int, int] = {n_max: self.start}  # N -> how many of ``seeds`` it gets
        self.settled: set[int] = set()
        self.brackets: dict[str, CountBracket] | None = None  # once count.max is settled

    # ------------------------------------------------------------------ rounds
    def active(self) -> set[int]:
        """N evaluated whose seeds are not final yet."""
        return {n for n in self.planned if n not in self.settled}

    def pending(self) -> list[tuple[int, int]]:
        return [(n, seed) for n in sorted(self.active()) for seed in self.seeds[:self.planned[n]]
                if (n, seed) not in self.outcomes]

    def record(self, count: int, seed: int, outcome: dict[str, Any]) -> None:
        self.outcomes[(count, seed)] = outcome

    def advance(self) -> None:
        """Once every planned run is in: add seeds where needed, settle the rest, propose N."""
        if self.pending():
            return
        newly = []
        for n in sorted(self.active()):
            if self.planned[n] < len(self.seeds) and self.tally(n).straddles(self.success_fraction):
                self.planned[n] = min(self.planned[n] + self.start, len(self.seeds))
            else:
                self.settled.add(n)
                newly.append(n)
        for n in newly:
            self._narrow(n)
        if self.brackets is None:
            return
        for bracket in self.brackets.values():
            if not bracket.closed and not any(bracket.inside(n) for n in self.active()):
                self.planned[bracket.propose()] = self.start

    def _narrow(self, count: int) -> None:
        truth = self.predicates(count)
        if self.brackets is None:  # count == n_max, the first N
            self.brackets = {name: CountBracket(self.n_min - 1, self.n_max if truth[name] else None)
                             for name in COUNT_PREDICATES}
            return
        for name, bracket in self.brackets.items():
            bracket.narrow(count, truth[name])

    @property
    def done(self) -> bool:
        return self.brackets is not None and not self.active()

    # ------------------------------------------------------------------ per N
    def tally(self, count: int) -> Tally:
        """States of the runs of N recorded so far."""
        return Tally.of_states(self.outcomes[(count, s)]["state"] for s in self.seeds[:self.planned[count]]
                               if (count, s) in self.outcomes)

    def fraction(self, count: int) -> float:
        return self.tally(count).fraction()

    def predicates(self, count: int, tally: Tally | None = None) -> dict[str, bool]:
        """Point fraction, interval upper bound and interval lower bound >= success_fraction
        (of the runs of N, or of ``tally``)."""
        tally, s = (self.tally(count) if tally is None else tally), self.success_fraction
        low, high = tally.interval()
        return {"point": tally.fraction() >= s, "upper": high >= s, "lower": low >= s}

    def tally_co_rotating(self, count: int) -> Tally:
        """States of the runs of N recorded so far, read with the co-rotation criterion
        (``state_co_rotating``; a run file written before that reading existed counts undecided)."""
        return Tally.of_states(self.outcomes[(count, s)].get("state_co_rotating", "undecided")
                               for s in self.seeds[:self.planned[count]] if (count, s) in self.outcomes)

    def co_rotating(self) -> dict[str, int | None]:
        """N_c and its interval's ends read with the co-rotation criterion from the same runs: for
        each predicate the smallest evaluated N where it holds (the ring search picked the N, so
        the resolution is what those N give)."""
        found: dict[str, int | None] = dict.fromkeys(COUNT_PREDICATES)
        for count in self.evaluated():
            truth = self.predicates(count, self.tally_co_rotating(count))
            for name in COUNT_PREDICATES:
                if found[name] is None and truth[name]:
                    found[name] = count
        return found

    def evaluated(self) -> list[int]:
        return sorted({n for n, _ in self.outcomes})

    # ------------------------------------------------------------------ results
    def critical(self, name: str) -> int | None:
        """Smallest N for predicate ``name`` once its bracket is closed; None if none or not yet."""
        if self.brackets is None or not self.brackets[name].closed:
            return None
        return self.brackets[name].high

    @property
    def n_c(self) -> int | None:
        return self.critical("point")

    def runs_estimate(self) -> int:
        cap = len(self.seeds)
        active = self.active()
        running = sum(cap - sum((n, s) in self.outcomes for s in self.seeds) for n in active)
        if self.brackets is None:
            brackets = CountBracket(self.n_min - 1, self.n_max)
            proposals = len(COUNT_PREDICATES) * brackets.halvings()
        else:
            proposals = sum(b.proposals_left(active) for b in self.brackets.values())
        return len(self.outcomes) + running + cap * proposals

    def summary_row(self, drum_diameter: float, particle_diameter: float) -> dict[str, Any]:
        n_c = self.n_c
        at_c = [self.outcomes[(n_c, s)] for s in self.seeds if (n_c, s) in self.outcomes] if n_c else []
        orbit = [o["orbit_rate"] for o in at_c if o["state"] == "centrifugal" and not math.isnan(o["orbit_rate"])]
        evaluated = self.evaluated()
        tallies = {n: self.tally(n) for n in evaluated}
        return {
            "friction": self.friction,
            "wall_friction": self.wall_friction,
            **{column: _or_na(self.critical(name)) for name, column in COUNT_PREDICATES.items()},
            **{column.replace("n_c", "n_c_co_rotating"): _or_na(value)
               for (name, column), value in zip(COUNT_PREDICATES.items(), self.co_rotating().values())},
            "n_c_analytic": analytic.critical_count(self.wall_friction, drum_diameter, particle_diameter),
            "n_c_bound": analytic.critical_count_bound(self.wall_friction, drum_diameter, particle_diameter),
            "fractions": ";".join(f"{n}:{t.fraction():.4g}" for n, t in tallies.items()),
            "fraction_bounds": ";".join(f"{n}:{format_number(low, decimals=4)}-{format_number(high, decimals=4)}"
                                        for n, (low, high) in ((n, t.interval()) for n, t in tallies.items())),
            "fractions_co_rotating": ";".join(f"{n}:{self.tally_co_rotating(n).fraction():.4g}" for n in tallies),
            "undecided": sum(t.undecided for t in tallies.values()),
            "orbit_rate_at_n_c": sum(orbit) / len(orbit) if orbit else math.nan,
            "runs": len(self.outcomes),
            "complete": self.done,
            "notes": "; ".join(self._notes(tallies)),
        }

    def _notes(self, tallies: dict[int, Tally]) -> list[str]:
        notes = []
        s = f"{self.success_fraction:g}"
        if self.done:
            if self.n_c is None:
                notes.append(f"not centrifugal at count.max = {self.n_max}")
            if self.critical("upper") is None:
                notes.append(f"n_c_low NA: the upper bound stays below {s} up to count.max = {self.n_max}")
            if self.critical("lower") is None:
                notes.append(f"n_c_high NA: the lower bound stays below {s} up to count.max = {self.n_max}")
        if self.n_c is not None:
            below = [n for n, t in tallies.items() if n > self.n_c and not t.fraction() >= self.success_fraction]
            if below:
                notes.append(f"fraction below {s} above n_c at N " + ";".join(map(str, below)))
        states = [o["state"] for o in self.outcomes.values()]
        if states.count("undecided"):
            notes.append(f"{states.count('undecided')} undecided runs (they widen the interval)")
        if states.count("failed"):
            notes.append(f"{states.count('failed')} failed runs (counted as undecided)")
        if not self.done:
            notes.append("incomplete (" + ("count.max" if self.brackets is None else "bisect") + ")")
        return notes


def _or_na(value: int | None):
    return pd.NA if value is None else value


def _count_curves_agree(a: CountCurve, b: CountCurve) -> bool:
    """Two N_c searches of successive ramp rates agree: the same N_c (or none) and overlapping
    intervals [n_c_low, n_c_high] (an open upper end reaches count.max)."""
    if a.n_c != b.n_c:
        return False

    def bounds(curve: CountCurve) -> tuple[float, float]:
        low, high = curve.critical("upper"), curve.critical("lower")
        return (math.nan if low is None else low), (curve.n_max if high is None else high)

    return intervals_overlap(*bounds(a), *bounds(b))


class CriticalNSearch(Search):
    """``kind: critical_n`` (see the module docstring)."""

    kind = "critical_n"
    parameter_columns = ("protocol", "ramp_rate", "friction", "wall_friction", "count", "seed")

    def __init__(self, scene: Scene, sweep: CriticalNSweep):
        self.base = scene
        self.drum_diameter, self.particle_diameter = scene.drum.diameter, scene.particles.diameter
        capacity = analytic.ring_capacity(self.drum_diameter, self.particle_diameter)
        n_max = sweep.count.max if sweep.count.max is not None else capacity
        n_min = sweep.count.min
        if n_min > n_max:
            raise ConfigError(f"sweep.count: min ({n_min}) is above max ({n_max}"
                              + (", the ring capacity of the drum)" if sweep.count.max is None else ")"))
        self.n_min, self.n_max = n_min, n_max
        self.frictions = list(dict.fromkeys(value_list(sweep.friction)))
        self.wall_frictions = list(dict.fromkeys(value_list(sweep.wall_friction)))
        if not self.frictions or not self.wall_frictions:
            raise ConfigError("sweep.friction and sweep.wall_friction need at least one value each")
        if isinstance(sweep.seeds, SeedPlan):
            self.seeds, self.seeds_start = list(range(1, sweep.seeds.max + 1)), sweep.seeds.start
        else:
            self.seeds = list(dict.fromkeys(sweep.seeds))
            self.seeds_start = len(self.seeds)
        self.adaptive = self.seeds_start < len(self.seeds)
        self.success_fraction = sweep.success_fraction
        self.omega, self.end = scene.drum.omega, scene.time.end
        self.drives = {name: Drive.of(name, spec, from_omega=SPIN_DOWN_FACTOR * self.omega, form_time=self.end)
                       for name, spec in sweep.protocols.items()}
        self.curves = {(name, mu, mu_w): self._curve(drive, mu, mu_w) for name, drive in self.drives.items()
                       for mu in self.frictions for mu_w in self.wall_frictions}
        self._runs: dict[tuple, PlannedRun] = {}
        # validate both ends of the count range now, before anything is written
        for name, mu, mu_w in self.curves:
            drive = self.drives[name]
            self._run(drive, (drive.rates() or [None])[0], mu, mu_w, n_min, self.seeds[0])

    def _curve(self, drive: Drive, mu: float, mu_w: float):
        def make(rate: float | None = None) -> CountCurve:
            return CountCurve(mu, mu_w, self.n_min, self.n_max, self.seeds, self.success_fraction, self.seeds_start)

        if drive.kind != "quasi_static":
            return FixedRate(make(), drive.rate)
        return RateSeries(make, drive.rates(), _count_curves_agree,
                          lambda curve: math.nan if curve.n_c is None else float(curve.n_c))

    def _run(self, drive: Drive, rate: float | None, mu: float, mu_w: float, count: int, seed: int) -> PlannedRun:
        key = (drive.name, rate, mu, mu_w, count, seed)
        if key not in self._runs:
            changes = {"contact.friction": mu, "contact.wall_friction": mu_w, "particles.count": count, "seed": seed}
            try:
                changes.update(drive.changes(self.omega, self.end, rate))
            except ValueError as err:
                raise ConfigError(f"sweep.protocols: {err}") from None
            where = (f"sweep point friction = {mu}, wall_friction = {mu_w}, count = {count}, seed = {seed}, "
                     f"protocol {drive.name}")
            params = {"protocol": drive.name, "ramp_rate": math.nan if rate is None else rate, "friction": mu,
                      "wall_friction": mu_w, "count": count, "seed": seed}
            self._runs[key] = PlannedRun(params, resolve(_changed(self.base, changes, where)))
        return self._runs[key]

    def next_round(self) -> list[PlannedRun]:
        runs = []
        for (name, mu, mu_w), curve in self.curves.items():
            curve.advance()
            runs.extend(self._run(self.drives[name], rate, mu, mu_w, n, seed) for rate, (n, seed) in curve.pending())
        return runs

    def record(self, run: PlannedRun, outcome: dict[str, Any]) -> None:
        p = run.params
        rate = None if math.isnan(p["ramp_rate"]) else p["ramp_rate"]
        self.curves[(p["protocol"], p["friction"], p["wall_friction"])].record(rate, (p["count"], p["seed"]), outcome)

    def runs_estimate(self) -> int:
        return sum(curve.runs_estimate() for curve in self.curves.values())

    def swept_values(self) -> dict[str, Any]:
        return {"protocol": list(self.drives), "friction": self.frictions, "wall_friction": self.wall_frictions,
                "count": {"min": self.n_min, "max": self.n_max}, "seeds": self.seeds,
                "seeds_per_count": {"start": self.seeds_start, "max": len(self.seeds)}}

    def summary_rows(self) -> list[dict[str, Any]]:
        rows = []
        for (name, _, _), curve in self.curves.items():
            row = _protocol_columns(name, curve) | curve.final.summary_row(self.drum_diameter, self.particle_diameter)
            _add_protocol_notes(row, curve)
            rows.append(row)
        return rows

    def describe(self) -> list[str]:
        if self.adaptive:
            seeds = (f"seeds 1..{self.seeds_start} per N, {self.seeds_start} more at a time up to 1..{len(self.seeds)} "
                     f"where the interval straddles {self.success_fraction:g}")
        else:
            seeds = f"{len(self.seeds)} seeds per N"
        confidence = f"{100 * CONFIDENCE:g} %"
        return [
            f"critical_n: {len(self.drives)} protocols x {len(self.frictions)} friction x {len(self.wall_frictions)} "
            f"wall_friction curves, "
            f"N in [{self.n_min}, {self.n_max}] by bisection, {seeds} = at most {self.runs_estimate()} runs",
            f"n_c: smallest N with centrifugal fraction >= {self.success_fraction:g}; n_c_low / n_c_high: smallest N "
            f"whose {confidence} Wilson upper / lower bound reaches it (undecided and failed runs widen the interval)",
            "n_c_co_rotating: the same, read with the co-rotation criterion from the same runs, at the N evaluated",
            *(f"protocol {drive.describe(self.end)}" for drive in self.drives.values()),
        ]


# --------------------------------------------------------------------------- hysteresis
class HysteresisSearch(Search):
    """``kind: hysteresis`` (see the module docstring): one ramp run per (mu_w, rate), one round."""

    kind = "hysteresis"
    parameter_columns = ("wall_friction", "rate")

    def __init__(self, scene: Scene, sweep: HysteresisSweep):
        search = sweep.omega
        self.omega_min, self.omega_max, self.order = search.min, search.max, search.order
        self.rates = list(dict.fromkeys(search.rate))
        self.wall_frictions = list(dict.fromkeys(value_list(sweep.wall_friction)))
        if not self.wall_frictions:
            raise ConfigError("sweep.wall_friction: give at least one value")
        start, turn = (search.min, search.max) if search.order == "up_down" else (search.max, search.min)
        ramp = {rate: (search.max - search.min) / rate for rate in self.rates}
        self.ramp_times = ramp
        self.end_times = {rate: 2.0 * ramp[rate] + HYSTERESIS_TAIL_S for rate in self.rates}
        self.overrides = {
            "outcome.early_stop": False, "outcome.max_end_factor": 1.0,
            "drum.omega_start": start, "drum.omega": turn,
            "drum.spin_up_time": {format_number(r, 12): t for r, t in ramp.items()},
            "drum.spin_down_time": {format_number(r, 12): t for r, t in ramp.items()},
            "time.end": {format_number(r, 12): t for r, t in self.end_times.items()},
        }
        self.base = _changed(scene, {"outcome.early_stop": False, "outcome.max_end_factor": 1.0},
                             "sweep (hysteresis ramp)")
        self.bound = math.nan
        if scene.particles.count == 1 and not scene.particles.rotating:
            self.bound = analytic.omega_contact_over_top(
                analytic.centre_radius(scene.drum.diameter, scene.particles.diameter), 0.5 * scene.drum.diameter,
                scene.gravity)
        self.runs: dict[tuple[float, float], PlannedRun] = {}
        for mu in self.wall_frictions:
            for rate in self.rates:
                changes = {"contact.wall_friction": mu, "drum.omega_start": start, "drum.omega": turn,
                           "drum.spin_up_time": ramp[rate],
                           "drum.spin_down_time": ramp[rate], "time.end": self.end_times[rate]}
                changed = _changed(self.base, changes, f"sweep.wall_friction = {mu}, rate = {rate}")
                self.runs[(mu, rate)] = PlannedRun({"wall_friction": mu, "rate": rate}, resolve(changed))
        self.outcomes: dict[tuple[float, float], dict[str, Any]] = {}

    def next_round(self) -> list[PlannedRun]:
        return [run for key, run in self.runs.items() if key not in self.outcomes]

    def record(self, run: PlannedRun, outcome: dict[str, Any]) -> None:
        self.outcomes[(run.params["wall_friction"], run.params["rate"])] = outcome

    def runs_estimate(self) -> int:
        return len({run.run_id for run in self.runs.values()})

    def swept_values(self) -> dict[str, Any]:
        return {"wall_friction": self.wall_frictions, "rate": self.rates,
                "omega": {"min": self.omega_min, "max": self.omega_max, "order": self.order},
                "ramp_time_s": [self.ramp_times[r] for r in self.rates],
                "time_end_s": [self.end_times[r] for r in self.rates]}

    def summary_rows(self) -> list[dict[str, Any]]:
        rows = []
        for mu, rate in self.runs:
            outcome = self.outcomes.get((mu, rate))
            up = down = math.nan
            notes = []
            if outcome is None:
                notes.append("incomplete")
            elif outcome.get("status") != "ok":
                notes.append(f"failed: {outcome.get('failure_reason', '')}")
            else:
                up, down = float(outcome["omega_up_rad_s"]), float(outcome["omega_down_rad_s"])
                if math.isnan(up):
                    notes.append("no pass over the top while Omega rose")
                if math.isnan(down):
                    notes.append("no loss while Omega fell")
                elif down < self.bound:
                    notes.append("omega_down below the contact-over-the-top bound")
            rows.append({
                "wall_friction": mu, "rate": rate, "omega_up": up, "omega_down": down,
                "omega_down_bound": self.bound, "runs": int(outcome is not None), "notes": "; ".join(notes),
            })
        return rows

    def describe(self) -> list[str]:
        low, high = self.omega_min, self.omega_max
        path = f"{low:g} -> {high:g} -> {low:g}" if self.order == "up_down" else f"{high:g} -> {low:g} -> {high:g}"
        times = ", ".join(f"{self.ramp_times[r]:g}" for r in self.rates)
        return [
            f"hysteresis: {len(self.wall_frictions)} wall_friction values x {len(self.rates)} rates = "
            f"{self.runs_estimate()} runs",
            f"drum ramp {path} rad/s at each rate; ramp time (max - min)/rate = {times} s each way, "
            f"time.end = 2 ramp times + {HYSTERESIS_TAIL_S:g} s; early stop off, no extension",
        ]


def plan(config: Config) -> Search:
    """The search of a config; resolves its first round, so bad input raises here.

    Raises ``ConfigError`` (a swept value the scene schema refuses) or ``SceneError`` (a
    scene that cannot run, e.g. a dt above a stability limit).
    """
    sweep = config.sweep
    if sweep is None:
        search: Search = SingleSceneSearch(config.scene)
    elif isinstance(sweep, GridSweep):
        search = GridSearch(config.scene, sweep)
    elif isinstance(sweep, CriticalOmegaSweep):
        search = CriticalOmegaSearch(config.scene, sweep)
    elif isinstance(sweep, CriticalNSweep):
        search = CriticalNSearch(config.scene, sweep)
    elif isinstance(sweep, HysteresisSweep):
        search = HysteresisSearch(config.scene, sweep)
    else:  # pragma: no cover - the schema has no other kinds
        raise ConfigError(f"sweep.kind: unknown kind {sweep!r}")
    search.next_round()  # resolve (and so validate) the first round
    return search


def trajectory_stride(config: Config) -> int | None:
    """Stored trajectory stride in samples; None when ``output.trajectory`` is false.

    ``output.trajectory_interval`` null means every sample for a single scene and
    ``SWEEP_TRAJECTORY_INTERVAL`` (0.05 s) in sweeps; the stride is that interval over
    ``scene.time.sample_interval``, rounded.
    """
    if not config.output.trajectory:
        return None
    interval = config.output.trajectory_interval
    sample = config.scene.time.sample_interval
    if interval is None:
        if config.sweep is None:
            return 1
        interval = SWEEP_TRAJECTORY_INTERVAL
    if interval < sample * (1 - 1e-9):
        raise ConfigError(
            f"output.trajectory_interval: {interval:g} s is shorter than scene.time.sample_interval ({sample:g} s)"
        )
    return max(1, round(interval / sample))


#: Most bytes of trajectory frames one run may hold (uncompressed) until its run file is
#: written: what a user asks to store is held, compressed, in the run's memory meanwhile.
TRAJECTORY_MEMORY_LIMIT = 2.0e9
#: Bytes of one stored frame per particle (position and velocity with z, spin, the two angles,
#: wall contact, wall force) and per frame (step, time, mean angle, drum angle).
TRAJECTORY_BYTES = (81, 32)


def check_trajectory_memory(runs: Sequence[PlannedRun], stride: int | None) -> None:
    """Refuse a sweep whose longest stored trajectory would not fit in memory: every
    ``stride``-th sample to the cap of the run with the most particles (the first round holds
    the largest N of every search), ``TRAJECTORY_MEMORY_LIMIT`` uncompressed."""
    if stride is None or not runs:
        return
    per_particle, per_frame = TRAJECTORY_BYTES
    scene = max((run.scene for run in runs), key=lambda sc: sc.count * sc.n_steps_cap / sc.steps_per_sample)
    frames = math.ceil(scene.n_steps_cap / scene.steps_per_sample / stride) + 1
    needed = frames * (per_particle * scene.count + per_frame)
    if needed > TRAJECTORY_MEMORY_LIMIT:
        longest = stride * scene.sample_interval * needed / TRAJECTORY_MEMORY_LIMIT
        raise ConfigError(
            f"output.trajectory_interval: the stored trajectory of a run ({frames} frames of {scene.count} particles "
            f"to outcome.max_end_factor x time.end) is held in memory until its run file is written, about "
            f"{needed / 1e6:.0f} MB (at most {TRAJECTORY_MEMORY_LIMIT / 1e6:.0f} MB); store a frame every "
            f"{longest:.2g} s or more, or set output.trajectory: false")


def sweep_record(config: Config, search: Search, stride: int | None) -> dict[str, Any]:
    """The content of sweep.yaml: the resolved config and how the sweep was run."""
    first = search.next_round() or []
    example = first[0] if first else None
    return {
        "drumsweep_version": store.package_version(),
        "model_version": MODEL_VERSION,
        "kind": search.kind,
        "config": config.model_dump(),
        "scene_overrides": dict(search.overrides),
        "swept": search.swept_values(),
        "parameter_columns": list(search.parameter_columns),
        "trajectory_stride": stride,
        "trajectory_interval_s": None if stride is None else stride * config.scene.time.sample_interval,
        "resolved_scene_at": dict(example.params) if example else {},
        "resolved_scene": example.scene.to_dict() if example else None,
    }
