"""Which kernels a sweep compiles: only the paths its scenes use, in the parent, once.

Each sweep runs in a fresh interpreter (``sys.executable -c``), so what that process compiled
or loaded is what the sweep asked for, not what earlier tests left in this one.  The fast
tests share the session's numba cache (loading is enough to show which top-level kernel a
process asked for); the slow ones start from an empty cache: the parent compiles, says so once,
and the forked workers compile nothing.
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

from drumsweep import compilation, engine
from drumsweep.config import Scene, scene_with
from drumsweep.scene import resolve

ONE_PARTICLE = {"name": "one", "scene": {"time": {"end": 0.2}},
                "sweep": {"kind": "grid", "drum.omega": [5.0, 10.0, 20.0, 30.0]}, "output": {"trajectory": False}}
TWO_PARTICLES = {"name": "two", "scene": {"particles": {"count": 2}, "time": {"end": 0.2, "settle_time": 0.01}},
                 "sweep": {"kind": "grid", "drum.omega": [5.0, 10.0, 20.0, 30.0]}, "output": {"trajectory": False}}

#: Runs a sweep with -j 2 (forked workers) and prints, as JSON, the kernels this process holds
#: compiled code of and the outermost numba compiles of the parent and of the workers.
SWEEP_IN_FRESH_PROCESS = textwrap.dedent("""
    import json, os, sys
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
                    out.write(json.dumps([os.getpid(), ev.data["dispatcher"].py_func.__name__]) + "\\n")

    event.register("numba:compile", Outermost())
    from drumsweep import kernels as k
    from drumsweep.config import parse_config
    from drumsweep.sweep import execute
    result = execute(parse_config(json.loads(sys.argv[1])), sys.argv[2], jobs=2, progress=False, pool="fork")
    held = sorted(name for name, d in vars(k).items() if getattr(d, "signatures", None))
    print(json.dumps({"pid": os.getpid(), "held": held, "runs": result.runs_done, "failed": result.runs_failed}))
""")


def sweep_in_fresh_process(config: dict, tmp_path: Path, cache: Path | None = None) -> dict:
    tmp_path.mkdir(parents=True, exist_ok=True)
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
    result["parent_compiled"] = sorted({name for pid, name in compiles if pid == result["pid"]})
    result["workers_compiled"] = sorted({name for pid, name in compiles if pid != result["pid"]})
    result["notices"] = done.stderr.count(compilation.NOTICE)
    return result


def test_kernel_path_keys_one_or_many_steady_or_ramp():
    one = resolve(Scene())
    many = resolve(scene_with(Scene(), {"particles.count": 3}))
    ramp = resolve(scene_with(Scene(), {"drum.spin_up_time": 1.0, "drum.spin_down_time": 1.0}))
    spin_up = resolve(scene_with(Scene(), {"drum.spin_up_time": 1.0}))
    paper = ("LinearNormal", "ViscousShear", "NoRolling", "AbsoluteLoad", "Shell(SmoothShell, Unmetered)",
             "Monodisperse")
    assert compilation.kernel_path(one) == ("one", "steady", *paper)
    assert compilation.kernel_path(many) == ("many", "steady", *paper)
    assert compilation.kernel_path(ramp) == ("one", "ramp", *paper)
    spring = resolve(scene_with(Scene(), {"contact.tangential": "spring"}))
    assert compilation.kernel_path(spring) == ("one", "steady", "LinearNormal", "SpringShear(ConstantStiffness, "
                                               "SpringSlip)", "NoRolling", "CompressiveLoad",
                                               "Shell(SmoothShell, Unmetered)", "Monodisperse")
    # the shell is its own compiled code too: lifters, and the meter (on for beds and lifted drums)
    lifted = resolve(scene_with(Scene(), {"drum.lifters": {"count": 4, "height": 0.01, "width": 0.01}}))
    assert compilation.kernel_path(lifted)[6] == "Shell(LiftedShell, Metered)"
    metered = resolve(scene_with(Scene(), {"outcome.power": True}))
    assert compilation.kernel_path(metered)[6] == "Shell(SmoothShell, Metered)"
    # each option of a law is its own compiled code, so its own key
    lammps_rule = resolve(scene_with(Scene(), {"contact.tangential": "spring",
                                               "contact.slip_rule": "spring_and_dashpot"}))
    assert compilation.kernel_path(lammps_rule)[3] == "SpringShear(ConstantStiffness, SpringAndDashpotSlip)"
    sized = resolve(scene_with(Scene(), {"particles.count": 3,
                                         "particles.size_distribution": {"kind": "uniform", "spread": 0.1}}))
    assert compilation.kernel_path(sized) == ("many", "steady", *paper[:5], "Polydisperse")
    assert compilation.kernel_path(spin_up) == ("one", "steady", *paper)  # no ramp down: no ramp thresholds
    # one scene per key, the first; scenes of equal key differ only in values the kernels read
    other_omega = dataclasses.replace(one, omega=30.0)
    assert compilation.representatives([one, many, other_omega, ramp, many]) == [one, many, ramp]
    # every key of the paper's laws has its time-loop kernel, and warm_up's scenes cover them
    bed = (*paper[:4], "Shell(SmoothShell, Metered)", *paper[5:])  # a bed's shell is metered by default
    assert {compilation.kernel_path(s) for s in compilation.path_scenes()} == {
        (a, b, *(bed if a == "bed" else paper)) for a in engine.KERNELS for b in ("steady", "ramp")}


def test_short_compile_run_keeps_the_physics_and_cuts_the_time():
    scene = resolve(scene_with(Scene(), {"particles.count": 4, "drum.omega": 12.0}))
    short = compilation.short_scene(scene)
    assert short.n_steps == short.n_steps_cap == 2 * scene.steps_per_sample
    assert short.settle_time <= scene.sample_interval
    assert compilation.kernel_path(short) == compilation.kernel_path(scene)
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
def test_cold_sweep_compiles_one_path_in_the_parent_says_so_once_and_not_when_warm(tmp_path):
    """Empty cache: the parent compiles integrate_one (and, within it, advance_one) and prints the
    notice once; the forked workers compile nothing; the same sweep on the filled cache loads
    silently."""
    cache = tmp_path / "numba_cache"
    cache.mkdir()
    cold = sweep_in_fresh_process(ONE_PARTICLE, tmp_path / "cold", cache)
    assert (cold["runs"], cold["failed"]) == (4, 0)
    assert "integrate_one" in cold["parent_compiled"] and "advance_one" in cold["held"]
    assert "advance_one" not in cold["parent_compiled"]  # compiled within integrate_one's compile
    assert not {"integrate_many", "advance_many", "replay_states"} & set(cold["held"])
    assert cold["workers_compiled"] == []
    assert cold["notices"] == 1
    assert any(p.name.startswith("kernels.integrate_one-") for p in cache.rglob("*.nbi"))
    assert not any(p.name.startswith("kernels.integrate_many-") for p in cache.rglob("*.nbi"))
    warm = sweep_in_fresh_process(ONE_PARTICLE, tmp_path / "warm", cache)
    assert warm["parent_compiled"] == [] and warm["notices"] == 0


#: In a fresh process with an empty cache: a cold compile of a scene's path, then the names of
#: the drumsweep kernels the time loop's code still calls.
CALLS_OF_A_COLD_TIME_LOOP = textwrap.dedent("""
    import json, re, sys
    from drumsweep import compilation, kernels as k
    from drumsweep.config import Scene, scene_with
    from drumsweep.scene import resolve
    scene = resolve(scene_with(Scene(), json.loads(sys.argv[1])))
    compilation.ensure_compiled([scene], notice=None)
    loop = k.integrate_one if scene.count == 1 else k.integrate_many
    ir = loop.inspect_llvm(loop.signatures[0])
    called = {m.group(1) for m in re.finditer(r"call [^@]*@_ZN9drumsweep7kernels\\d+(\\w+?)B\\d", ir)}
    print(json.dumps(sorted(called)))
""")


@pytest.mark.slow
@pytest.mark.parametrize("changes", [{}, {"particles.rotating": True}])
def test_a_cold_compile_inlines_the_one_particle_step_into_the_default_time_loop(tmp_path, changes):
    """advance_one, called once per sample with a dozen arrays, is compiled within integrate_one's
    own compile, so LLVM inlines it: the loop's code calls no advance_one."""
    cache = tmp_path / "numba_cache"
    cache.mkdir()
    done = subprocess.run([sys.executable, "-c", CALLS_OF_A_COLD_TIME_LOOP, json.dumps(changes)],
                          env={**os.environ, "NUMBA_CACHE_DIR": str(cache)}, capture_output=True, text=True,
                          timeout=600)
    assert done.returncode == 0, done.stderr
    called = json.loads(done.stdout.strip().splitlines()[-1])
    assert "advance_one" not in called
    assert "observe_state" in called  # the state observer stays a call: the regex does find calls
