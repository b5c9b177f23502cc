#!/usr/bin/env python
"""The numbers of docs/calibration.md: example targets, the choice of optimiser, the paper's Fig. 2b.

    python scripts/calibration_study.py targets    # configs/calibrate_*_target.csv (seconds)
    python scripts/calibration_study.py methods    # the optimiser comparison (~2 min on 2 cores)
    python scripts/calibration_study.py fig2b      # mu_w from the paper's experimental points (~1 min)
    python scripts/calibration_study.py all        # all three, then rewrite docs/calibration.md's results

``targets`` writes the synthetic target of configs/calibrate_synthetic.yaml (mean_phi_deg at
Omega = 2, 4, 6, 8 rad/s made by drumsweep with mu_w = 0.52) and the digitised experimental
points of the paper's Fig. 2b (configs/calibrate_fig2b_target.csv).  ``methods`` fits
(mu_w, gamma_s) = (0.52, 0.2) from (0.4, 0.3) with each method at two budgets and three seeds
of the randomised one.  ``fig2b`` fits mu_w to all the experimental points and to those at
Omega >= 7 rad/s, where the paper says its mu_w = 0.47 agrees best.  Each section prints a
Markdown table; with ``all`` the tables replace the text between the markers in
docs/calibration.md.  Work goes to out/calibration_study/ (reused by run id on a rerun; delete
it to time a cold run).
"""
from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd
from paper_comparison import FIG3A_CIRCLES, FIG3A_MU, FIG3A_OMEGA, fig6b_paper

from drumsweep.calibrate import run_calibration
from drumsweep.config import load_config, parse_config
from drumsweep.sweep import execute

ROOT = Path(__file__).resolve().parent.parent
CONFIGS = ROOT / "configs"
WORK = ROOT / "out" / "calibration_study"
DOC = ROOT / "docs" / "calibration.md"
BEGIN, END = "<!-- calibration_study: begin -->", "<!-- calibration_study: end -->"

#: The filled circles of the paper's Fig. 2b (experiment, Betat et al. 1997) as the LaTeX
#: picture draws them: \put(x, y){\circle*{12}} in picture units.  The axes: x = 177 is
#: Omega = 0 and x = 952 is 20 rad/s (the paper's "Hz"); y = 179 is 15 deg and y = 945 is 35 deg.
#: The legend's marker at (851, 371) is not a point.  The paper gives no table and no error bars.
FIG2B_EXPERIMENT_PICTURE = [
    (196, 719), (197, 731), (198, 685), (200, 696), (200, 684), (201, 686), (203, 399), (204, 374),
    (207, 243), (211, 317), (214, 408), (221, 584), (226, 569), (231, 568), (235, 578), (242, 536),
    (247, 554), (258, 616), (267, 633), (271, 644), (305, 615), (311, 615), (324, 642), (333, 784),
    (344, 672), (357, 665), (375, 796), (389, 754), (402, 735), (479, 765), (503, 690), (550, 777),
    (907, 802),
]


#: Relative standard deviation given to each Fig. 3a point: the scatter between neighbouring
#: points in regime II (e.g. 25.4 and 34.4 rad/s at mu_w = 0.68 and 0.685) is of this order,
#: and with it the loss weighs both regimes alike instead of the largest Omega_c.
FIG3A_RELATIVE_SIGMA = 0.1
#: The wall frictions of the Fig. 6b target (of the paper's mu = 0.25 series): one in two of
#: its points, to keep an evaluation (a critical_n search of 3-s runs) near half a minute.
FIG6B_TARGET_MU = (0.3, 0.35, 0.4, 0.45, 0.5, 0.55, 0.6)


def fig3a_simulation() -> pd.DataFrame:
    """The paper's Fig. 3a points (scripts/paper_comparison.py digitises them; regime I, where
    no centrifugal state exists, has none): wall_friction on the paper's 0.005 grid,
    omega_c [rad/s] (1 picture unit = 0.1 rad/s), uncertainty = ``FIG3A_RELATIVE_SIGMA`` x omega_c."""
    mu = np.round(FIG3A_MU(FIG3A_CIRCLES[:, 0]) * 200) / 200
    omega = np.round(FIG3A_OMEGA(FIG3A_CIRCLES[:, 1]), 2)
    return pd.DataFrame({"wall_friction": np.round(mu, 3), "omega_c": omega,
                         "uncertainty": np.round(FIG3A_RELATIVE_SIGMA * omega, 3)})


def fig6b_points() -> pd.DataFrame:
    """The paper's Fig. 6b N_c at mu = 0.25 (``paper_comparison.fig6b_paper``) at ``FIG6B_TARGET_MU``."""
    mu, n_c = fig6b_paper(0.25)
    keep = np.isin(np.round(mu, 4), FIG6B_TARGET_MU)
    return pd.DataFrame({"wall_friction": np.round(mu[keep], 4), "friction": 0.25, "n_c": n_c[keep].astype(int)})


def fig2b_experiment() -> pd.DataFrame:
    """The digitised points: drum.omega [rad/s], mean_phi_deg [deg], rounded to the picture's
    resolution (1 unit = 0.026 rad/s, 0.026 deg)."""
    omega = [round((x - 177) / (952 - 177) * 20.0, 3) for x, _ in FIG2B_EXPERIMENT_PICTURE]
    phi = [round(15.0 + (y - 179) / (945 - 179) * 20.0, 3) for _, y in FIG2B_EXPERIMENT_PICTURE]
    return pd.DataFrame({"drum.omega": omega, "mean_phi_deg": phi})


def targets() -> str:
    config = parse_config({"name": "synthetic-target", "scene": {"contact": {"wall_friction": 0.52},
                                                                 "time": {"end": 3.0}},
                           "output": {"trajectory": False},
                           "sweep": {"kind": "grid", "drum.omega": [2.0, 4.0, 6.0, 8.0]}})
    out = WORK / "synthetic_target"
    execute(config, out, jobs=2, progress=False)
    rows = pd.read_csv(out / "results.csv")[["drum.omega", "mean_phi_deg"]]
    rows.to_csv(CONFIGS / "calibrate_synthetic_target.csv", index=False)
    fig2b_experiment().to_csv(CONFIGS / "calibrate_fig2b_target.csv", index=False)
    fig3a_simulation().to_csv(CONFIGS / "paper" / "calibrate_fig3a_target.csv", index=False)
    fig6b_points().to_csv(CONFIGS / "paper" / "calibrate_fig6b_target.csv", index=False)
    example = load_config(CONFIGS / "calibrate_synthetic.yaml")
    fit, wall = _fit("synthetic_example", example.model_dump(), CONFIGS)
    record = fit["record"]
    return ("Synthetic target (mu_w = 0.52, time.end = 3 s): "
            + ", ".join(f"{o:g} rad/s: {p:.3f} deg" for o, p in zip(rows["drum.omega"], rows["mean_phi_deg"],
                                                                     strict=True))
            + f".  `drumsweep calibrate configs/calibrate_synthetic.yaml` fits mu_w = "
            f"{record['best']['contact.wall_friction']:.5f} in {record['search_evaluations']} search evaluations "
            f"(+ 2 probes), {wall:.1f} s wall time.  Fig. 2b: {len(FIG2B_EXPERIMENT_PICTURE)} experimental points.")


def _fit(name: str, data: dict, config_dir: Path) -> tuple[dict, float]:
    began = time.perf_counter()
    report = run_calibration(parse_config(data), config_dir, WORK / name, jobs=2, progress=False)
    import yaml

    record = yaml.safe_load((WORK / name / "calibration.yaml").read_text())
    return {"report": report, "record": record}, time.perf_counter() - began


def methods() -> str:
    target = WORK / "two_parameter_target.csv"
    config = parse_config({"name": "two-target", "scene": {"contact": {"wall_friction": 0.52,
                                                                       "tangential_damping": 0.2},
                                                           "time": {"end": 3.0}},
                           "output": {"trajectory": False},
                           "sweep": {"kind": "grid", "drum.omega": [0.5, 1.0, 2.0, 4.0, 8.0]}})
    execute(config, WORK / "two_parameter_made", jobs=2, progress=False)
    pd.read_csv(WORK / "two_parameter_made" / "results.csv")[["drum.omega", "mean_phi_deg"]].to_csv(target,
                                                                                                  index=False)
    lines = ["| method | budget | seed | mu_w | gamma_s [N s/m] | loss [deg^2] | search evaluations |",
             "|:---|---:|---:|---:|---:|---:|---:|"]
    cases = [(m, b, 1) for m in ("nelder-mead", "powell", "differential_evolution",
                                 "differential_evolution+nelder-mead") for b in (40, 80)]
    cases += [("differential_evolution+nelder-mead", 40, s) for s in (2, 3)]
    for method, budget, seed in cases:
        data = {"name": "two", "scene": {"contact": {"wall_friction": 0.4, "tangential_damping": 0.3},
                                         "time": {"end": 3.0}},
                "output": {"trajectory": False},
                "calibrate": {"target": str(target), "observe": "mean_phi_deg", "method": method,
                              "max_evaluations": budget, "seed": seed,
                              "parameters": {"contact.wall_friction": {"min": 0.3, "max": 0.7},
                                             "contact.tangential_damping": {"min": 0.1, "max": 0.5}}}}
        fit, _ = _fit(f"two_{method}_{budget}_{seed}", data, WORK)
        record = fit["record"]
        best = record["best"]
        lines.append(f"| {method} | {budget} | {seed} | {best['contact.wall_friction']:.4f} | "
                     f"{best['contact.tangential_damping']:.4f} | {record['best_loss']:.3g} | "
                     f"{record['search_evaluations']} |")
        print(lines[-1], file=sys.stderr)
    return "\n".join(lines)


def fig2b() -> str:
    base = load_config(CONFIGS / "calibrate_fig2b.yaml")
    lines = ["| points | mu_w | standard error | loss [deg^2] | rms residual [deg] | evaluations (2 of them "
             "probes) | wall time [s] |",
             "|:---|---:|---:|---:|---:|---:|---:|"]
    experiment = fig2b_experiment()
    high = experiment[experiment["drum.omega"] >= 7.0]
    high.to_csv(WORK / "fig2b_high_target.csv", index=False)
    for label, name, target in (("all 33", "fig2b_all", str(CONFIGS / "calibrate_fig2b_target.csv")),
                                (f"Omega >= 7 rad/s ({len(high)})", "fig2b_high",
                                 str(WORK / "fig2b_high_target.csv"))):
        data = base.model_dump()
        data["calibrate"]["target"] = target
        fit, wall = _fit(name, data, CONFIGS)
        record = fit["record"]
        mu = record["best"]["contact.wall_friction"]
        error = record["uncertainty"]["standard_error"]["contact.wall_friction"]
        rms = (record["best_loss"] / record["target"]["rows"]) ** 0.5
        lines.append(f"| {label} | {mu:.4f} | {error:.2g} | {record['best_loss']:.4g} | {rms:.2f} | "
                     f"{record['evaluations']} | {wall:.1f} |")
        print(lines[-1], file=sys.stderr)
    return "\n".join(lines)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("section", choices=["targets", "methods", "fig2b", "all"])
    args = parser.parse_args()
    WORK.mkdir(parents=True, exist_ok=True)
    sections = ["targets", "methods", "fig2b"] if args.section == "all" else [args.section]
    began = time.perf_counter()
    texts = {name: {"targets": targets, "methods": methods, "fig2b": fig2b}[name]() for name in sections}
    for text in texts.values():
        print(text + "\n")
    if args.section == "all":
        body = (f"Made by `python scripts/calibration_study.py all` ({time.perf_counter() - began:.0f} s, reusing "
                "what out/calibration_study/ held).\n\n"
                f"{texts['targets']}\n\n"
                "Two parameters, (mu_w, gamma_s) = (0.52, 0.2 N s/m) from (0.4, 0.3), five drum speeds:\n\n"
                f"{texts['methods']}\n\n"
                "The paper's Fig. 2b experiment, one non-rotating particle, time.end = 6 s "
                "(configs/calibrate_fig2b.yaml; the wall time is that of the command on 2 shared cores, every run "
                "computed unless out/calibration_study/ held it already):\n\n"
                f"{texts['fig2b']}\n")
        text = DOC.read_text()
        head, rest = text.split(BEGIN, 1)
        _, tail = rest.split(END, 1)
        DOC.write_text(f"{head}{BEGIN}\n{body}{END}{tail}")
        print(f"wrote {DOC}")


if __name__ == "__main__":
    main()
