"""What the benchmark sections share: the default knobs, the numerical setting of a point,
building and timing runs, and forcing a scene past the config check."""
from __future__ import annotations

import dataclasses
import math
import sys
import time
from collections.abc import Sequence
from pathlib import Path
from typing import Any

from .. import analytic, engine
from ..config import Scene, scene_with
from ..scene import ResolvedScene, resolve

#: Default numerical knobs (config defaults): steps per contact, k_n [N/m].
DEFAULT_STEPS_PER_CONTACT = 50.0
DEFAULT_STIFFNESS = 1.0e4

CENTRE_RADIUS = analytic.centre_radius(0.10, 0.01)  # R = 0.045 m
WALL_RADIUS = 0.05
#: 20 rotating particles, the many-particle case of work-precision, performance and early stop.
MANY_CHANGES = {"particles.count": 20, "particles.rotating": True, "contact.friction": 0.25,
                "contact.wall_friction": 0.5}


def log(message: str) -> None:
    print(f"[bench {time.strftime('%H:%M:%S')}] {message}", file=sys.stderr, flush=True)


@dataclasses.dataclass(frozen=True)
class Setting:
    """The numerical knobs of one work-precision point."""

    steps_per_contact: float = DEFAULT_STEPS_PER_CONTACT
    stiffness: float = DEFAULT_STIFFNESS  # k_n [N/m]
    tangential_damping_factor: float = 1.0  # gamma_s / (5 m_t / t_c)

    @property
    def is_default(self) -> bool:
        return (self.steps_per_contact == DEFAULT_STEPS_PER_CONTACT and self.stiffness == DEFAULT_STIFFNESS
                and self.tangential_damping_factor == 1.0)

    @property
    def label(self) -> str:
        text = f"t_c/{self.steps_per_contact:g}, k_n {self.stiffness:.0e}"
        if self.tangential_damping_factor != 1.0:
            text += f", gamma_s x{self.tangential_damping_factor:g}"
        return text

    def changes(self, rotating: bool = False) -> dict[str, Any]:
        gamma_s = None
        if self.tangential_damping_factor != 1.0:
            gamma_s = self.tangential_damping_factor * default_tangential_damping(self.stiffness, rotating)
        return {"time.steps_per_contact": self.steps_per_contact, "contact.stiffness": self.stiffness,
                "contact.tangential_damping": gamma_s}

    def as_dict(self) -> dict[str, float]:
        return {"steps_per_contact": self.steps_per_contact, "stiffness": self.stiffness,
                "tangential_damping_factor": self.tangential_damping_factor}


DEFAULT_SETTING = Setting()


def setting_of(row: dict[str, Any]) -> Setting:
    """The setting a result row was measured at."""
    return Setting(row["steps_per_contact"], row["stiffness"], row.get("tangential_damping_factor", 1.0))


def default_tangential_damping(stiffness: float, rotating: bool = False, restitution: float = 0.9) -> float:
    """The resolved default gamma_s = 5 m_t / t_c of a wall contact [N s/m]."""
    scene = scene_with(Scene(), {"contact.stiffness": stiffness, "particles.rotating": rotating,
                                 "contact.restitution": restitution})
    return resolve(scene).tangential_damping


def build(changes: dict[str, Any]) -> ResolvedScene:
    """Resolve the default scene with dotted changes; raises ``SceneError`` or ``ValueError``."""
    return resolve(scene_with(Scene(), changes))


def force_dt(scene: ResolvedScene, dt: float) -> ResolvedScene:
    """The same scene with a time step the config check would refuse (bypasses ``resolve``).

    The sample interval becomes the nearest whole number of steps, the step count covers
    the same end time; ``limits`` keep the values ``resolve`` computed.
    """
    per_sample = max(1, round(scene.sample_interval / dt))
    n_steps = math.ceil(scene.end_time / dt - 1e-9)
    return dataclasses.replace(scene, dt=dt, steps_per_sample=per_sample, sample_interval=per_sample * dt,
                               n_steps=n_steps, end_time=n_steps * dt)


def force_tangential_damping(scene: ResolvedScene, gamma_s: float) -> ResolvedScene:
    """The same scene with a gamma_s the config check may refuse (bypasses ``resolve``; limits kept)."""
    return dataclasses.replace(scene, tangential_damping=gamma_s)


def effective_steps(scene: ResolvedScene) -> float:
    """t_c,min / dt actually used (dt is rounded so that the sample interval is whole steps)."""
    return scene.limits["contact_time_min"] / scene.dt


def timed_run(scene: ResolvedScene, repeats: int = 3, keep_trajectory: bool = True):
    """Run a scene ``repeats`` times from the same start; (last result, min wall / simulated s)."""
    pos, vel, spin = engine.start_state(scene)
    best = math.inf
    result = None
    for _ in range(max(1, repeats)):
        result = engine.simulate(scene, pos, vel, spin, keep_trajectory=keep_trajectory)
        out = result.outcome
        if out["simulated_time_s"] > 0:
            best = min(best, out["wall_time_s"] / out["simulated_time_s"])
    return result, best


def pareto_front(costs: Sequence[float], errors: Sequence[float]) -> list[int]:
    """Indices of the points no other point beats in both cost and error, cheapest first."""
    order = sorted(range(len(costs)), key=lambda i: (costs[i], errors[i]))
    front, best = [], math.inf
    for i in order:
        if math.isfinite(errors[i]) and errors[i] < best:
            front.append(i)
            best = errors[i]
    return front


def load_average() -> str:
    try:
        return " ".join(Path("/proc/loadavg").read_text().split()[:3])
    except OSError:  # pragma: no cover - not Linux
        return "n/a"
