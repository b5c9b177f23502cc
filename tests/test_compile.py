"""Which kernels a sweep compiles: only the paths its scenes use, in the parent, once.

Each sweep runs in a fresh interpreter (``sys.executable -c``), so what that process compiled
or loaded is what the sweep asked for, not what earlier tests left in this one.  The fast
tests share the session's numba cache (loading is enough to show which top-level kernel a
process asked for); the slow one starts from an empty cache and shows that the step function
of the other path is never compiled and that the forked workers compile nothing.
"""
from __future__ import annotations

import dataclasses
import json
import os
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest

from drumsweep import engine
from drumsweep.config import Scene, scene_with
from drumsweep.scene import resolve

ONE_PARTICLE = {"name": "one", "scene": {"time": {"end": 0.2}},
                "sweep": {"kind": "grid", "drum.omega": [5.0, 10.0, 20.0, 30.0]}, "output": {"trajectory": False}}
TWO_PARTICLES = {"name": "two", "scene": {"particles": {"count": 2}, "time": {"end": 0.2, "settle_time": 0.01}},
                 "sweep": {"kind": "grid", "drum.omega": [5.0, 10.0, 20.0, 30.0]}, "output": {"trajectory": False}}

#: Runs a sweep with -j 2 (forked workers) and prints, as JSON, the kernels this process holds
#: compiled code of and the outermost numba compiles of the parent and of the workers.
SWEEP_IN_FRESH_PROCESS = textwrap.dedent("""
    import json, multiprocessing, os, sys, time
    from numba.core import event
    log = sys.argv[3]

    class Outermost(event.Listener):
        depth = 0
        def on_start(self, ev):
            self.depth += 1
        def on_end(self, ev):
            self.depth -= 1
            if self.depth == 0:
                with open(log, "a") as out:
                    out.write(json.dumps([os.getpid(), multiprocessing.current_process().name,
                                          ev.data["dispatcher"].py_func.__name__]) + "\\n")

    event.register("numba:compile", Outermost())
    from drumsweep import kernels as k
    from drumsweep.config import parse_config
    from drumsweep.sweep import execute
    report = execute(parse_config(json.loads(sys.argv[1])), sys.argv[2], jobs=2, progress=False, pool="fork")
    held = sorted(name for name, d in vars(k).items() if getattr(d, "signatures", None))
    print(json.dumps({"pid": os.getpid(), "held": held, "runs": report.runs_done, "failed": report.runs_failed}))
""")


def sweep_in_fresh_process(config: dict, tmp_path: Path, cache: Path | None = None) -> dict:
    log = tmp_path / "compiles.jsonl"
    log.write_text("")
    env = dict(os.environ)
    if cache is not None:
        env["NUMBA_CACHE_DIR"] = str(cache)
    done = subprocess.run([sys.executable, "-c", SWEEP_IN_FRESH_PROCESS, json.dumps(config), str(tmp_path / "out"),
                           str(log)], env=env, capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout.strip().splitlines()[-1])
    compiles = [json.loads(line) for line in log.read_text().splitlines()]
    result["parent_compiled"] = sorted({name for pid, _, name in compiles if pid == result["pid"]})
    result["helper_compiled"] = sorted({name for _, process, name in compiles if process == engine.COMPILE_HELPER})
    result["workers_compiled"] = sorted({name for pid, process, name in compiles
                                         if pid != result["pid"] and process != engine.COMPILE_HELPER})
    return result


def test_kernel_path_keys_one_or_many_steady_or_ramp():
    one = resolve(Scene())
    many = resolve(scene_with(Scene(), {"particles.count": 3}))
    ramp = resolve(scene_with(Scene(), {"drum.spin_up_time": 1.0, "drum.spin_down_time": 1.0}))
    spin_up = resolve(scene_with(Scene(), {"drum.spin_up_time": 1.0}))
    paper = ("LinearNormal", "ViscousShear", "NoRolling", "Monodisperse")
    assert engine.kernel_path(one) == ("one", "steady", *paper)
    assert engine.kernel_path(many) == ("many", "steady", *paper)
    assert engine.kernel_path(ramp) == ("one", "ramp", *paper)
    spring = resolve(scene_with(Scene(), {"contact.tangential": "spring"}))
    assert engine.kernel_path(spring) == ("one", "steady", "LinearNormal", "SpringShear", "NoRolling", "Monodisperse")
    sized = resolve(scene_with(Scene(), {"particles.count": 3,
                                         "particles.size_distribution": {"kind": "uniform", "spread": 0.1}}))
    assert engine.kernel_path(sized) == ("many", "steady", *paper[:3], "Polydisperse")
    assert engine.kernel_path(spin_up) == ("one", "steady", *paper)  # no ramp down: no ramp thresholds
    # one scene per key, the first; scenes of equal key differ only in values the kernels read
    other_omega = dataclasses.replace(one, omega=30.0)
    assert engine.representatives([one, many, other_omega, ramp, many]) == [one, many, ramp]
    # every key of the paper's laws has its time-loop kernel, and warm_up's scenes cover them
    assert {engine.kernel_path(s) for s in engine.path_scenes()} == {(a, b, *paper) for a in engine.KERNELS
                                                                    for b in ("steady", "ramp")}


def test_short_compile_run_keeps_the_physics_and_cuts_the_time():
    scene = resolve(scene_with(Scene(), {"particles.count": 4, "drum.omega": 12.0}))
    short = engine._short(scene)
    assert short.n_steps == short.n_steps_cap == 2 * scene.steps_per_sample
    assert short.settle_time <= scene.sample_interval
    assert engine.kernel_path(short) == engine.kernel_path(scene)
    assert (short.dt, short.omega, short.count, short.rotating) == (scene.dt, scene.omega, scene.count,
                                                                    scene.rotating)


def test_one_particle_sweep_loads_only_the_one_particle_kernel(tmp_path):
    result = sweep_in_fresh_process(ONE_PARTICLE, tmp_path)
    assert (result["runs"], result["failed"]) == (4, 0)
    assert "integrate_one" in result["held"]
    assert "integrate_many" not in result["held"] and "advance_many" not in result["held"]
    assert result["workers_compiled"] == []


def test_many_particle_sweep_loads_only_the_many_particle_kernel(tmp_path):
    result = sweep_in_fresh_process(TWO_PARTICLES, tmp_path)
    assert (result["runs"], result["failed"]) == (4, 0)
    assert "integrate_many" in result["held"]
    assert "integrate_one" not in result["held"] and "advance_one" not in result["held"]
    assert result["workers_compiled"] == []


@pytest.mark.slow
def test_cold_one_particle_sweep_compiles_one_path_in_the_parent_only(tmp_path):
    """Empty cache: the parent compiles integrate_one at once (and, within it, its step function
    advance_one), its helper on the second core the observers, then the outcome kernels; the
    forked workers compile nothing.  ~15-50 s."""
    cache = tmp_path / "numba_cache"
    cache.mkdir()
    result = sweep_in_fresh_process(ONE_PARTICLE, tmp_path, cache)
    assert (result["runs"], result["failed"]) == (4, 0)
    assert "integrate_one" in result["parent_compiled"]
    assert "advance_one" in result["held"]  # integrate_one's callee
    # the helper's first leaf is long cached when the loop's compile reaches it, after the start's
    assert "record_sample" in result["helper_compiled"] and "integrate_one" not in result["helper_compiled"]
    assert "advance_one" not in result["helper_compiled"] + result["parent_compiled"]  # within integrate_one's
    assert "advance_many" not in result["helper_compiled"]
    assert not {"integrate_many", "advance_many", "replay_states"} & set(result["held"])
    assert result["workers_compiled"] == []
    assert any(p.name.startswith("kernels.integrate_one-") for p in cache.rglob("*.nbi"))
    assert not any(p.name.startswith("kernels.integrate_many-") for p in cache.rglob("*.nbi"))


#: In a fresh process with an empty cache: a cold compile of a scene's path (the helper on the
#: second core), then the names of the drumsweep kernels the time loop's code still calls.
CALLS_OF_A_COLD_TIME_LOOP = textwrap.dedent("""
    import json, re, sys
    from drumsweep import engine, kernels as k
    from drumsweep.config import Scene, scene_with
    from drumsweep.scene import resolve
    scene = resolve(scene_with(Scene(), json.loads(sys.argv[1])))
    engine.ensure_compiled([scene])
    loop = k.integrate_one if scene.count == 1 else k.integrate_many
    ir = loop.inspect_llvm(loop.signatures[0])
    called = {m.group(1) for m in re.finditer(r"call [^@]*@_ZN9drumsweep7kernels\\d+(\\w+?)B\\d", ir)}
    print(json.dumps(sorted(called)))
""")


@pytest.mark.slow
@pytest.mark.parametrize("changes", [{}, {"particles.rotating": True}])
def test_a_cold_compile_inlines_the_one_particle_step_into_the_default_time_loop(tmp_path, changes):
    """advance_one of the paper's laws, called once per sample with a dozen arrays, is inlined
    into the one-particle time loop, whose compile compiles it (a call to one compiled
    beforehand cost the default run 0.5 us per sample); the helper's observers may stay calls.
    (With the spring law and rolling resistance LLVM keeps the larger step a call.)  ~15 s each."""
    env = {**os.environ, "NUMBA_CACHE_DIR": str(tmp_path / "numba_cache")}
    done = subprocess.run([sys.executable, "-c", CALLS_OF_A_COLD_TIME_LOOP, json.dumps(changes)], env=env,
                          capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    called = json.loads(done.stdout.strip().splitlines()[-1])
    assert "observe_state" in called  # the pattern finds the calls that remain
    assert "advance_one" not in called


#: In a fresh process: the leaves and outcome kernels of a scene's cold compile, then that
#: scene's kernels as a run calls them; prints each leaf's number of compiled signatures after each.
LEAVES_IN_FRESH_PROCESS = textwrap.dedent("""
    import json, sys
    from drumsweep import engine, kernels as k
    from drumsweep.config import Scene, scene_with
    from drumsweep.scene import resolve
    scene = resolve(scene_with(Scene(), json.loads(sys.argv[1])))
    leaves = ["advance_one", "advance_many", "settled", "periodic_oscillation", "observe_state",
              "stability_guard", "free_flight", "record_sample", "extreme_indices", "refine_extremes",
              "drum_omegas"]
    for compile_leaf in engine.leaf_compiles([scene]):  # the helper's share of a cold compile
        compile_leaf()
    engine.compile_outcome([scene])
    after_leaves = {name: len(getattr(k, name).signatures) for name in leaves}
    engine._start_leaf_compiler = lambda scenes: None
    engine.ensure_compiled([scene])
    after_run = {name: len(getattr(k, name).signatures) for name in leaves}
    print(json.dumps([after_leaves, after_run]))
""")


@pytest.mark.parametrize("changes", [
    {},
    {"particles.count": 2, "drum.spin_up_time": 0.001, "drum.spin_down_time": 0.001, "contact.tangential": "spring"},
])
def test_compile_helper_compiles_the_signatures_a_run_uses(changes):
    """The helper's leaves are the code the time loop and the outcome load: a run adds no second
    signature to any of them (else the helper's work would be wasted, silently); the
    one-particle step function is not among them."""
    done = subprocess.run([sys.executable, "-c", LEAVES_IN_FRESH_PROCESS, json.dumps(changes)], capture_output=True,
                          text=True, timeout=600)
    assert done.returncode == 0, done.stderr
    after_leaves, after_run = json.loads(done.stdout.strip().splitlines()[-1])
    one = changes.get("particles.count", 1) == 1
    # the one-particle step is the time loop's to compile (once, inlined; loaded from the cache
    # the loop needs no advance_one at all); the N-particle step is a leaf
    assert after_leaves["advance_one"] == 0 and after_run["advance_one"] <= (1 if one else 0)
    assert after_leaves["advance_many"] == after_run["advance_many"] == (0 if one else 1)
    assert {**after_run, "advance_one": 0} == after_leaves
    assert after_leaves["drum_omegas"] == (1 if "drum.spin_down_time" in changes else 0)
    assert all(after_leaves[name] == 1 for name in ("settled", "periodic_oscillation", "observe_state",
                                                     "stability_guard", "free_flight", "record_sample",
                                                     "extreme_indices", "refine_extremes"))


def test_loading_a_kernel_answers_numbas_blas_check_without_importing_scipy_linalg():
    """numba's first kernel load checks for BLAS by importing scipy.linalg.cython_blas, whose
    package import costs ~0.5 s; ``numba_startup`` loads the extension alone beforehand.  In a
    fresh process: a kernel runs, numba sees BLAS, scipy.linalg was not imported, and importing
    it afterwards still works."""
    script = textwrap.dedent("""
        import sys
        from drumsweep import kernels
        assert kernels.wrap_angle(7.0) == kernels.wrap_angle.py_func(7.0)
        import numba.np.arraymath
        print(numba.np.arraymath._HAVE_BLAS, "scipy.linalg" in sys.modules)
        import scipy.linalg
        print(float(scipy.linalg.solve([[2.0]], [1.0])[0]))
    """)
    done = subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, timeout=300)
    assert done.returncode == 0, done.stderr
    assert done.stdout.split() == ["True", "False", "0.5"], done.stdout
