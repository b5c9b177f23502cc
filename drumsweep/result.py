"""What one run hands back: its outcome and, optionally, its trajectory; and plain values.

This is the contract between the engine (``drumsweep.engine``), which fills it, and
everything downstream (``drumsweep.store`` writes it, ``drumsweep.analysis`` and
``drumsweep.plot`` read it).  Plain data only: numpy arrays, numbers, strings.

:func:`plain` turns numpy and HDF5 values into plain Python values (for YAML, JSON, the run
id hash and values read back from run files); :func:`format_number` writes one number as
table text.

Angles are radians in arrays and degrees in outcome columns whose names end in ``_deg``.
φ is measured from the downward vertical, positive in the drum's rotation direction
(φ = atan2(x, −y)); ``phi_unwrapped`` is continuous and counts full turns.
"""
from __future__ import annotations

import math
import os
from collections.abc import Mapping
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

import numpy as np

if TYPE_CHECKING:  # scene imports this module
    from .scene import ResolvedScene

#: Outcome columns of one run, in the order results.csv uses, with their meaning.
OUTCOME_COLUMNS: dict[str, str] = {
    "status": "ok, or failed (then failure_reason says why)",
    "failure_reason": "empty when ok; e.g. 'nan', 'escape', 'overlap', 'speed'",
    "centrifugal": "the run ended in the held centrifugal state (bool; state == 'centrifugal')",
    "state": "centrifugal | not_centrifugal | undecided (still changing at the end) | failed",
    "t_centrifugal_s": "onset of the held centrifugal state: start of its first window [s] (nan if not centrifugal)",
    "revolutions_to_centrifugal": "drum revolutions (drum angle / 2 pi) up to t_centrifugal_s",
    "regime": "III: centrifugal within the first drum revolution, II: later, I: not centrifugal, empty: undecided",
    "free_flight": "some particle left the wall and every other contact (bool)",
    "t_free_flight_s": "first time a particle was in free flight [s] (nan if never)",
    "first_turning_point_deg": "first maximum of the mean angle <phi> [deg] (parabola-refined)",
    "phi_max_deg": "largest unwrapped angle of any particle [deg]",
    "phi_min_deg": "smallest unwrapped angle of any particle [deg]",
    "mean_phi_deg": "time average of <phi> after the transient, over whole cycles [deg]",
    "amplitude_deg": "half the mean peak-to-peak swing of <phi> after the transient [deg]",
    "oscillation_omega_rad_s": "angular frequency 2 pi / period of <phi> after the transient [rad/s]",
    "orbit_rate": "mean orbital advance / drum turn over the last window of the run (its final state)",
    "spin_rate": "mean particle spin / Omega over the same window (0 for non-rotating)",
    "state_co_rotating": "the same run read with the co-rotation criterion (every particle on the wall advancing "
                         ">= 0.9 x the drum's turn: a solid body turning with it): centrifugal | not_centrifugal | "
                         "undecided | failed",
    "t_co_rotating_s": "onset of the held co-rotating state [s] (nan if not co-rotating)",
    "omega_up_rad_s": "drum ramp up and down only: Omega at the first pass over the top on the wall while Omega "
                      "rises (the last particle to join) [rad/s] (nan without a ramp or a pass)",
    "omega_down_rad_s": "drum ramp only: Omega at the last pass over the top on the wall while Omega falls, "
                        "followed by at least a drum revolution of that branch (the first particle to drop) "
                        "[rad/s] (nan without a ramp or a loss)",
    "steps": "integration steps taken",
    "simulated_time_s": "simulated time actually run [s]",
    "wall_time_s": "the run's own time, compilation excluded [s]",
    "stopped_early": "the run ended before time.end because its outcome was decided (bool)",
    "stop_reason": "end | centrifugal | periodic | failed | extended (undecided at time.end, decided later) | "
                   "cap (still undecided at max_end_factor x time.end) | not_formed (drum.hold_time ended without "
                   "the held centrifugal state: the run is undecided)",
    "skipped_time_s": "simulated time before time.end not run because of the early stop [s]",
    "count": "number of particles N (for a bed: from particles.fill)",
    "froude": "Froude number Omega^2 (D/2) / g of the plateau speed",
    "form_of_motion": "beds only: slipping | slumping | rolling | cascading | cataracting | centrifuging "
                      "(drumsweep.bed, docs/beds.md); empty for other runs",
    "dynamic_angle_deg": "beds only: dynamic angle of repose, the mean angle of the bed's centre of mass seen from "
                         "the drum centre over the second half of the run [deg] (nan if centrifuging)",
    "centrifuged_fraction": "beds only: fraction of particles riding with the wall over the second half of the run "
                            "(advance >= outcome.min_orbit_rate x the drum's turn and >= one revolution)",
    "flight_fraction": "beds only: fraction of particle-samples in a free (ballistic) flight that has lasted "
                       ">= 0.5 sqrt(D/g) so far",
    "wall_speed_ratio": "beds only: median speed of the particles' surfaces at their wall contacts / the wall's speed",
    "flowing_fraction": "beds only: median fraction of the bed moving faster than 0.25 sqrt(g d) relative to its "
                        "best-fitting rigid motion",
    "resting_fraction": "beds only: fraction of the samples at which less than 2 % of the bed flows",
    "thrown_fraction": "beds only: fraction of particles thrown in the second half of the run (a free, ballistic "
                       "flight of >= 0.5 sqrt(D/g))",
    "bulk_rotation_ratio": "beds only: median rotation rate of the bed's best-fitting rigid motion / Omega",
    "flowing_layer_d": "beds only: median thickness of the flowing layer in particle diameters (the flowing "
                       "particles' area at the settled packing over the free surface's chord)",
    "omega_riding_up_rad_s": "ramping beds only: Omega at which the fraction riding with the wall first reaches 0.95 "
                             "while Omega rises (its window's middle) [rad/s] (nan without a ramp or an onset)",
    "omega_riding_down_rad_s": "ramping beds only: Omega at which the fraction riding with the wall first falls "
                               "below 0.95 while Omega falls [rad/s] (nan without a ramp or a loss)",
    "fraction_of_critical": "Omega / sqrt(g / R), R = (D - d)/2: the plateau speed as a fraction of the classical "
                            "critical speed",
    "shell_torque_n_m": "outcome.power (beds and lifted drums by default): the mean torque about the axis of every "
                        "force the shell and its lifters exert on the particles over the observation window "
                        "(drumsweep.mill) [N m]",
    "power_w": "outcome.power: Omega x shell_torque_n_m, the power it takes to turn the drum [W]",
    "energy_balance_error": "outcome.power: (work of the shell - energy dissipated by the contacts - change of the "
                            "charge's kinetic and potential energy) / work of the shell, over the observation window",
    "torque_balance_error": "outcome.power: (shell_torque_n_m - M g x_c) / |M g x_c|, M g x_c the mean of the "
                            "charge's weight times the horizontal offset of its centre of mass",
    "toe_angle_deg": "beds only: where the charge meets the shell, phi of the toe (from the downward vertical, "
                     "positive in the turning direction) over the observation window [deg] (drumsweep.mill)",
    "shoulder_angle_deg": "beds only: where the charge leaves the shell, phi of the shoulder [deg]",
}

#: The outcome columns that hold text, not numbers (read back as text, never fitted or averaged).
TEXT_OUTCOMES = ("status", "failure_reason", "state", "regime", "stop_reason", "form_of_motion", "state_co_rotating")

#: The outcome columns a summary repeats for each run: one row per grid point, or the one run
#: of a config without a sweep (and ``drumsweep summary`` of a folder without summary.csv).
MAIN_OUTCOMES = (
    "status", "centrifugal", "regime", "t_centrifugal_s", "revolutions_to_centrifugal",
    "free_flight", "phi_max_deg", "mean_phi_deg", "amplitude_deg", "oscillation_omega_rad_s",
    "orbit_rate", "spin_rate",
)


#: The outcome columns a summary adds for a bed.
BED_OUTCOMES = ("count", "froude", "form_of_motion", "dynamic_angle_deg", "centrifuged_fraction")


def plain(obj: Any) -> Any:
    """``obj`` as plain Python values: numpy scalars become int, float, bool or str, arrays and
    tuples lists, bytes UTF-8 text, paths strings, mappings dicts with text keys."""
    if isinstance(obj, bytes):  # before np.generic: np.bytes_ is both
        return obj.decode("utf-8")
    if isinstance(obj, Mapping):
        return {str(k): plain(v) for k, v in obj.items()}
    if isinstance(obj, np.ndarray):
        return plain(obj.tolist())
    if isinstance(obj, (list, tuple)):
        return [plain(v) for v in obj]
    if isinstance(obj, np.generic):
        return obj.item()
    if isinstance(obj, os.PathLike):
        return os.fspath(obj)
    return obj


def format_number(value: Any, digits: int | None = None, *, decimals: int | None = None,
                  spec: str | None = None) -> str:
    """One number as text, the one formatter of tables, notes and reports.

    Floats in their shortest round-trip form (what summary.csv holds), whole floats without
    ".0"; ``digits`` rounds to that many significant digits instead, ``decimals`` to that many
    decimals with trailing zeros dropped (never an exponent), ``spec`` formats with a format
    spec (e.g. ".3g", "+.1%").  Missing values (None, NaN) are "-", infinities "inf" / "-inf",
    booleans "True" / "False", text stays text ("-" if empty).
    """
    if value is None:
        return "-"
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value))
    if isinstance(value, (int, np.integer)) and spec is None:
        return str(int(value))
    if isinstance(value, (int, float, np.integer, np.floating)):
        x = float(value)
        if math.isnan(x):
            return "-"
        if math.isinf(x):
            return "inf" if x > 0 else "-inf"
        if spec is not None:
            return format(x, spec)
        if digits is not None:
            return f"{x:.{digits}g}"
        if decimals is not None:
            return f"{x:.{decimals}f}".rstrip("0").rstrip(".")
        if x.is_integer() and abs(x) < 1e15:
            return str(int(x))
        return repr(x)
    text = str(value)
    return text if text else "-"


@dataclass
class Trajectory:
    """Sampled state of one run; S samples of N particles, SI units.

    Arrays: ``time`` (S,) [s]; ``step`` (S,) int64; ``position`` and ``velocity`` (S, N, 2)
    [m], [m/s]; ``spin`` (S, N) angular velocity [rad/s]; ``phi`` (S, N) wrapped to (−π, π]
    [rad]; ``phi_unwrapped`` (S, N) [rad]; ``wall_contact`` (S, N) bool; ``wall_normal_force``
    (S, N) [N]; ``drum_angle`` (S,) [rad], the angle the drum wall has turned since t = 0.
    """

    time: np.ndarray
    step: np.ndarray
    position: np.ndarray
    velocity: np.ndarray
    spin: np.ndarray
    phi: np.ndarray
    phi_unwrapped: np.ndarray
    wall_contact: np.ndarray
    wall_normal_force: np.ndarray
    drum_angle: np.ndarray

    @property
    def mean_phi(self) -> np.ndarray:
        """⟨φ⟩(t): the unwrapped angle averaged over particles [rad], shape (S,)."""
        return self.phi_unwrapped.mean(axis=1)

    def every(self, stride: int) -> Trajectory:
        """Every ``stride``-th sample (decimation for storage)."""
        return Trajectory(**{name: getattr(self, name)[::stride] for name in self.__dataclass_fields__})

    @classmethod
    def join(cls, parts: list[Trajectory]) -> Trajectory | None:
        """The frames of ``parts`` one after the other (None for no parts)."""
        if not parts:
            return None
        if len(parts) == 1:
            return parts[0]
        return cls(**{name: np.concatenate([getattr(p, name) for p in parts]) for name in cls.__dataclass_fields__})


@dataclass
class RunResult:
    """One run: its id, the resolved scene it ran, its outcome row and its trajectory."""

    run_id: str
    scene: ResolvedScene
    outcome: dict[str, Any]
    trajectory: Trajectory | None = None
    extra: dict[str, Any] = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        return self.outcome.get("status") == "ok"
