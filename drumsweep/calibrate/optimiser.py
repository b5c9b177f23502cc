"""The search of a calibration: minimise a loss over bounded parameters, then their standard errors.

``minimise`` works in coordinates scaled to [0, 1] per parameter: ``bounded`` (Brent's bounded
minimiser, ``scipy.optimize.minimize_scalar``) for one continuous parameter; for several
``differential_evolution+nelder-mead``: seeded differential evolution for ``GLOBAL_SHARE`` of
the budget, then Nelder-Mead with bounds from its best point (``auto`` picks these two); or
``nelder-mead``, ``powell`` (with bounds) or ``differential_evolution`` alone.  Candidates are
rounded to ``CANDIDATE_DIGITS`` significant digits.  ``gauss_newton`` gives the standard
errors and correlations at the optimum from the curvature of the weighted least-squares loss.
"""
from __future__ import annotations

import contextlib
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np

from ..config import ConfigError

if TYPE_CHECKING:
    from .driver import Evaluation
    from .target import Target

#: Significant digits of a candidate parameter value (so it reads back from calibration.csv unchanged).
CANDIDATE_DIGITS = 12


class BudgetSpent(Exception):
    """The search has used its ``max_evaluations`` (raised by the objective to stop it)."""


@dataclass
class Bounds:
    """The continuous parameters: names, lower and upper bounds; maps [0, 1]^d to values."""

    names: list[str]
    low: np.ndarray
    high: np.ndarray

    def values(self, unit: Sequence[float]) -> list[float]:
        u = np.clip(np.asarray(unit, dtype=float), 0.0, 1.0)
        return [_round(v) for v in self.low + u * (self.high - self.low)]

    def unit(self, values: Sequence[float]) -> np.ndarray:
        return (np.asarray(values, dtype=float) - self.low) / (self.high - self.low)


def _round(value: float) -> float:
    return float(f"{float(value):.{CANDIDATE_DIGITS}g}")


class _PhaseDone(Exception):
    """The global phase of the hybrid search has used its share of the budget."""


#: Share of the budget the global phase (differential evolution) of the default search of
#: several parameters gets; the Nelder-Mead polish from its best point gets the rest.
GLOBAL_SHARE = 0.5
#: Initial simplex of a Nelder-Mead search, in units of each range: from the start point (a
#: quarter range) and from the global phase's best point (a twentieth).
SIMPLEX_START, SIMPLEX_POLISH = 0.25, 0.05
#: Differential evolution: population = this x number of parameters (scipy's popsize).
POPULATION_PER_PARAMETER = 5


def minimise(objective: Callable[[list[float]], float], bounds: Bounds, start: Sequence[float], method: str,
           budget: int, tolerance: float, seed: int) -> None:
    """Minimise ``objective`` (parameter values -> loss) within ``bounds`` with ``method``,
    starting at ``start`` (values); returns when converged or when the objective raises
    ``BudgetSpent``.  Works in unit coordinates; the caller keeps the evaluations.

    ``auto``: ``bounded`` for one parameter; for several ``differential_evolution+nelder-mead``:
    differential evolution (seeded, population 5 per parameter, ``GLOBAL_SHARE`` of the budget)
    finds the basin, then Nelder-Mead polishes from its best point.
    """
    from scipy import optimize

    d = len(bounds.names)
    x0 = np.clip(bounds.unit(start), 0.0, 1.0)
    best: list[Any] = [math.inf, x0]

    def f(u) -> float:
        u = np.clip(np.atleast_1d(np.asarray(u, dtype=float)), 0.0, 1.0)
        loss = objective(bounds.values(u))
        if loss < best[0]:
            best[0], best[1] = loss, u.copy()
        return loss

    def nelder_mead(x_start: np.ndarray, size: float) -> None:
        simplex = [x_start]
        for j in range(d):  # one step along each axis, turned inwards at an upper bound
            vertex = x_start.copy()
            vertex[j] += size if x_start[j] + size <= 1.0 else -size
            simplex.append(vertex)
        optimize.minimize(f, x_start, method="Nelder-Mead", bounds=[(0.0, 1.0)] * d,
                          options={"xatol": tolerance, "fatol": math.inf, "maxfev": budget,
                                   "initial_simplex": np.array(simplex)})

    def evolve(share: int) -> None:
        calls = [0]

        def limited(u) -> float:
            if calls[0] >= share:
                raise _PhaseDone
            calls[0] += 1
            return f(u)

        with contextlib.suppress(_PhaseDone):
            optimize.differential_evolution(limited, [(0.0, 1.0)] * d, seed=seed, popsize=POPULATION_PER_PARAMETER,
                                            maxiter=share, tol=tolerance, atol=0.0, polish=False, x0=x0,
                                            updating="immediate")

    if method == "auto":
        method = "bounded" if d == 1 else "differential_evolution+nelder-mead"
    with contextlib.suppress(BudgetSpent):
        if method == "bounded":
            if d != 1:
                raise ConfigError(f"calibrate.method: bounded fits one continuous parameter, not {d}; use "
                                  "nelder-mead, powell or differential_evolution")
            optimize.minimize_scalar(lambda u: f([u]), bounds=(0.0, 1.0), method="bounded",
                                     options={"xatol": tolerance, "maxiter": budget})
        elif method == "nelder-mead":
            nelder_mead(x0, SIMPLEX_START)
        elif method == "powell":
            optimize.minimize(f, x0, method="Powell", bounds=[(0.0, 1.0)] * d,
                              options={"xtol": tolerance, "ftol": 1e-12, "maxfev": budget})
        elif method == "differential_evolution":
            evolve(budget)
        elif method == "differential_evolution+nelder-mead":
            evolve(max(1, int(GLOBAL_SHARE * budget)))
            nelder_mead(best[1], SIMPLEX_POLISH)
        else:  # pragma: no cover - the schema has no other methods
            raise ConfigError(f"calibrate.method: unknown method {method!r}")


def gauss_newton(target: Target, penalty: float, best: Evaluation, bounds: Bounds, step: float,
                 evaluate: Callable[[list[float]], Evaluation]) -> dict[str, Any]:
    """Standard errors and correlations of the continuous parameters at ``best`` from the
    curvature of the weighted least-squares loss: C = (J^T W J)^-1, times L / (n - p) when the
    weights are relative.  J by central differences of ``step`` x range (one-sided at a bound).
    """
    names = bounds.names
    p, n = len(names), target.size
    centre = [float(best.values[name]) for name in names]
    jacobian = np.full((n, p), np.nan)
    notes = []
    for j in range(p):
        h = step * (bounds.high[j] - bounds.low[j])
        lo, hi = max(centre[j] - h, bounds.low[j]), min(centre[j] + h, bounds.high[j])
        ends = []
        for value in (lo, hi):
            if value == centre[j]:
                ends.append((centre[j], best.simulated))
                continue
            probe = list(centre)
            probe[j] = _round(value)
            ends.append((probe[j], evaluate(probe).simulated))
        (x_lo, s_lo), (x_hi, s_hi) = ends
        jacobian[:, j] = (s_hi - s_lo) / (x_hi - x_lo)
    result: dict[str, Any] = {"method": "gauss-newton", "step_fraction": step,
                              "scale": "absolute (sigma given)" if target.absolute_weights else "L / (n - p)"}
    finite = np.all(np.isfinite(jacobian), axis=1) & np.isfinite(best.simulated)
    if not finite.all():
        notes.append(f"{int((~finite).sum())} points missing at the optimum or a probe are left out")
    J, w = jacobian[finite], target.weights[finite]
    residual = best.simulated[finite] - target.observed[finite]
    errors = {name: math.nan for name in names}
    correlation = [[math.nan] * p for _ in range(p)]
    curvature = J.T @ (w[:, None] * J)
    dof = len(w) - p
    if len(w) == 0 or not np.all(np.isfinite(curvature)) or np.linalg.matrix_rank(curvature) < p:
        notes.append("the residuals do not change with every parameter near the optimum: not identifiable")
    elif not target.absolute_weights and dof <= 0:
        notes.append(f"{len(w)} points for {p} parameters: no scatter left to scale the covariance")
    else:
        cov = np.linalg.inv(curvature)
        if not target.absolute_weights:
            cov = cov * float(np.sum(w * residual**2)) / dof
        sd = np.sqrt(np.clip(np.diag(cov), 0.0, None))
        errors = {name: float(s) for name, s in zip(names, sd, strict=True)}
        with np.errstate(invalid="ignore", divide="ignore"):
            corr = cov / np.outer(sd, sd)
        correlation = [[float(c) for c in row] for row in corr]
    result.update({"standard_error": errors, "correlation": correlation, "jacobian_points": int(len(w)),
                   "notes": "; ".join(notes)})
    return result
