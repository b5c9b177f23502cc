"""Compiling the kernels a sweep needs, once per kernel path, in the parent before it forks.

A run calls the time-loop kernel of its step path (one particle or N, ``engine.KERNELS``),
specialised by its contact laws and particle sizes, and then the outcome's kernels.
``kernel_path(scene)`` names that compiled code; ``ensure_compiled(scenes)`` compiles (or
loads from numba's on-disk cache) each distinct path once per process, by a short run of one
of its scenes, so a one-particle sweep never compiles the N-particle step.  A sweep calls it
in the parent before its workers start: forked workers inherit the code, other workers load
what the parent wrote to the cache, and no worker compiles.

When numba really compiles (its cache holds no code for the path), the first compile of the
process writes one line to stderr, ``NOTICE``; a warm cache loads silently.
"""
from __future__ import annotations

import dataclasses
import sys
import time
from collections.abc import Callable, Iterable

from . import engine
from .scene import CELL_LIST_MIN_COUNT, ResolvedScene

#: The line a process writes once when it starts compiling kernels (not when it loads them).
NOTICE = "drumsweep: compiling kernels for this machine, once (numba caches them on disk)"

#: Config changes (dotted keys) of a small scene of every kernel path of the paper's laws, for ``warm_up``.
PATH_SCENES = (
    {"particles.count": 1},
    {"particles.count": 2, "particles.rotating": True},
    {"particles.count": 1, "drum.spin_up_time": 0.001, "drum.spin_down_time": 0.001},
    {"particles.count": 2, "drum.spin_up_time": 0.001, "drum.spin_down_time": 0.001},
    {"particles.count": CELL_LIST_MIN_COUNT, "drum.diameter": 0.3, "particles.rotating": True},
    {"particles.count": CELL_LIST_MIN_COUNT, "drum.diameter": 0.3, "drum.spin_up_time": 0.001,
     "drum.spin_down_time": 0.001},
)

#: Kernel paths compiled (or loaded from the cache) in this process; a forked worker inherits them.
_COMPILED: set[tuple[str, ...]] = set()
_NOTIFIED = False


def kernel_path(scene: ResolvedScene, threads: int = 1) -> tuple[str, ...]:
    """The key of the compiled code a run of ``scene`` on ``threads`` calls: runs with equal keys
    call the same.

    (step path: "one" particle, "many" or "bed", "bed threads" if it runs on numba's threads
    (``engine.run_threads``); "ramp" if the outcome reads the ramp thresholds of a drum that ramps
    up and back down, which calls ``kernels.drum_omegas``, else "steady"; then the contact laws'
    types, which select the kernel's force code: ``engine.contact_laws``; then the sizes' type,
    "Monodisperse" or "Polydisperse": ``engine.particle_sizes``).
    """
    ramp = scene.spin_up_time > 0 and scene.spin_down_time > 0
    contact_laws = engine.contact_laws(scene)
    laws = engine.law_names(contact_laws)
    sizes = "Monodisperse" if scene.size_distribution is None else "Polydisperse"
    shell = contact_laws.shell
    path = engine.step_path(scene.count, shell)
    if engine.run_threads(scene.count, threads, shell) > 1:
        path += " threads"
    return (path, "ramp" if ramp else "steady", *laws, sizes)


def representatives(scenes: Iterable[ResolvedScene], threads: int = 1) -> list[ResolvedScene]:
    """The first scene of each distinct ``kernel_path`` (on ``threads``) among ``scenes``."""
    first: dict[tuple[str, ...], ResolvedScene] = {}
    for scene in scenes:
        first.setdefault(kernel_path(scene, threads), scene)
    return list(first.values())


def short_scene(scene: ResolvedScene) -> ResolvedScene:
    """``scene`` cut to two sample intervals and at most one of settling: the same code, no time."""
    steps = 2 * scene.steps_per_sample
    return dataclasses.replace(scene, n_steps=steps, n_steps_cap=steps, end_time=steps * scene.dt,
                               settle_time=min(scene.settle_time, scene.sample_interval))


def _write_notice() -> None:
    global _NOTIFIED
    if not _NOTIFIED:
        _NOTIFIED = True
        print(NOTICE, file=sys.stderr, flush=True)


def ensure_compiled(scenes: Iterable[ResolvedScene] | None = None,
                    notice: Callable[[], None] | None = _write_notice, threads: int = 1,
                    ) -> dict[tuple[str, ...], float]:
    """Compile (or load from numba's on-disk cache) the kernels runs of ``scenes`` on ``threads``
    call, each ``kernel_path`` once per process; None: every path of the paper's laws (``PATH_SCENES``).

    A path is compiled by a short run of its first scene (``short_scene``: start state, time
    loop and outcome, the code a real run calls and nothing else).  ``notice`` is called when
    numba starts its first real compile (a cache miss), not when it loads; None: silent.
    Returns the seconds taken by each path handled now.
    """
    from numba.core import event

    if scenes is None:
        scenes = path_scenes()
    took = {}
    missing = [scene for scene in representatives(scenes, threads) if kernel_path(scene, threads) not in _COMPILED]
    if not missing:
        return took
    listener = _first_compile_listener(notice)
    with event.install_listener("numba:compile", listener):
        for scene in missing:
            key = kernel_path(scene, threads)
            began = time.perf_counter()
            # unchecked: a scene beyond a stability limit still compiles (a benchmark times it)
            engine.run_scene(short_scene(scene), keep_trajectory=False, check_limits=False, threads=threads)
            _COMPILED.add(key)
            took[key] = time.perf_counter() - began
    return took


def _first_compile_listener(notice: Callable[[], None] | None):
    """A numba event listener (``numba.core.event``) that calls ``notice`` at the start of the
    first compile it sees."""
    from numba.core import event

    class FirstCompile(event.Listener):
        def on_start(self, _event) -> None:
            nonlocal notice
            if notice is not None:
                call, notice = notice, None
                call()

        def on_end(self, _event) -> None:
            pass

    return FirstCompile()


def path_scenes() -> list[ResolvedScene]:
    """A small scene of every kernel path of the paper's laws (``PATH_SCENES``)."""
    from .config import Scene, scene_with
    from .scene import resolve

    return [resolve(scene_with(Scene(), changes)) for changes in PATH_SCENES]


def warm_up() -> float:
    """Compile (or load from the on-disk cache) every kernel path of the paper's laws; returns seconds taken."""
    began = time.perf_counter()
    ensure_compiled()
    return time.perf_counter() - began
