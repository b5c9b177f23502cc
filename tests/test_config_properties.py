"""drumsweep.config under generated input: every config runs or is refused in one line, exit 2.

Hypothesis builds configs field by field from the schema itself: most fields left out or given
a sane value, a few given something nasty (NaN, infinities, 1e308, 5e-324, huge integers, text,
lists, mappings, None), whole groups replaced by the wrong type, unknown keys at any depth,
sweep blocks of every kind with nasty values and ranges.  ``drumsweep check`` runs each one in
this process through click's CliRunner.  The property: exit 0 (valid), or exit 2 with lines
``error: <file>: <dotted key>: <reason>`` and never a traceback.  A few valid, tiny configs are
also run (``drumsweep run``): they end 0 or, for a failed single run, 1, never with a traceback.

Generated cases find what hand-written ones miss (the hand-written ones live in test_config.py).
In CI (``CI`` set) the examples are derandomized, so a run there is reproducible.
"""
from __future__ import annotations

import math
import os
import re
import typing
from pathlib import Path

import pytest
import yaml
from click.testing import CliRunner
from pydantic import BaseModel

hypothesis = pytest.importorskip("hypothesis")
from hypothesis import HealthCheck, given, settings  # noqa: E402
from hypothesis import strategies as st  # noqa: E402

from drumsweep import config as cfg  # noqa: E402
from drumsweep.cli import main  # noqa: E402

CI = bool(os.environ.get("CI"))
#: examples of the slow property (drumsweep check in-process each) and of the fast tier's share
CHECK_EXAMPLES = int(os.environ.get("N_EX", 2000))
FAST_EXAMPLES = 120
RUN_EXAMPLES = 12

# --------------------------------------------------------------------------- the schema's leaves


def _leaves(model: type[BaseModel], prefix: str = "") -> dict[str, typing.Any]:
    """Dotted key -> annotation of every field of ``model`` and the models below it."""
    out: dict[str, typing.Any] = {}
    for name, field in model.model_fields.items():
        kind = field.annotation
        if isinstance(kind, type) and issubclass(kind, BaseModel):
            out.update(_leaves(kind, f"{prefix}{name}."))
        else:
            out[f"{prefix}{name}"] = kind
    return out


SCENE_LEAVES = _leaves(cfg.Scene)


def _optional_model_leaves(leaves: dict[str, typing.Any]) -> set[str]:
    """The keys below the leaves that are an optional model (``particles.size_distribution``)."""
    out = set()
    for key, kind in leaves.items():
        for member in typing.get_args(kind):
            if isinstance(member, type) and issubclass(member, BaseModel):
                out |= {f"{key}.{sub}" for sub in _leaves(member)}
    return out


#: every dotted key a message may name: the scene's, the sweep models', the output's
KNOWN_KEYS = (
    {f"scene.{k}" for k in SCENE_LEAVES} | set(SCENE_LEAVES)
    | {f"scene.{k}" for k in _optional_model_leaves(SCENE_LEAVES)}
    | {f"scene.{k.rsplit('.', 1)[0]}" for k in SCENE_LEAVES if "." in k}
    | {f"sweep.{k}" for m in (cfg.CriticalOmegaSweep, cfg.CriticalNSweep, cfg.HysteresisSweep)
       for k in _leaves(m)}
    | {f"sweep.{k.split('.')[0]}" for m in (cfg.CriticalOmegaSweep, cfg.CriticalNSweep, cfg.HysteresisSweep)
       for k in _leaves(m)}
    | {f"output.{k}" for k in _leaves(cfg.Output)} | {"name", "scene", "sweep", "output", "sweep.kind"}
)

#: sane values per scene key: a config made only of these validates (mostly) and runs quickly
SANE = {
    "drum.diameter": st.floats(0.06, 0.2), "drum.omega": st.floats(-40.0, 40.0),
    "drum.spin_up_time": st.floats(0.0, 0.05), "drum.spin_down_time": st.floats(0.0, 0.05),
    "drum.omega_start": st.floats(0.0, 5.0),
    "particles.count": st.integers(1, 4), "particles.diameter": st.floats(0.005, 0.015),
    "particles.density": st.floats(500.0, 8000.0), "particles.rotating": st.booleans(),
    "particles.shape": st.sampled_from(["sphere", "disk"]),
    "contact.stiffness": st.floats(1e3, 1e5), "contact.restitution": st.floats(0.3, 1.0),
    "contact.wall_friction": st.floats(0.0, 1.2), "contact.friction": st.floats(0.0, 1.0),
    "contact.tangential_damping": st.one_of(st.none(), st.floats(0.5, 10.0)),
    "contact.clamp_normal_force": st.booleans(),
    "time.end": st.floats(0.005, 0.05), "time.steps_per_contact": st.floats(30.0, 100.0),
    "time.dt": st.none(), "time.sample_interval": st.floats(1e-4, 1e-3),
    "time.settle_time": st.floats(0.0, 0.02),
    "initial.angle": st.floats(-1.0, 1.0), "initial.orbital_rate": st.floats(-5.0, 5.0),
    "gravity": st.floats(0.0, 20.0), "seed": st.integers(0, 1000),
}

#: sane values of the contact laws, fills and size distributions: only `drumsweep check`ed (a
#: run of each law combination would compile a kernel path of its own, ~20 s cold)
SANE_CHECKED = {
    **SANE,
    "contact.tangential": st.sampled_from(["viscous", "spring"]),
    "contact.normal": st.sampled_from(["linear", "hertz"]),
    "contact.rolling_friction": st.one_of(st.just(0.0), st.floats(0.0, 0.5)),
    "contact.rolling_model": st.sampled_from(["constant_torque", "epsd"]),
    "contact.friction_static": st.one_of(st.none(), st.floats(0.0, 1.5)),
    "contact.wall_friction_static": st.one_of(st.none(), st.floats(0.0, 1.5)),
    "contact.tangential_stiffness": st.one_of(st.none(), st.floats(1e2, 1e5)),
    "contact.hertz_stiffness": st.one_of(st.none(), st.floats(1e4, 1e7)),
    "contact.rolling_damping": st.floats(0.0, 1.0),
    "contact.youngs_modulus": st.one_of(st.none(), st.floats(1e5, 1e9)),
    "contact.poisson_ratio": st.one_of(st.none(), st.floats(0.0, 0.49)),
    "contact.tangential_damping_ratio": st.one_of(st.none(), st.floats(0.0, 2.0)),
    "contact.slip_rule": st.sampled_from([None, "spring", "spring_and_dashpot"]),
    "contact.friction_cap": st.sampled_from([None, "absolute", "compressive"]),
    "contact.wall_speed_at": st.sampled_from(["contact", "centre"]),
    "particles.fill": st.one_of(st.none(), st.floats(0.02, 0.8)),
    "particles.size_distribution": st.one_of(st.none(), st.fixed_dictionaries({
        "kind": st.sampled_from(["uniform", "lognormal"]), "spread": st.floats(0.0, 0.6),
        "seed": st.integers(0, 10)})),
}

NASTY_FLOATS = st.one_of(
    st.sampled_from([math.nan, math.inf, -math.inf, 0.0, -0.0, 5e-324, 1e-320, 1e-300, 1e-15, 1e15,
                     1e300, 1e308, -1e308, -1.0, 2.0**63, 1e-9]),
    st.floats(allow_nan=True, allow_infinity=True),
)
NASTY = st.one_of(
    NASTY_FLOATS,
    st.integers(min_value=-(2**70), max_value=2**70),
    st.sampled_from([10**30, -1, 0, 2**63, 2**64]),
    st.text(max_size=6), st.booleans(), st.none(),
    st.lists(st.one_of(st.integers(-3, 3), NASTY_FLOATS), max_size=3),
    st.dictionaries(st.text(max_size=4), st.integers(-2, 2), max_size=2),
)


def _set(data: dict, dotted: str, value: typing.Any) -> None:
    node = data
    *groups, key = dotted.split(".")
    for part in groups:
        node = node.setdefault(part, {})
        if not isinstance(node, dict):
            return  # a group already replaced by something else
    node[key] = value


@st.composite
def values(draw, nasty_numbers: bool) -> typing.Any:
    """A sweep axis: a list or a {start, stop, num} range, possibly of nasty numbers."""
    number = NASTY_FLOATS if nasty_numbers else st.floats(0.1, 1.0)
    if draw(st.booleans()):
        return draw(st.lists(number, min_size=0 if nasty_numbers else 1, max_size=3))
    num = draw(st.one_of(st.integers(1, 3), st.sampled_from([0, -1, 10**9, 2**63, 1.5, "3"])) if nasty_numbers
               else st.integers(1, 3))
    return {"start": draw(number), "stop": draw(number), "num": num}


@st.composite
def sweeps(draw) -> typing.Any:
    nasty = draw(st.integers(0, 2)) == 0
    kind = draw(st.sampled_from(["grid", "critical_omega", "critical_n", "hysteresis"]))
    block: dict[str, typing.Any] = {"kind": kind}
    if kind == "grid":
        keys = draw(st.lists(st.sampled_from(sorted(SANE_CHECKED) + ["contact.wal", "drum", "time.end.x"]),
                             min_size=0 if nasty else 1, max_size=2, unique=True))
        for key in keys:
            if nasty:
                block[key] = draw(st.one_of(values(True), NASTY))
            else:
                sane = SANE_CHECKED[key] if key in SANE_CHECKED else st.floats(0.1, 1.0)
                block[key] = draw(st.lists(sane, min_size=1, max_size=2))
    elif kind == "critical_omega":
        block["wall_friction"] = draw(values(nasty))
        block["omega"] = {"min": 5.0, "max": 30.0, "tolerance": 5.0, "coarse_points": 3}
        if nasty:
            block["omega"][draw(st.sampled_from(["min", "max", "tolerance", "coarse_points"]))] = draw(NASTY)
    elif kind == "critical_n":
        block["wall_friction"] = draw(values(nasty))
        block["friction"] = draw(values(nasty))
        block["count"] = {"min": 2, "max": 3}
        block["seeds"] = draw(st.one_of(st.just([1]), st.just({"start": 1, "max": 2}), NASTY)) if nasty else [1]
        if nasty and draw(st.booleans()):
            block["count"][draw(st.sampled_from(["min", "max"]))] = draw(NASTY)
    else:
        block["wall_friction"] = draw(values(nasty))
        block["omega"] = {"min": 5.0, "max": 20.0, "rate": draw(NASTY) if nasty else 200.0}
    if nasty and draw(st.integers(0, 4)) == 0:
        block[draw(st.text(min_size=1, max_size=5))] = draw(NASTY)  # an unknown key
    if nasty and draw(st.integers(0, 9)) == 0:
        block.pop("kind")
    return block


@st.composite
def configs(draw) -> typing.Any:
    """A generated config (a mapping, or now and then something else at the top level)."""
    # one draw decides the rare events (fewer draws: ~2,000 configs stay within seconds)
    top, group, unknown, sweep, output = draw(st.tuples(st.integers(0, 39), st.integers(0, 9), st.integers(0, 9),
                                                        st.integers(0, 2), st.integers(0, 4)))
    if top == 0:
        return draw(NASTY)  # not a mapping at all
    data: dict[str, typing.Any] = {"scene": {}}
    if top < 20:
        data["name"] = draw(st.one_of(st.text(max_size=8), NASTY))
    for key in draw(st.lists(st.sampled_from(sorted(SANE_CHECKED)), max_size=8, unique=True)):
        _set(data["scene"], key, draw(SANE_CHECKED[key]))
    nasty = draw(st.lists(st.sampled_from(sorted(SCENE_LEAVES)), min_size=1, max_size=2, unique=True)) \
        if top < 20 else []  # half the configs have no nasty scene value
    for key in nasty:
        _set(data["scene"], key, draw(NASTY))
    if group == 0:  # a whole group of the wrong type
        name = draw(st.sampled_from(["drum", "particles", "contact", "time", "initial", "outcome"]))
        data["scene"][name] = draw(NASTY)
    if unknown == 0:  # an unknown key at some depth
        where = draw(st.sampled_from(["", "drum.", "time.", "outcome."]))
        _set(data["scene"], where + draw(st.text("abcxyz_", min_size=1, max_size=6)), 1)
    # keep the runs tiny: the end and the settling short unless set nasty on purpose
    data["scene"].setdefault("time", {})
    if isinstance(data["scene"]["time"], dict):
        data["scene"]["time"].setdefault("end", 0.02)
        data["scene"]["time"].setdefault("settle_time", 0.01)
    if sweep > 0:
        data["sweep"] = draw(sweeps())
    if output == 0:
        data["output"] = draw(st.one_of(
            st.fixed_dictionaries({"trajectory": st.booleans(),
                                   "trajectory_interval": st.one_of(st.none(), NASTY_FLOATS)}), NASTY))
    return data


# --------------------------------------------------------------------------- the property

WHOLE_FILE = ("the top level must be a mapping", "the file is empty", "not valid YAML", "not a text file")
LINE = re.compile(r"error: (?P<rest>.+)")


def _paths(data: typing.Any, prefix: str = "") -> set[str]:
    """The dotted keys of nested mappings (a message may name a key the user typed)."""
    if not isinstance(data, dict):
        return set()
    out = set()
    for key, value in data.items():
        out.add(f"{prefix}{cfg.key_part(key)}")
        out |= _paths(value, f"{prefix}{cfg.key_part(key)}.")
    return out


def _assert_refused_in_lines(output: str, path: Path, data: typing.Any) -> None:
    assert "Traceback" not in output, output
    lines = output.strip().splitlines()
    assert lines, "exit 2 without a message"
    for line in lines:
        match = LINE.fullmatch(line)
        assert match, f"not an error line: {line!r}\n{output}"
        rest = match["rest"].removeprefix(f"{path}: ")
        if rest.startswith(WHOLE_FILE):
            continue
        key = rest.split(": ", 1)[0]
        assert (key in KNOWN_KEYS or key in _paths(data) or key in _paths(_read_back(path))
                or key.startswith(("sweep.", "sweep point "))), f"names no key: {line!r}"


def _read_back(path: Path) -> typing.Any:
    """The data as YAML reads the file back: a key of line-break characters (NEL, U+2028) is
    folded to a space by the YAML reader, and the message names the key the file holds."""
    try:
        return yaml.safe_load(path.read_text())
    except yaml.YAMLError:
        return None


def _write(tmp: Path, data: typing.Any) -> Path:
    path = tmp / "generated.yaml"
    path.write_text(yaml.safe_dump(data, allow_unicode=True))
    return path


CHECKED = {"valid": 0, "refused": 0}


def _check(tmp: Path, data: typing.Any) -> None:
    path = _write(tmp, data)
    result = CliRunner().invoke(main, ["check", str(path)])
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception  # a traceback: the shrunk example is printed by hypothesis
    assert result.exit_code in (0, 2), result.output
    if result.exit_code == 2:
        _assert_refused_in_lines(result.output, path, data)
        CHECKED["refused"] += 1
    else:
        assert "valid" in result.output.splitlines()[0]
        CHECKED["valid"] += 1


_SETTINGS = {"deadline": None, "derandomize": CI, "database": None if CI else settings().database,
             "suppress_health_check": [HealthCheck.too_slow, HealthCheck.data_too_large,
                                       HealthCheck.large_base_example]}


@pytest.mark.unit
@settings(max_examples=FAST_EXAMPLES, **_SETTINGS)
@given(data=configs())
def test_generated_configs_validate_or_are_refused_in_one_line(tmp_path_factory, data):
    """The fast tier's share of the property: a few hundred configs."""
    _check(tmp_path_factory.getbasetemp(), data)


@pytest.mark.slow
@settings(max_examples=CHECK_EXAMPLES, **_SETTINGS)
@given(data=configs())
def test_thousands_of_generated_configs_validate_or_are_refused_in_one_line(tmp_path_factory, data):
    _check(tmp_path_factory.getbasetemp(), data)


@pytest.mark.unit
def test_the_generated_configs_were_both_kinds():
    """Runs after the properties (same module, in order): both outcomes were common.

    Outside CI the draw is random (about 120 configs), and a bound of 10 % on the valid ones
    failed once with 10 of 120: the bound is 5 %.
    """
    if sum(CHECKED.values()) < FAST_EXAMPLES // 2:
        pytest.skip("the property did not run in this session")
    assert CHECKED["valid"] >= 0.05 * sum(CHECKED.values()), CHECKED
    assert CHECKED["refused"] >= 0.2 * sum(CHECKED.values()), CHECKED


@st.composite
def small_valid_configs(draw) -> dict:
    data: dict[str, typing.Any] = {"name": "generated", "scene": {}}
    for key in draw(st.lists(st.sampled_from(sorted(SANE)), max_size=10, unique=True)):
        _set(data["scene"], key, draw(SANE[key]))
    data["scene"].setdefault("time", {}).update(end=0.01, settle_time=0.005)
    if draw(st.booleans()):
        data["sweep"] = {"kind": "grid", "contact.wall_friction": draw(st.lists(st.floats(0.0, 1.0), min_size=1,
                                                                                max_size=2))}
    data["output"] = {"trajectory": draw(st.booleans())}
    return data


@settings(max_examples=RUN_EXAMPLES, **_SETTINGS)
@given(data=small_valid_configs())
def test_generated_configs_that_validate_also_run(tmp_path_factory, data):
    tmp = tmp_path_factory.mktemp("run")
    path = _write(tmp, data)
    checked = CliRunner().invoke(main, ["check", str(path)])
    if checked.exit_code == 2:  # refused (e.g. the particles do not fit): fine, in one line
        _assert_refused_in_lines(checked.output, path, data)
        return
    assert checked.exit_code == 0, checked.output
    result = CliRunner().invoke(main, ["run", str(path), "-o", str(tmp / "out"), "-j", "1", "--no-progress"])
    if result.exception is not None and not isinstance(result.exception, SystemExit):
        raise result.exception
    assert "Traceback" not in result.output
    assert result.exit_code in (0, 1), result.output
    if result.exit_code == 1:  # a single run that failed: one line that says so
        assert "failed" in result.output and "sweep" not in data, result.output
    assert (tmp / "out" / "results.csv").is_file()
