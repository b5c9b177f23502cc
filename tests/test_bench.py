"""drumsweep.bench: the command's options, and report sentences that state a finding only when
the measured numbers say so."""
import math

import pytest
from click.testing import CliRunner

from drumsweep import bench
from drumsweep.bench import early_stop, work_precision
from drumsweep.bench.markdown import fmt, relative_spread, table
from drumsweep.cli import BENCH_SECTIONS, main

pytestmark = pytest.mark.unit


def test_the_command_knows_the_sections_and_refuses_others():
    assert BENCH_SECTIONS == bench.SECTIONS
    result = CliRunner().invoke(main, ["bench", "--only", "nosuch"])
    assert result.exit_code == 2 and "nosuch" in result.output
    help_text = CliRunner().invoke(main, ["bench", "--help"]).output
    assert "--out" in help_text and "--figures" in help_text and "--help-bench" not in help_text


def _row(steps, stiffness, error):
    return {"steps_per_contact": steps, "stiffness": stiffness, "tangential_damping_factor": 1.0, "error": error}


def test_dt_does_not_matter_only_if_the_spread_over_dt_says_so():
    flat = [_row(s, kn, 10.0 / kn * (1 + 1e-3 * s / 50)) for kn in (1e4, 1e5) for s in (5, 50)]
    assert "dt does not matter" in work_precision._dt_sentence(flat, "the error")
    steep = [_row(s, kn, 10.0 / kn * 50 / s) for kn in (1e4, 1e5) for s in (5, 50)]
    text = work_precision._dt_sentence(steep, "the error")
    assert "dt does not matter" not in text and "dt matters" in text and "90 %" in text
    single = [_row(50, kn, 1.0 / kn) for kn in (1e4, 1e5)]
    assert "says nothing" in work_precision._dt_sentence(single, "the error")


def test_report_helpers():
    assert fmt(None) == fmt(math.nan) == "-" and fmt(math.inf) == "inf" and fmt(True) == "yes"
    assert fmt(0.123456, ".2f") == "0.12" and fmt(3) == "3"
    assert table(["a", "b"], [[1, 2]]) == ["| a | b |", "|---|---|", "| 1 | 2 |", ""]
    assert math.isclose(relative_spread([1.0, 0.9, math.nan]), 0.1) and math.isnan(relative_spread([1.0]))


def test_early_stop_report_states_whether_the_outcomes_agree():
    case = {"case": "c", "stop_on": "centrifugal", "sim_on": 1.0, "sim_off": 10.0, "wall_on": 0.1, "wall_off": 1.0,
            "centrifugal_on": True, "centrifugal_off": True, "regime_on": "III", "regime_off": "III"}
    sweep = {"on": {"runs": 3, "wall_s": 1.0, "simulated_s": 3.0, "steps": 1, "omega_c": [(0.9, 15.6)]},
             "off": {"runs": 3, "wall_s": 2.0, "simulated_s": 30.0, "steps": 1, "omega_c": [(0.9, 15.6)]}}
    text = "\n".join(early_stop.section({"cases": [case], "mini_sweep": sweep}))
    assert "the same outcome in 1 of 1" in text and "(the same)" in text and "90-90 % saved" in text
    sweep["off"]["omega_c"] = [(0.9, 15.8)]
    assert "(they differ)" in "\n".join(early_stop.section({"cases": [case], "mini_sweep": sweep}))
