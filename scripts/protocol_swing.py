#!/usr/bin/env python
"""Why the impulsive start gives a lower N_c: the pile's first swing, by drive protocol.

    python scripts/protocol_swing.py                 # mu_w 0.5, N 6-10, seeds 1-8
    python scripts/protocol_swing.py --counts 8 --seeds 1 2

The scene of ``configs/protocols/critical_n_mu0.25.yaml`` (D/d 10, Omega 50 rad/s, mu 0.25).
Per N and protocol (impulsive; spin_up at 10 rad/s^2, 5 s of ramp) it prints, over the seeds:
the highest angle the pile's mean <phi> reaches before the first particle completes a turn
(the swing that throws it up the wall), <phi> averaged over the last second of a run that
stays at the bottom, and how many runs end centrifugal.  Printed as the table of
docs/thresholds.md, "The threshold and the drive".
"""
from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
CONFIG = ROOT / "configs" / "protocols" / "critical_n_mu0.25.yaml"
#: Observation after the ramp [s]: long enough for the state to be held and decided.
OBSERVE = 5.0


def swing(phi: np.ndarray, times: np.ndarray) -> tuple[float, float]:
    """(the highest mean angle before any particle's first full turn, the mean angle of the last
    second) in degrees, from unwrapped angles of shape (frames, N) at ``times`` [s]."""
    mean = phi.mean(axis=1)
    turned = np.nonzero(np.abs(phi - phi[0]).max(axis=1) >= 2.0 * math.pi)[0]
    before = mean[: turned[0]] if turned.size else mean
    late = mean[times >= times[-1] - 1.0]
    return math.degrees(before.max()), math.degrees(late.mean())


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--wall-friction", type=float, default=0.5)
    parser.add_argument("--counts", type=int, nargs="+", default=[6, 7, 8, 9, 10])
    parser.add_argument("--seeds", type=int, nargs="+", default=list(range(1, 9)))
    args = parser.parse_args(argv)
    from drumsweep.config import load_config, scene_with
    from drumsweep.engine import run_scene
    from drumsweep.protocol import DEFAULT_RATE, Drive
    from drumsweep.scene import resolve

    base = load_config(CONFIG).scene
    omega = base.drum.omega
    drives = [Drive("impulsive", "impulsive"), Drive("spin_up", "spin_up", DEFAULT_RATE)]
    print(f"`python scripts/protocol_swing.py`: D/d 10, Omega {omega:g} rad/s, mu 0.25, mu_w {args.wall_friction:g}, "
          f"seeds {args.seeds[0]}-{args.seeds[-1]}, {OBSERVE:g} s after the ramp.\n")
    print("| N | protocol | highest <φ> before a first turn [deg], median (range) | <φ> of the last second, "
          "runs at the bottom [deg] | centrifugal |")
    print("|---|---|---|---|---|")
    for count in args.counts:
        for drive in drives:
            peaks, lates, centrifugal = [], [], 0
            for seed in args.seeds:
                changes = {"contact.wall_friction": args.wall_friction, "particles.count": count, "seed": seed}
                changes |= drive.changes(omega, OBSERVE)
                changes.setdefault("time.end", OBSERVE)
                scene = resolve(scene_with(base, changes))
                result = run_scene(scene)
                traj = result.trajectory
                peak, late = swing(traj.phi_unwrapped, traj.time)
                peaks.append(peak)
                if result.outcome["state"] == "centrifugal":
                    centrifugal += 1
                else:
                    lates.append(late)
            late_text = f"{np.median(lates):.0f}" if lates else "–"
            print(f"| {count} | {drive.name} | {np.median(peaks):.0f} ({min(peaks):.0f}–{max(peaks):.0f}) | "
                  f"{late_text} | {centrifugal}/{len(args.seeds)} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
