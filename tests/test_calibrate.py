"""drumsweep.calibrate: parameters recovered from targets drumsweep made itself, bad targets
refused in one line, an interrupted calibration resumed to the same end, the curvature
uncertainty against its closed form."""
from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest
import yaml
from click.testing import CliRunner

from drumsweep import calibrate as cal
from drumsweep.cli import main
from drumsweep.config import ConfigError, parse_config
from drumsweep.result import format_number
from drumsweep.sweep import execute

#: The synthetic target's scene: one non-rotating particle, 3 s runs (each stops on its
#: periodic state after ~1.9 s, ~10 ms of compute).
SCENE = {"time": {"end": 3.0}}
OMEGAS = [2.0, 4.0, 6.0, 8.0]
TRUE_WALL_FRICTION = 0.52


def make_target(tmp_path, name: str, scene: dict, omegas: list[float]) -> pd.DataFrame:
    """mean_phi_deg per Omega as drumsweep computes it for ``scene``: the target a fit must recover."""
    config = parse_config({"name": name, "scene": scene, "output": {"trajectory": False},
                           "sweep": {"kind": "grid", "drum.omega": omegas}})
    out = tmp_path / f"made_{name}"
    execute(config, out, jobs=1, progress=False)
    rows = pd.read_csv(out / "results.csv")
    assert (rows["status"] == "ok").all() and (rows["state"] == "not_centrifugal").all()
    return rows[["drum.omega", "mean_phi_deg"]]


def write_config(tmp_path, calibrate: dict, scene: dict | None = None, target: pd.DataFrame | None = None,
                 name: str = "fit", extra: dict | None = None):
    if target is not None:
        target.to_csv(tmp_path / "target.csv", index=False)
    data = {"name": name, "scene": scene if scene is not None else SCENE, "output": {"trajectory": False},
            "calibrate": {"target": "target.csv", "observe": "mean_phi_deg", **calibrate}, **(extra or {})}
    path = tmp_path / f"{name}.yaml"
    path.write_text(yaml.safe_dump(data))
    return path


@pytest.fixture(scope="module")
def one_parameter(tmp_path_factory):
    """A fit of mu_w from mean_phi_deg at four drum speeds made with mu_w = 0.52, from a scene
    that says 0.4, within [0.3, 0.7]."""
    tmp = tmp_path_factory.mktemp("one_parameter")
    target = make_target(tmp, "target", {**SCENE, "contact": {"wall_friction": TRUE_WALL_FRICTION}}, OMEGAS)
    config = write_config(tmp, {"parameters": {"contact.wall_friction": {"min": 0.3, "max": 0.7}},
                                "max_evaluations": 40}, scene={**SCENE, "contact": {"wall_friction": 0.4}},
                          target=target)
    out = tmp / "out"
    result = CliRunner().invoke(main, ["calibrate", str(config), "-o", str(out), "-j", "1", "--no-progress"])
    assert result.exit_code == 0, result.output
    return {"config": config, "out": out, "target": target, "output": result.output}


def test_one_parameter_fit_recovers_the_wall_friction(one_parameter):
    out = one_parameter["out"]
    record = yaml.safe_load((out / "calibration.yaml").read_text())
    fitted = record["best"]["contact.wall_friction"]
    # mean_phi moves by ~46 deg per unit mu_w here, so 0.01 is ~0.5 deg at every point;
    # Brent stops at 1e-3 of the range (4e-4) and the target is the model itself
    assert abs(fitted - TRUE_WALL_FRICTION) < 0.01
    assert abs(fitted - TRUE_WALL_FRICTION) < 1e-3
    assert record["method"] == "bounded" and record["status"] == "done"
    table = pd.read_csv(out / "calibration.csv")
    searched = table[table["purpose"] == "search"]
    assert len(searched) <= 40 and len(table) == len(searched) + 2  # two curvature probes for one parameter
    assert record["best_loss"] == searched["loss"].min()
    # the loss is the sum of squared residuals over the four points (weights 1)
    fit = pd.read_csv(out / "fit.csv")
    assert list(fit["drum.omega"]) == OMEGAS
    assert np.allclose(fit["observed"], one_parameter["target"]["mean_phi_deg"])
    assert record["best_loss"] == pytest.approx(float(((fit["simulated"] - fit["observed"]) ** 2).sum()), rel=1e-12)
    assert (fit["residual"].abs() < 0.05).all()  # degrees
    # standard error from the curvature: finite, positive, and smaller than the fit's distance to a far point
    error = record["uncertainty"]["standard_error"]["contact.wall_friction"]
    assert 0 < error < 1e-3
    # one sweep folder per evaluation, each the target's four points
    folders = sorted(p.name for p in (out / "evaluations").iterdir())
    assert folders == [f"{i:04d}" for i in range(len(table))]
    runs = pd.read_csv(out / "evaluations" / f"{record['best_evaluation']:04d}" / "results.csv")
    assert sorted(runs["drum.omega"]) == OMEGAS


def test_best_yaml_runs_the_best_fit_again(one_parameter, tmp_path):
    out = one_parameter["out"]
    best = yaml.safe_load((out / "best.yaml").read_text())
    record = yaml.safe_load((out / "calibration.yaml").read_text())
    assert best["scene"]["contact"]["wall_friction"] == record["best"]["contact.wall_friction"]
    assert best["sweep"] == {"kind": "grid", "drum.omega": OMEGAS} and "calibrate" not in best
    rerun = tmp_path / "rerun"
    result = CliRunner().invoke(main, ["run", str(out / "best.yaml"), "-o", str(rerun), "-j", "1", "--no-progress"])
    assert result.exit_code == 0, result.output
    again = pd.read_csv(rerun / "results.csv").sort_values("drum.omega")
    fit = pd.read_csv(out / "fit.csv")
    assert np.array_equal(again["mean_phi_deg"].to_numpy(), fit["simulated"].to_numpy())  # deterministic


def test_summary_and_plot_of_a_calibration_folder(one_parameter):
    out = one_parameter["out"]
    summary = CliRunner().invoke(main, ["summary", str(out)])
    assert summary.exit_code == 0, summary.output
    record = yaml.safe_load((out / "calibration.yaml").read_text())
    line = next(s for s in summary.output.splitlines() if s.strip().startswith("contact.wall_friction"))
    assert f"{record['best']['contact.wall_friction']!r}"[:8] in line and "+-" in line
    assert "loss (weighted sum of squared residuals)" in summary.output
    assert summary.output.count("\n") >= 4 + len(OMEGAS)  # the per-point residual table
    as_csv = CliRunner().invoke(main, ["summary", str(out), "--format", "csv"])
    assert as_csv.exit_code == 0 and as_csv.output.splitlines()[0].startswith("drum.omega,observed,weight,simulated")
    plotted = CliRunner().invoke(main, ["plot", str(out), "-o", str(out / "replot")])
    assert plotted.exit_code == 0, plotted.output
    assert sorted(p.name for p in (out / "replot").iterdir()) == ["calibration_fit.png", "calibration_loss.png"]
    assert (out / "figures" / "calibration_fit.png").stat().st_size > 5000  # drawn by the calibrate command


def test_rerun_of_a_finished_calibration_computes_nothing(one_parameter):
    out = one_parameter["out"]
    before = (out / "calibration.csv").read_text()
    result = CliRunner().invoke(main, ["calibrate", str(one_parameter["config"]), "-o", str(out), "-j", "1",
                                       "--no-progress"])
    assert result.exit_code == 0, result.output
    assert "(0 computed," in result.output
    assert (out / "calibration.csv").read_text() == before


def test_interrupted_calibration_resumes_to_the_same_end(tmp_path, monkeypatch, one_parameter):
    """Ctrl-C during the 4th evaluation; the rerun reuses the 3 finished ones and ends with the
    same evaluations, losses and best value as the uninterrupted calibration."""
    import drumsweep.sweep

    config = one_parameter["config"]
    out = tmp_path / "interrupted"
    real = drumsweep.sweep.execute
    calls = []

    def interrupted(*args, **kwargs):
        calls.append(1)
        if len(calls) == 4:
            raise KeyboardInterrupt
        return real(*args, **kwargs)

    monkeypatch.setattr(drumsweep.sweep, "execute", interrupted)
    result = CliRunner().invoke(main, ["calibrate", str(config), "-o", str(out), "-j", "1", "--no-progress"])
    assert result.exit_code == 130, result.output
    assert len(pd.read_csv(out / "calibration.csv")) == 3
    monkeypatch.setattr(drumsweep.sweep, "execute", real)
    result = CliRunner().invoke(main, ["calibrate", str(config), "-o", str(out), "-j", "1", "--no-progress"])
    assert result.exit_code == 0, result.output
    assert "3 reused" in result.output
    columns = ["evaluation", "purpose", "contact.wall_friction", "loss"]
    resumed = pd.read_csv(out / "calibration.csv")[columns]
    uninterrupted = pd.read_csv(one_parameter["out"] / "calibration.csv")[columns]
    pd.testing.assert_frame_equal(resumed, uninterrupted)


def test_a_folder_of_another_calibration_is_refused(one_parameter, tmp_path):
    target = one_parameter["target"].copy()
    target["mean_phi_deg"] += 1.0
    config = write_config(tmp_path, {"parameters": {"contact.wall_friction": {"min": 0.3, "max": 0.7}}},
                          target=target)
    result = CliRunner().invoke(main, ["calibrate", str(config), "-o", str(one_parameter["out"]), "--no-progress"])
    assert result.exit_code == 2
    assert result.output.strip().splitlines() == [
        f"error: {one_parameter['out']}: holds a calibration of another config or target; choose another -o or "
        "remove the folder"]


@pytest.mark.slow
def test_two_parameter_fit_recovers_wall_friction_and_tangential_damping(tmp_path):
    """mean_phi_deg at Omega = 0.5 ... 8 rad/s made with mu_w = 0.52, gamma_s = 0.2 N s/m.

    gamma_s sets how far a particle creeps at low Omega (at 0.5 rad/s the wall moves at
    25 mm/s, and gamma_s |v| ~ mu_w f_n there, so <phi> goes from 5.6 to 27.5 deg as gamma_s
    goes from 0.05 to 0.5), mu_w the angle at every Omega: both matter.  From (0.4, 0.3) the
    default search (differential evolution, then Nelder-Mead) with 40 evaluations reaches
    (0.5211, 0.19975) (measured); the test asks for 0.005 in each, 1/80 of each range, where
    <phi> is within ~0.25 deg of the target at every point.
    """
    true = {"wall_friction": TRUE_WALL_FRICTION, "tangential_damping": 0.2}
    target = make_target(tmp_path, "target2", {**SCENE, "contact": true}, [0.5, 1.0, 2.0, 4.0, 8.0])
    config = write_config(tmp_path, {"parameters": {"contact.wall_friction": {"min": 0.3, "max": 0.7},
                                                    "contact.tangential_damping": {"min": 0.1, "max": 0.5}},
                                     "max_evaluations": 40},
                          scene={**SCENE, "contact": {"wall_friction": 0.4, "tangential_damping": 0.3}},
                          target=target, name="two")
    out = tmp_path / "out2"
    result = CliRunner().invoke(main, ["calibrate", str(config), "-o", str(out), "-j", "1", "--no-progress"])
    assert result.exit_code == 0, result.output
    record = yaml.safe_load((out / "calibration.yaml").read_text())
    assert record["method"] == "differential_evolution+nelder-mead"
    assert abs(record["best"]["contact.wall_friction"] - true["wall_friction"]) < 0.005
    assert abs(record["best"]["contact.tangential_damping"] - true["tangential_damping"]) < 0.005
    errors = record["uncertainty"]["standard_error"]
    assert all(0 < errors[k] < 0.005 for k in errors)
    # Nelder-Mead alone from the same start slides onto the gamma_s plateau (measured: mu_w 0.493,
    # gamma_s at the bound 0.5, loss ~26 against ~0.01): the reason for the global phase
    assert record["best_loss"] < 0.1


@pytest.mark.slow
def test_categorical_choice_is_fitted_by_enumeration(tmp_path):
    """particles.rotating: [true, false] with mu_w: each choice is fitted, the one that made
    the target (false) wins with mu_w recovered."""
    target = make_target(tmp_path, "target3", {**SCENE, "contact": {"wall_friction": TRUE_WALL_FRICTION}}, OMEGAS)
    config = write_config(tmp_path, {"parameters": {"particles.rotating": {"choices": [True, False]},
                                                    "contact.wall_friction": {"min": 0.3, "max": 0.7}},
                                     "max_evaluations": 20}, target=target, name="choice")
    out = tmp_path / "out3"
    result = CliRunner().invoke(main, ["calibrate", str(config), "-o", str(out), "-j", "1", "--no-progress"])
    assert result.exit_code == 0, result.output
    record = yaml.safe_load((out / "calibration.yaml").read_text())
    assert record["best"]["particles.rotating"] is False
    assert abs(record["best"]["contact.wall_friction"] - TRUE_WALL_FRICTION) < 0.01
    table = pd.read_csv(out / "calibration.csv")
    both = table[table["purpose"] == "search"].groupby("particles.rotating")["loss"].min()
    assert set(both.index) == {True, False} and both[False] < both[True]


# --------------------------------------------------------------------------- bad targets
GOOD_TARGET = "drum.omega,mean_phi_deg\n2.0,27.8\n4.0,28.7\n"
GOOD_PARAMETERS = {"contact.wall_friction": {"min": 0.3, "max": 0.7}}


@pytest.mark.unit
@pytest.mark.parametrize("case, target, calibrate, extra, expected", [
    ("missing file", None, {}, {}, "target.csv: no such target file"),
    ("empty file", "", {}, {}, "target.csv: the target file is empty"),
    ("header only", "drum.omega,mean_phi_deg\n", {}, {}, "target.csv: the target file has a header but no rows"),
    ("missing observe column", "drum.omega,phi\n2.0,27.8\n", {}, {},
     "target.csv: no column 'mean_phi_deg' (calibrate.observe)"),
    ("missing uncertainty column", GOOD_TARGET, {"uncertainty": "sigma"}, {},
     "target.csv: no column 'sigma' (calibrate.uncertainty)"),
    ("not a scene key", "drum.speed,mean_phi_deg\n2.0,27.8\n", {}, {},
     "target.csv: column drum.speed is neither a scene key (scene.drum.speed)"),
    ("a group, not a key", "drum,mean_phi_deg\n2.0,27.8\n", {}, {}, "target.csv: column drum is neither a scene key"),
    ("an outcome column", "drum.omega,amplitude_deg,mean_phi_deg\n2.0,3.0,27.8\n", {}, {},
     "target.csv: column amplitude_deg is an outcome, not a scene key"),
    ("NaN cell", "drum.omega,mean_phi_deg\n2.0,nan\n", {}, {}, "target.csv: row 1, column mean_phi_deg: empty or NaN"),
    ("empty cell", "drum.omega,mean_phi_deg\n2.0,27.8\n,28.7\n", {}, {},
     "target.csv: row 2, column drum.omega: empty or NaN"),
    ("text observed", "drum.omega,mean_phi_deg\n2.0,steep\n", {}, {},
     "target.csv: column mean_phi_deg: 'steep' is not a number"),
    ("bad key value", "drum.diameter,mean_phi_deg\n-1.0,27.8\n", {}, {},
     "target.csv: row 1, column drum.diameter:"),
    ("sigma zero", "drum.omega,mean_phi_deg,sigma\n2.0,27.8,0\n", {"uncertainty": "sigma"}, {},
     "every uncertainty (sigma) must be > 0"),
    ("unknown parameter", GOOD_TARGET, {"parameters": {"contact.wall_fiction": {"min": 0.3, "max": 0.7}}}, {},
     "calibrate.parameters.contact.wall_fiction: no such scene key"),
    ("parameter is swept", GOOD_TARGET, {"parameters": {"drum.omega": {"min": 1.0, "max": 9.0}}}, {},
     "calibrate.parameters.drum.omega: is a column of the target"),
    ("integer parameter", GOOD_TARGET, {"parameters": {"particles.count": {"min": 1, "max": 3}}}, {},
     "calibrate.parameters.particles.count: scene.particles.count is not a real number"),
    ("min >= max", GOOD_TARGET, {"parameters": {"contact.wall_friction": {"min": 0.7, "max": 0.3}}}, {},
     "calibrate.parameters.contact.wall_friction: min (0.7) must be below max (0.3)"),
    ("bound out of range", GOOD_TARGET, {"parameters": {"contact.restitution": {"min": 0.5, "max": 1.5}}}, {},
     "calibrate.parameters.contact.restitution: 1.5 cannot be run"),
    ("not an outcome", GOOD_TARGET, {"observe": "phi_mean"}, {}, "calibrate.observe: 'phi_mean' is not a numeric"),
    ("text outcome", "drum.omega,regime\n2.0,I\n", {"observe": "regime"}, {},
     "calibrate.observe: 'regime' is not a numeric outcome"),
    ("omega_c without its sweep", "wall_friction,omega_c\n0.9,16\n", {"observe": "omega_c"}, {},
     "calibrate.observe: omega_c needs a sweep block of kind critical_omega"),
    ("grid with a sweep block", GOOD_TARGET, {}, {"sweep": {"kind": "grid", "drum.omega": [1.0]}},
     "sweep: calibrating mean_phi_deg runs the target's points"),
])
def test_bad_targets_are_refused_in_one_line(tmp_path, case, target, calibrate, extra, expected):
    if target is not None:
        (tmp_path / "target.csv").write_text(target)
    config = write_config(tmp_path, {"parameters": GOOD_PARAMETERS, **calibrate}, extra=extra)
    out = tmp_path / "out"
    result = CliRunner().invoke(main, ["calibrate", str(config), "-o", str(out), "--no-progress"])
    assert result.exit_code == 2, (case, result.output)
    lines = result.output.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and expected in lines[0], (case, lines)
    assert not out.exists()  # refused before anything is written


@pytest.mark.unit
def test_a_critical_omega_target_needs_its_wall_friction_column(tmp_path):
    (tmp_path / "target.csv").write_text("friction,omega_c\n0.0,16\n")
    config = write_config(tmp_path, {"observe": "omega_c", "parameters": {"contact.restitution": {"min": 0.5,
                                                                                               "max": 0.95}}},
                          extra={"sweep": {"kind": "critical_omega", "wall_friction": [0.9]}})
    result = CliRunner().invoke(main, ["calibrate", str(config), "--no-progress"])
    assert result.exit_code == 2
    assert "column friction: a critical_omega target has the columns wall_friction" in result.output


# --------------------------------------------------------------------------- loss and uncertainty
def _target(observed, weights, absolute, points=None) -> cal.Target:
    observed = np.asarray(observed, dtype=float)
    points = points if points is not None else [(float(i),) for i in range(len(observed))]
    return cal.Target(path=None, frame=None, observe="y", keys=("x",), sweep_keys=("x",), points=points,
                      observed=observed, weights=np.asarray(weights, dtype=float), absolute_weights=absolute,
                      kind="grid", sha256="")


@pytest.mark.unit
def test_loss_weights_and_missing_points():
    target = _target([1.0, 2.0, 4.0], [1.0, 4.0, 0.25], absolute=True)
    loss, missing = cal.loss_of(np.array([1.5, 2.0, np.nan]), target, penalty=3.0)
    # 1 * 0.5^2 + 4 * 0 + 0.25 * 3^2 (the missing point counts with the penalty residual)
    assert loss == pytest.approx(0.25 + 0.0 + 2.25, rel=1e-15) and missing == 1
    calibrate = parse_config({"calibrate": {"target": "t.csv", "observe": "mean_phi_deg",
                                            "parameters": GOOD_PARAMETERS}}).calibrate
    assert cal.missing_residual(calibrate, target) == pytest.approx(10 * np.std([1.0, 2.0, 4.0]), rel=1e-15)
    assert cal.missing_residual(calibrate, _target([5.0, 5.0], [1, 1], False)) == 1.0


@pytest.mark.unit
@pytest.mark.parametrize("absolute", [True, False])
def test_gauss_newton_matches_linear_least_squares(absolute):
    """Residuals linear in p, s_i(p) = a_i p + b_i: the standard error of the weighted fit is
    1 / sqrt(sum w a^2) with absolute weights, times sqrt(L / (n - 1)) otherwise; central
    differences are exact for a linear model."""
    a = np.array([1.0, 2.0, -0.5, 3.0])
    b = np.array([0.1, -0.3, 0.2, 0.0])
    sigma = np.array([0.5, 1.0, 0.25, 2.0])
    noise = np.array([0.2, -0.1, 0.05, 0.3])
    p_true = 0.4
    observed = a * p_true + b + noise
    w = 1 / sigma**2
    p_hat = float(np.sum(w * a * (observed - b)) / np.sum(w * a * a))  # the weighted least-squares optimum
    target = _target(observed, w, absolute)
    bounds = cal.Bounds(["p"], np.array([0.0]), np.array([1.0]))

    def evaluate(values):
        simulated = a * values[0] + b
        loss, missing = cal.loss_of(simulated, target, 1.0)
        return cal.Evaluation(0, {"p": values[0]}, loss, missing, "uncertainty", 0.0, simulated)

    best = evaluate([p_hat])
    result = cal.gauss_newton(target, 1.0, best, bounds, 0.01, evaluate)
    expected = 1 / math.sqrt(np.sum(w * a * a))
    if not absolute:
        expected *= math.sqrt(best.loss / (len(a) - 1))
    assert result["standard_error"]["p"] == pytest.approx(expected, rel=1e-6)
    assert result["correlation"] == [[pytest.approx(1.0)]]


@pytest.mark.unit
def test_candidates_read_back_unchanged():
    """A candidate is rounded to 12 significant digits and calibration.csv holds its shortest
    round-trip text (``result.format_number``), so a resumed search finds it again bit for bit."""
    bounds = cal.Bounds(["a", "b"], np.array([0.3, 1e-3]), np.array([0.7, 2e-3]))
    values = bounds.values([1 / 3, 0.7071067811865476])
    assert values == [float(f"{v:.12g}") for v in values]
    assert [float(format_number(v)) for v in values] == values


@pytest.mark.unit
@pytest.mark.parametrize("name,observe,rows", [("calibrate_fig3a", "omega_c", 22), ("calibrate_fig6b", "n_c", 7)])
def test_the_paper_calibrations_load_their_targets(name, observe, rows):
    """The shipped calibrations of the paper's Fig. 3a and 6b: their targets load (the paper's
    digitised points), with the keys their critical sweeps replace and the weights they state."""
    from pathlib import Path

    from drumsweep.config import load_config

    folder = Path(__file__).resolve().parents[1] / "configs" / "paper"
    config = load_config(folder / f"{name}.yaml")
    target = cal.load_target(config, folder)
    assert (target.observe, target.size, target.kind) == (observe, rows, config.sweep.kind)
    assert np.all(np.isfinite(target.observed)) and np.all(target.weights > 0)
    if observe == "omega_c":  # sigma = 10 % of each Omega_c: w = 1 / (0.1 Omega_c)^2
        np.testing.assert_allclose(target.weights, 1.0 / (0.1 * target.observed) ** 2, rtol=1e-3)
        assert target.observed.min() == pytest.approx(14.69) and target.observed.max() == pytest.approx(72.29)
    else:
        assert list(target.observed) == [25, 19, 16, 14, 12, 12, 12]


@pytest.mark.unit
def test_a_critical_target_is_fitted_against_one_protocol(tmp_path):
    target = tmp_path / "t.csv"
    target.write_text("wall_friction,omega_c\n0.9,15.5\n")
    data = {"sweep": {"kind": "critical_omega", "wall_friction": [0.9], "protocols": ["impulsive", "spin_up"]},
            "calibrate": {"target": str(target), "observe": "omega_c",
                          "parameters": {"contact.restitution": {"min": 0.5, "max": 0.9}}}}
    with pytest.raises(ConfigError, match="^sweep.protocols: a calibration fits one threshold per point; give one"):
        cal.load_target(parse_config(data), tmp_path)
