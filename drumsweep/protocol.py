"""Drive protocols: how each run of a critical sweep drives its drum to the run's Omega.

A threshold belongs to a drum and to the way it is driven: the same drum centrifuges at a
different N or Omega when it is switched on at once than when it is spun up slowly.  A
critical sweep (``search``) therefore runs one curve per protocol of ``sweep.protocols``
(``config.Protocol``), each run's scene set by its protocol's ``Drive``:

* ``impulsive``: the drum turns at Omega from t = 0 (the scene as it is: today's run ids).
* ``spin_up``: from rest, Omega rises at ``rate`` to the run's Omega (``drum.omega_start`` 0,
  ``drum.spin_up_time`` Omega / rate), then ``time.end`` of observation after the ramp.
* ``spin_down``: the drum turns at ``from`` for ``form_time`` first (``drum.omega_start`` and
  ``drum.hold_time``: the held centrifugal state must form there, or the run is undecided with
  stop reason not_formed), then Omega falls at ``rate`` to the run's Omega, then ``time.end``.
* ``quasi_static``: ``spin_up`` at ``rate``, then at half of it, ... (``RateSeries``) until two
  successive rates agree (the same point estimate, overlapping intervals), at most
  ``max_halvings`` halvings; the summary reports the rate reached.

Bookkeeping only, like ``search``: nothing here runs or writes.
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from .config import Protocol

#: Ramp rate of spin_up and spin_down when none is given [rad/s^2].
DEFAULT_RATE = 10.0
#: First (fastest) rate of quasi_static when none is given [rad/s^2].
QUASI_STATIC_RATE = 20.0
#: Halvings of quasi_static's rate when none is given.
QUASI_STATIC_HALVINGS = 5
#: spin_down in a critical_n sweep: the state forms at this multiple of the scene's Omega first.
SPIN_DOWN_FACTOR = 1.5


@dataclass(frozen=True)
class Drive:
    """One protocol as a sweep runs it: ``kind`` and its numbers (``rate`` [rad/s^2], the
    spin-down's ``from_omega`` [rad/s] and ``form_time`` [s]); ``changes`` sets a run's scene."""

    name: str
    kind: str
    rate: float | None = None
    from_omega: float | None = None
    form_time: float | None = None
    halvings: int = 0

    @classmethod
    def of(cls, name: str, protocol: Protocol, from_omega: float, form_time: float) -> Drive:
        """The drive of ``protocol``; ``from_omega`` and ``form_time`` are the sweep's defaults
        of a spin-down (the top of its Omega range or 1.5 Omega, and time.end)."""
        kind = protocol.kind
        if kind == "impulsive":
            return cls(name, kind)
        if kind == "quasi_static":
            return cls(name, kind, protocol.rate or QUASI_STATIC_RATE,
                       halvings=protocol.max_halvings or QUASI_STATIC_HALVINGS)
        if kind == "spin_up":
            return cls(name, kind, protocol.rate or DEFAULT_RATE)
        return cls(name, kind, protocol.rate or DEFAULT_RATE, protocol.from_omega or from_omega,
                   protocol.form_time or form_time)

    @property
    def ramped(self) -> bool:
        return self.kind != "impulsive"

    def changes(self, omega: float, end: float, rate: float | None = None) -> dict[str, Any]:
        """The dotted scene changes of a run at ``omega`` [rad/s] observed for ``end`` [s]
        (time.end) at ramp ``rate`` (the drive's own by default)."""
        rate = self.rate if rate is None else rate
        if self.kind == "impulsive":
            return {}
        if self.kind in ("spin_up", "quasi_static"):
            ramp = abs(omega) / rate
            return {"drum.omega_start": 0.0, "drum.spin_up_time": ramp, "time.end": ramp + end}
        if self.from_omega < omega:
            raise ValueError(f"protocol {self.name}: from = {self.from_omega:g} rad/s is below the run's "
                             f"Omega {omega:g} rad/s; a spin-down starts above the speed it ramps down to")
        ramp = (self.from_omega - omega) / rate
        return {"drum.omega_start": self.from_omega, "drum.hold_time": self.form_time, "drum.spin_up_time": ramp,
                "time.end": self.form_time + ramp + end}

    def rates(self) -> list[float]:
        """The ramp rates its curves may run: one, or quasi_static's halvings."""
        if self.kind == "impulsive":
            return []
        if self.kind != "quasi_static":
            return [self.rate]
        return [self.rate / 2**k for k in range(self.halvings + 1)]

    def describe(self, end: float) -> str:
        """The drive in words, for ``drumsweep check``."""
        if self.kind == "impulsive":
            return f"{self.name}: the drum at Omega from t = 0, {end:g} s"
        if self.kind == "spin_up":
            return (f"{self.name}: from rest, Omega rises at {self.rate:g} rad/s^2 to the run's Omega "
                    f"(Omega / {self.rate:g} s), then {end:g} s at Omega")
        if self.kind == "spin_down":
            return (f"{self.name}: {self.from_omega:g} rad/s for {self.form_time:g} s (the centrifugal state must "
                    f"form there), then Omega falls at {self.rate:g} rad/s^2 to the run's Omega, then {end:g} s")
        rates = ", ".join(f"{r:g}" for r in self.rates())
        return (f"{self.name}: spun up from rest as spin_up at {rates} rad/s^2 in turn, until two successive rates "
                f"give the same threshold with overlapping intervals; then {end:g} s at Omega")


class FixedRate:
    """A curve of one protocol that runs at one ramp rate (or none): ``pending`` and ``record``
    carry the rate, so that a search treats it like a ``RateSeries``."""

    def __init__(self, curve, rate: float | None):
        self.curve, self.rate = curve, rate

    @property
    def final(self):
        return self.curve

    @property
    def done(self) -> bool:
        return self.curve.done

    def advance(self) -> None:
        self.curve.advance()

    def pending(self) -> list[tuple[float | None, Any]]:
        return [(self.rate, point) for point in self.curve.pending()]

    def record(self, rate: float | None, point: Any, outcome: dict[str, Any]) -> None:
        self.curve.record(*_point(point), outcome)

    def runs_estimate(self) -> int:
        return self.curve.runs_estimate()

    def notes(self) -> list[str]:
        return []

    def rates_text(self) -> str:
        return ""


class RateSeries:
    """The curve of a quasi-static protocol: a curve per ramp rate (``make(rate)``), from the
    first rate halved until two successive rates ``agree`` (the threshold stopped moving), at
    most ``len(rates) - 1`` halvings; ``final`` is the last curve run; ``threshold(curve)`` is its
    value (NaN where a curve found none)."""

    def __init__(self, make: Callable[[float], Any], rates: list[float], agree: Callable[[Any, Any], bool],
                 threshold: Callable[[Any], float]):
        self.make, self.all_rates, self.agree, self.threshold = make, rates, agree, threshold
        self.curves = {rates[0]: make(rates[0])}
        self.converged = False

    @property
    def rates(self) -> list[float]:
        return list(self.curves)

    @property
    def final(self):
        return self.curves[self.rates[-1]]

    @property
    def done(self) -> bool:
        return self.final.done and (self.converged or len(self.curves) == len(self.all_rates))

    def advance(self) -> None:
        self.final.advance()
        while self.final.done and not self.done:
            rates = self.rates
            if len(rates) >= 2 and self.agree(self.curves[rates[-2]], self.final):
                self.converged = True
                return
            rate = self.all_rates[len(rates)]
            self.curves[rate] = self.make(rate)
            self.final.advance()
        if self.final.done and len(self.curves) >= 2 and self.agree(*(self.curves[r] for r in self.rates[-2:])):
            self.converged = True

    def pending(self) -> list[tuple[float, Any]]:
        rate = self.rates[-1]
        return [(rate, point) for point in self.final.pending()]

    def record(self, rate: float, point: Any, outcome: dict[str, Any]) -> None:
        self.curves[rate].record(*_point(point), outcome)

    def runs_estimate(self) -> int:
        done = sum(curve.runs_estimate() for curve in self.curves.values())
        return done + (len(self.all_rates) - len(self.curves)) * self.final.runs_estimate()

    def notes(self) -> list[str]:
        rates = self.rates
        if self.converged and math.isnan(self.threshold(self.final)):
            return [f"quasi-static: no threshold; the centrifugal state did not form within the sweep's range on "
                    f"ramps of {rates[-2]:g} nor {rates[-1]:g} rad/s^2"]
        if self.converged:
            return [f"quasi-static: the threshold stopped moving between {rates[-2]:g} and {rates[-1]:g} rad/s^2"]
        if self.done:
            return [f"quasi-static: the threshold still moved at the slowest rate, {rates[-1]:g} rad/s^2 (the cap "
                    f"of {len(self.all_rates) - 1} halvings)"]
        return []

    def rates_text(self) -> str:
        """The threshold at each rate run, "rate:threshold;..."."""
        return ";".join(f"{rate:g}:{_threshold_text(self.threshold(curve))}" for rate, curve in self.curves.items()
                        if curve.done)


def _threshold_text(value: float) -> str:
    return "NA" if math.isnan(value) else f"{value:.12g}"


def _point(point: Any) -> tuple:
    return point if isinstance(point, tuple) else (point,)


def intervals_overlap(low_a: float, high_a: float, low_b: float, high_b: float) -> bool:
    """Whether [low_a, high_a] and [low_b, high_b] share a point (a NaN bound is open)."""
    low = max(x for x in (low_a, low_b, -math.inf) if not math.isnan(x))
    high = min(x for x in (high_a, high_b, math.inf) if not math.isnan(x))
    return low <= high
