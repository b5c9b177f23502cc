"""The pinned reference runs: run ids and outcomes of a fixed set of small scenes.

    python -m tests.reference_runs      # rewrite tests/data/reference_runs.json

``tests/test_reference_runs.py`` recomputes them and asserts that they are unchanged, so a
change that should not alter results (a refactoring, a faster kernel) is checked against
this file, and a change that does alter them shows up as a diff of it (then bump
``scene.MODEL_VERSION`` and rewrite the file with this script, saying why in the commit).
"""
from __future__ import annotations

import json
import math
from pathlib import Path

from drumsweep.config import Scene
from drumsweep.engine import run_scene
from drumsweep.scene import resolve

PATH = Path(__file__).resolve().parents[1] / "tests" / "data" / "reference_runs.json"

#: name -> scene (as in a config); one-particle paths, rotating and not, N > 1, ramps, a
#: bed (whose N takes the cell list).
SCENES: dict[str, dict] = {
    "regime III (mu_w 0.9, Omega 20)": {"drum": {"omega": 20.0}, "contact": {"wall_friction": 0.9}},
    "periodic (mu_w 0.9, Omega 12)": {"drum": {"omega": 12.0}, "contact": {"wall_friction": 0.9}},
    "Fig. 1b stick-slip, no early stop": {"drum": {"omega": 1.0}, "contact": {"wall_friction": 0.47},
                                          "time": {"end": 3.0}, "outcome": {"early_stop": False}},
    "one rotating particle": {"drum": {"omega": 10.0}, "particles": {"rotating": True},
                              "contact": {"wall_friction": 0.3}, "time": {"end": 2.0}},
    "5 rotating, mu 0.25, Omega 50": {"drum": {"omega": 50.0}, "particles": {"count": 5, "rotating": True},
                                      "contact": {"friction": 0.25, "wall_friction": 0.5}, "time": {"end": 2.0}},
    "10 non-rotating, mu 0.5, Omega 20": {"drum": {"omega": 20.0}, "particles": {"count": 10},
                                          "contact": {"friction": 0.5, "wall_friction": 0.5}, "time": {"end": 1.0},
                                          "seed": 3},
    "spin-up 0.3 s (mu_w 1.5, Omega 30)": {"drum": {"omega": 30.0, "spin_up_time": 0.3},
                                            "contact": {"wall_friction": 1.5}},
    "ramp down 20 -> 5 rad/s": {"drum": {"omega": 20.0, "omega_start": 5.0, "spin_down_time": 8.0},
                                "contact": {"wall_friction": 0.9}, "time": {"end": 4.0}},
    "bed, fill 0.3, D/d 28 (cell list)": {"drum": {"diameter": 0.28, "omega": 1.45},
                                          "particles": {"fill": 0.3, "rotating": True},
                                          "contact": {"friction": 0.5, "wall_friction": 0.5},
                                          "time": {"end": 0.3, "sample_interval": 0.01}},
}

#: Outcome columns that are not results of the physics.
UNPINNED = ("wall_time_s",)


def reference_outcomes() -> dict[str, dict]:
    """name -> {"run_id", "outcome"} for every scene of ``SCENES``."""
    pinned = {}
    for name, changes in SCENES.items():
        result = run_scene(resolve(Scene.model_validate(changes)), keep_trajectory=False)
        outcome = {key: (None if isinstance(value, float) and math.isnan(value) else value)
                   for key, value in result.outcome.items() if key not in UNPINNED}
        pinned[name] = {"run_id": result.run_id, "outcome": outcome}
    return pinned


def main() -> None:
    PATH.parent.mkdir(parents=True, exist_ok=True)
    PATH.write_text(json.dumps(reference_outcomes(), indent=1, sort_keys=True) + "\n")
    print(f"wrote {PATH}")


if __name__ == "__main__":
    main()
