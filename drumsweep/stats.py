"""Closed-form statistics of sweep outcomes: the Wilson score interval of a binomial proportion.

A centrifugal fraction measured over a few seeds is a binomial proportion; its uncertainty is
given as the Wilson score interval (E. B. Wilson 1927).  For ``successes`` k out of
``trials`` n, p = k/n and z the two-sided normal quantile of the confidence level
(z = 1.96 for 95 %)::

    centre     = (p + z^2 / (2n)) / (1 + z^2 / n)
    half-width = z / (1 + z^2 / n) * sqrt(p (1 - p) / n + z^2 / (4 n^2))

clipped to [0, 1].  Unlike the normal (Wald) interval it is never empty at k = 0 or k = n:
0 of 5 gives [0, 0.434], 5 of 5 gives [0.566, 1].

:class:`Tally` holds the rule that turns run states into a point fraction and an interval
(undecided and failed runs widen the interval instead of being counted).  Nothing here
depends on the rest of drumsweep; everything is pure.
"""
from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass
from statistics import NormalDist

#: Confidence level of the intervals drumsweep reports.
CONFIDENCE = 0.95


def normal_quantile(confidence: float) -> float:
    """z with P(|Z| <= z) = ``confidence`` for a standard normal Z (1.959964 for 0.95)."""
    if not 0.0 < confidence < 1.0:
        raise ValueError(f"confidence must lie in (0, 1), got {confidence}")
    return NormalDist().inv_cdf(0.5 + 0.5 * confidence)


def wilson_interval(successes: int, trials: int, confidence: float = CONFIDENCE) -> tuple[float, float]:
    """(low, high) Wilson score interval of the proportion ``successes / trials``.

    No trials say nothing: (0.0, 1.0).  Raises ValueError for counts outside
    0 <= successes <= trials or a confidence outside (0, 1).
    """
    if trials < 0 or not 0 <= successes <= trials:
        raise ValueError(f"need 0 <= successes <= trials, got {successes} of {trials}")
    z = normal_quantile(confidence)
    if trials == 0:
        return 0.0, 1.0
    n = float(trials)
    p = successes / n
    shrink = 1.0 + z * z / n
    centre = (p + z * z / (2.0 * n)) / shrink
    half = z / shrink * math.sqrt(p * (1.0 - p) / n + z * z / (4.0 * n * n))
    return max(0.0, centre - half), min(1.0, centre + half)


#: Run states (results.csv ``state``) and how a centrifugal fraction counts them.
CENTRIFUGAL_STATES = ("centrifugal",)
DECIDED_NOT_CENTRIFUGAL_STATES = ("not_centrifugal",)
UNDECIDED_STATES = ("undecided", "failed")


@dataclass(frozen=True)
class Tally:
    """The runs of one sweep point (e.g. one N of a critical_n curve) by state.

    ``centrifugal`` k runs in state centrifugal, ``undecided`` u runs in state undecided or
    failed (neither state may be counted), ``runs`` n all runs.  The point fraction is
    k / (n - u), over the decided runs only; the interval runs from the Wilson low of (k, n),
    every undecided run counted as not centrifugal, to the Wilson high of (k + u, n), every
    undecided run counted as centrifugal: undecided runs widen the interval instead of
    being counted on either side.
    """

    centrifugal: int
    undecided: int
    runs: int

    @classmethod
    def of_states(cls, states: Iterable[str]) -> Tally:
        """Count run states; a state outside centrifugal / not_centrifugal / undecided / failed raises ValueError."""
        k = u = n = 0
        for state in states:
            if state in CENTRIFUGAL_STATES:
                k += 1
            elif state in UNDECIDED_STATES:
                u += 1
            elif state not in DECIDED_NOT_CENTRIFUGAL_STATES:
                raise ValueError(f"unknown run state {state!r}: expected centrifugal, not_centrifugal, undecided "
                                 "or failed")
            n += 1
        return cls(k, u, n)

    @property
    def decided(self) -> int:
        return self.runs - self.undecided

    def fraction(self) -> float:
        """k / (n - u); nan without a decided run."""
        return self.centrifugal / self.decided if self.decided else math.nan

    def interval(self, confidence: float = CONFIDENCE) -> tuple[float, float]:
        """(Wilson low of (k, n), Wilson high of (k + u, n))."""
        low, _ = wilson_interval(self.centrifugal, self.runs, confidence)
        _, high = wilson_interval(self.centrifugal + self.undecided, self.runs, confidence)
        return low, high

    def straddles(self, threshold: float, confidence: float = CONFIDENCE) -> bool:
        """The interval holds ``threshold``: its upper bound reaches it, its lower bound does not."""
        low, high = self.interval(confidence)
        return low < threshold <= high
