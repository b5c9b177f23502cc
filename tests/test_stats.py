"""drumsweep.stats and the critical_n bookkeeping built on it, on made-up run states (no simulation).

The Wilson interval against scipy; the tally rule (undecided and failed runs widen the
interval); ``CountCurve`` driven through ``advance() / pending() / record()`` from known
state tables, with exact n_c, n_c_low, n_c_high and seed counts; and ``CriticalNSearch``
planned from a config and fed fake outcomes, round by round.
"""
from __future__ import annotations

import math

import pandas as pd
import pytest
from scipy.stats import binomtest

from drumsweep.config import parse_config
from drumsweep.search import CountCurve, plan
from drumsweep.stats import Tally, normal_quantile, wilson_interval

pytestmark = pytest.mark.unit


# --------------------------------------------------------------------------- Wilson interval
@pytest.mark.parametrize("k, n", [(0, 5), (2, 5), (5, 5), (0, 1), (1, 1), (1, 3), (3, 3), (7, 20), (10, 20),
                                  (0, 20), (20, 20), (13, 40), (1, 100)])
def test_wilson_interval_equals_scipy(k, n):
    expected = binomtest(k, n).proportion_ci(confidence_level=0.95, method="wilson")
    low, high = wilson_interval(k, n)
    assert low == pytest.approx(expected.low, abs=1e-12)
    assert high == pytest.approx(expected.high, abs=1e-12)


def test_wilson_interval_other_levels_and_edges():
    for confidence in (0.8, 0.99):
        expected = binomtest(3, 7).proportion_ci(confidence_level=confidence, method="wilson")
        assert wilson_interval(3, 7, confidence) == pytest.approx((expected.low, expected.high), abs=1e-12)
    assert normal_quantile(0.95) == pytest.approx(1.959963984540054, abs=1e-12)
    assert wilson_interval(0, 5) == (0.0, pytest.approx(0.4344824648, abs=1e-10))
    assert wilson_interval(5, 5) == (pytest.approx(0.5655175352, abs=1e-10), 1.0)
    assert wilson_interval(0, 0) == (0.0, 1.0)
    for bad in ((6, 5), (-1, 5), (0, -1)):
        with pytest.raises(ValueError):
            wilson_interval(*bad)
    with pytest.raises(ValueError, match="confidence"):
        wilson_interval(1, 2, 1.0)


# --------------------------------------------------------------------------- tally rule
def test_tally_counts_undecided_on_neither_side():
    tally = Tally.of_states(["centrifugal", "centrifugal", "undecided", "failed", "not_centrifugal"])
    assert (tally.centrifugal, tally.undecided, tally.runs, tally.decided) == (2, 2, 5, 3)
    assert tally.fraction() == pytest.approx(2 / 3)
    low, high = tally.interval()
    assert low == wilson_interval(2, 5)[0] == pytest.approx(0.1176, abs=1e-4)  # undecided as not centrifugal
    assert high == wilson_interval(4, 5)[1] == pytest.approx(0.9638, abs=1e-4)  # undecided as centrifugal
    assert tally.straddles(0.5) and not tally.straddles(0.1) and not tally.straddles(0.97)

    unknown = Tally.of_states(["undecided"] * 4)
    assert math.isnan(unknown.fraction()) and unknown.interval() == (0.0, 1.0)
    decided = Tally.of_states(["centrifugal"] * 3 + ["not_centrifugal"] * 2)
    assert decided.interval() == wilson_interval(3, 5)
    with pytest.raises(ValueError, match="unknown run state"):
        Tally.of_states(["centrifugal", "maybe"])


# --------------------------------------------------------------------------- CountCurve
def _outcome(state: str) -> dict:
    return {"state": state, "orbit_rate": 1.1 if state == "centrifugal" else math.nan}


def _drive(curve: CountCurve, state_of) -> tuple[dict, list[list[int]], list[int]]:
    """Run the curve to the end: (summary row, the N of each round, runs_estimate after each step)."""
    rounds, estimates = [], [curve.runs_estimate()]
    curve.advance()
    while curve.pending():
        rounds.append(sorted({n for n, _ in curve.pending()}))
        for n, seed in curve.pending():
            curve.record(n, seed, _outcome(state_of(n, seed)))
        estimates.append(curve.runs_estimate())
        curve.advance()
        estimates.append(curve.runs_estimate())
    return curve.summary_row(0.10, 0.01), rounds, estimates


def _seeds_per_count(curve: CountCurve) -> dict[int, int]:
    counts: dict[int, int] = {}
    for n, _ in curve.outcomes:
        counts[n] = counts.get(n, 0) + 1
    return counts


def _assert_estimate_shrinks_to_the_runs(estimates: list[int], runs: int) -> None:
    assert all(a >= b for a, b in zip(estimates, estimates[1:], strict=False)), estimates
    assert estimates[-1] == runs


def _undecided_table(n: int, seed: int) -> str:
    """Five seeds per N.  N < 4: 0 of 5.  4-5: 0 centrifugal, seeds 1-2 undecided (point 0/3,
    interval [0, Wilson high 2/5 = 0.77]).  6-9: seeds 1-2 centrifugal, 3 undecided, 4-5 failed
    (point 2/2 = 1, interval [0.12, 1]).  10-13: 3 centrifugal, one undecided, one not (point
    3/4, interval [0.23, 0.96]).  From 14: 5 of 5 (interval [0.57, 1])."""
    if n < 4:
        return "not_centrifugal"
    if n < 6:
        return "undecided" if seed <= 2 else "not_centrifugal"
    if n < 10:
        return {1: "centrifugal", 2: "centrifugal", 3: "undecided"}.get(seed, "failed")
    if n < 14:
        return {4: "undecided", 5: "not_centrifugal"}.get(seed, "centrifugal")
    return "centrifugal"


def test_count_curve_finds_all_three_counts_with_undecided_runs():
    curve = CountCurve(0.25, 0.5, 2, 28, [1, 2, 3, 4, 5], 0.5)
    row, rounds, estimates = _drive(curve, _undecided_table)
    assert (row["n_c_low"], row["n_c"], row["n_c_high"]) == (4, 6, 14)
    assert row["complete"] and row["runs"] == len(curve.outcomes)
    _assert_estimate_shrinks_to_the_runs(estimates, row["runs"])
    assert rounds[0] == [28] and rounds[1] == [14]  # count.max first, then the shared midpoint
    assert set(_seeds_per_count(curve).values()) == {5}  # a list of seeds never grows
    # the bisection, not a scan: each bracket needs at most ceil(log2 27) = 5 new N
    assert len(curve.evaluated()) <= 1 + 3 * 5 and len(curve.evaluated()) < 27
    # each answer sits on an edge the search saw: false just below, true at it
    for column in ("n_c_low", "n_c", "n_c_high"):
        assert row[column] - 1 in curve.evaluated() and row[column] in curve.evaluated()
    fractions = dict(item.split(":") for item in row["fractions"].split(";"))
    bounds = dict(item.split(":") for item in row["fraction_bounds"].split(";"))
    assert fractions["3"] == "0" and bounds["3"] == "0-0.4345"
    assert fractions["4"] == "0" and bounds["4"] == "0-0.7693"
    assert fractions["6"] == "1" and bounds["6"] == "0.1176-1"
    assert fractions["10"] == "0.75" and bounds["10"] == "0.2307-0.9638"
    assert fractions["14"] == "1" and bounds["14"] == "0.5655-1"
    undecided = sum(_undecided_table(n, s) in ("undecided", "failed") for n, s in curve.outcomes)
    assert row["undecided"] == undecided > 0
    assert "undecided runs" in row["notes"] and "failed runs (counted as undecided)" in row["notes"]
    assert row["orbit_rate_at_n_c"] == pytest.approx(1.1)


def test_count_curve_reports_na_where_a_bound_never_reaches_the_fraction():
    # 3 of 5 centrifugal at every N: point 0.6 everywhere, lower bound 0.23 never reaches 0.5
    curve = CountCurve(0.0, 0.3, 2, 20, [1, 2, 3, 4, 5], 0.5)
    row, _, estimates = _drive(curve, lambda n, s: "centrifugal" if s <= 3 else "not_centrifugal")
    assert (row["n_c_low"], row["n_c"]) == (2, 2) and row["n_c_high"] is pd.NA
    assert "n_c_high NA: the lower bound stays below 0.5 up to count.max = 20" in row["notes"]
    _assert_estimate_shrinks_to_the_runs(estimates, row["runs"])

    never = CountCurve(0.0, 0.2, 2, 28, [1, 2, 3, 4, 5], 0.5)
    row, rounds, _ = _drive(never, lambda n, s: "not_centrifugal")
    assert rounds == [[28]] and row["runs"] == 5  # 0 of 5: even the upper bound (0.43) is below 0.5
    assert row["n_c"] is pd.NA and row["n_c_low"] is pd.NA and row["n_c_high"] is pd.NA
    assert "not centrifugal at count.max = 28" in row["notes"]

    unknown = CountCurve(0.0, 0.2, 2, 2, [1, 2, 3], 0.5)  # one N, every run undecided
    row, _, _ = _drive(unknown, lambda n, s: "undecided")
    assert row["fractions"] == "2:nan" and row["fraction_bounds"] == "2:0-1"
    assert row["n_c"] is pd.NA and row["n_c_low"] == 2 and row["n_c_high"] is pd.NA


def _half_table(n: int, seed: int) -> str:
    """N < 10: nothing centrifugal.  10-19: the odd seeds (half of them).  20-23: all but seed 2.
    From 24: every seed."""
    if n < 10:
        return "not_centrifugal"
    if n < 20:
        return "centrifugal" if seed % 2 else "not_centrifugal"
    if n < 24:
        return "not_centrifugal" if seed == 2 else "centrifugal"
    return "centrifugal"


def test_adaptive_seeds_only_where_the_interval_straddles_and_at_most_max():
    curve = CountCurve(0.25, 0.5, 2, 28, list(range(1, 21)), 0.5, start=5)
    row, rounds, estimates = _drive(curve, _half_table)
    per_count = _seeds_per_count(curve)
    for n, seeds in per_count.items():
        if n < 10 or n >= 24:
            assert seeds == 5, n  # 0 of 5 and 5 of 5 are clear: no more seeds
        elif n < 20:
            assert seeds == 20, n  # 3/5, 5/10, 8/15, 10/20 all straddle 0.5: up to max, then stop
        else:
            assert seeds == 10, n  # 4/5 straddles ([0.38, 0.96]); 9/10 ([0.60, 0.98]) does not
    assert any(10 <= n < 20 for n in per_count) and any(20 <= n < 24 for n in per_count)
    assert sorted(curve.outcomes) == sorted((n, s) for n, k in per_count.items() for s in range(1, k + 1))
    assert (row["n_c_low"], row["n_c"], row["n_c_high"]) == (10, 10, 20)
    assert dict(item.split(":") for item in row["fraction_bounds"].split(";"))["10"] == "0.2993-0.7007"
    assert rounds[0] == [28]
    _assert_estimate_shrinks_to_the_runs(estimates, row["runs"])


def test_adaptive_seeds_last_batch_is_smaller():
    curve = CountCurve(0.25, 0.5, 12, 12, list(range(1, 13)), 0.5, start=5)
    row, rounds, estimates = _drive(curve, _half_table)
    assert rounds == [[12], [12], [12]]
    assert len(curve.outcomes) == 12 and sorted(s for _, s in curve.outcomes) == list(range(1, 13))  # 5 + 5 + 2
    assert estimates[0] == 12 and row["n_c"] == 12 and row["fractions"] == "12:0.5"


# --------------------------------------------------------------------------- CriticalNSearch
def _critical_n(seeds) -> dict:
    return parse_config({
        "scene": {"drum": {"omega": 50.0}, "particles": {"rotating": True}},
        "sweep": {"kind": "critical_n", "wall_friction": [0.4, 0.6], "friction": [0.25],
                  "count": {"min": 2, "max": 28}, "seeds": seeds},
    })


def test_critical_n_search_advances_every_curve_per_round():
    search = plan(_critical_n({"start": 5, "max": 20}))
    lines = search.describe()
    assert "seeds 1..5 per N, 5 more at a time up to 1..20 where the interval straddles 0.5" in lines[0]
    assert "Wilson upper / lower bound" in lines[1]
    first = search.runs_estimate()
    assert f"at most {first} runs" in lines[0] and first == 2 * (20 + 20 * 3 * 5)

    def state(run) -> str:  # mu_w 0.6 behaves as the half table shifted down by 4
        shift = 4 if run.params["wall_friction"] == 0.6 else 0
        return _half_table(run.params["count"] + shift, run.params["seed"])

    estimates, rounds = [first], 0
    while runs := search.next_round():
        assert len({r.run_id for r in runs}) == len(runs)
        if rounds == 0:
            assert {(r.params["wall_friction"], r.params["count"]) for r in runs} == {(0.4, 28), (0.6, 28)}
            assert sorted(r.params["seed"] for r in runs) == [1, 1, 2, 2, 3, 3, 4, 4, 5, 5]
        for run in runs:
            search.record(run, _outcome(state(run)))
        estimates.append(search.runs_estimate())
        rounds += 1
    estimates.append(search.runs_estimate())  # after the last next_round has settled everything
    rows = {row["wall_friction"]: row for row in search.summary_rows()}
    assert (rows[0.4]["n_c_low"], rows[0.4]["n_c"], rows[0.4]["n_c_high"]) == (10, 10, 20)
    assert (rows[0.6]["n_c_low"], rows[0.6]["n_c"], rows[0.6]["n_c_high"]) == (6, 6, 16)
    assert all(row["complete"] for row in rows.values())
    _assert_estimate_shrinks_to_the_runs(estimates, rows[0.4]["runs"] + rows[0.6]["runs"])
    assert search.swept_values()["seeds_per_count"] == {"start": 5, "max": 20}


def test_critical_n_search_with_a_seed_list_runs_every_seed():
    search = plan(_critical_n([3, 1, 2, 3]))
    assert "3 seeds per N" in search.describe()[0]
    runs = search.next_round()
    assert sorted(r.params["seed"] for r in runs) == [1, 1, 2, 2, 3, 3]
    assert search.runs_estimate() == 2 * (3 + 3 * 3 * 5)
