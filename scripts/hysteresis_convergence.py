"""omega_up and omega_down of one non-rotating particle as the ramp rate goes to 0.

For mu_w = 0.9 and 1.0 and ramp rates 4, 2, 1, 0.5, 0.25 rad/s^2 this runs the ramps of a
``hysteresis`` sweep (the runs ``search.plan`` makes, computed in this process with
``engine.run_scene``, nothing written) in both orders between 10 and 20 rad/s:

* ``up_down``: impulsive start at 10 rad/s from rest, up to 20 and back: omega_up;
* ``down_up``: impulsive start at 20 rad/s from rest (centrifugal at once), down to 10 and
  back up: omega_down, and omega_up of the second, rising branch;

and compares them with Omega_c of the impulsive start (``critical_omega``: one particle at rest,
the drum at Omega from t = 0), found here by bisection to 0.01 rad/s, and with the
contact-over-the-top bound sqrt(g R)/(D/2).  A pass over the top happens once per revolution,
so a threshold is known to within the change of Omega over one revolution, rate x 2 pi R /
(Omega D/2) (the "resolution" column).

    PYTHONPATH=. python scripts/hysteresis_convergence.py

prints a Markdown table (docs/hysteresis.md holds its output).
"""
from __future__ import annotations

import math
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from drumsweep import analytic, compilation, engine  # noqa: E402
from drumsweep.config import Scene, parse_config  # noqa: E402
from drumsweep.scene import resolve  # noqa: E402
from drumsweep.search import plan  # noqa: E402

FRICTIONS = (0.9, 1.0)
RATES = (4.0, 2.0, 1.0, 0.5, 0.25, 0.125)
OMEGA = {"min": 10.0, "max": 20.0}
SCENE = {"particles": {"count": 1, "rotating": False, "diameter": 0.01}, "drum": {"diameter": 0.10}}


def ramp_outcomes(order: str) -> dict[tuple[float, float], dict]:
    config = parse_config({"scene": SCENE, "sweep": {"kind": "hysteresis", "wall_friction": list(FRICTIONS),
                                                     "omega": {**OMEGA, "rate": list(RATES), "order": order}}})
    runs = plan(config).next_round()
    return {(r.params["wall_friction"], r.params["rate"]): engine.run_scene(r.scene, keep_trajectory=False).outcome
            for r in runs}


def centrifugal(mu: float, omega: float) -> bool:
    scene = Scene.model_validate({**SCENE, "drum": {**SCENE["drum"], "omega": omega},
                                  "contact": {"wall_friction": mu}})
    outcome = engine.run_scene(resolve(scene), keep_trajectory=False).outcome
    return outcome["status"] == "ok" and bool(outcome["centrifugal"])


def omega_c(mu: float, low: float = 14.0, high: float = 17.0, tolerance: float = 0.01) -> float:
    """Lowest centrifugal Omega of the impulsive start (bisection, assumes one transition in [low, high])."""
    assert not centrifugal(mu, low) and centrifugal(mu, high)
    while high - low > tolerance:
        mid = 0.5 * (low + high)
        low, high = (low, mid) if centrifugal(mu, mid) else (mid, high)
    return high


def fmt(value: float) -> str:
    return "none" if math.isnan(value) else f"{value:.3f}"


def main() -> int:
    began = time.perf_counter()
    compilation.warm_up()
    up_down, down_up = ramp_outcomes("up_down"), ramp_outcomes("down_up")
    bound = analytic.omega_contact_over_top(analytic.centre_radius(0.10, 0.01), 0.05)
    print(f"One non-rotating particle, D = 0.1 m, d = 0.01 m, Omega between {OMEGA['min']:g} and "
          f"{OMEGA['max']:g} rad/s; contact-over-the-top bound sqrt(gR)/(D/2) = {bound:.3f} rad/s.\n")
    print("| mu_w | rate [rad/s^2] | omega_up, up_down [rad/s] | omega_down, down_up [rad/s] | "
          "resolution [rad/s] | omega_up, down_up [rad/s] | Omega_c impulsive [rad/s] | Omega_c - omega_down [rad/s] |")
    print("|---:|---:|---:|---:|---:|---:|---:|---:|")
    for mu in FRICTIONS:
        critical = omega_c(mu)
        for rate in RATES:
            first, second = up_down[(mu, rate)], down_up[(mu, rate)]
            down = second["omega_down_rad_s"]
            resolution = rate * 2.0 * math.pi * 0.045 / (down * 0.05) if math.isfinite(down) else math.nan
            print(f"| {mu:g} | {rate:g} | {fmt(first['omega_up_rad_s'])} | {fmt(down)} | {fmt(resolution)} | "
                  f"{fmt(second['omega_up_rad_s'])} | {critical:.2f} | {fmt(critical - down)} |")
    print(f"\n({time.perf_counter() - began:.0f} s)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
