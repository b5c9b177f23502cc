"""Compare drumsweep's reproduction of Ristow (1998) with the paper; write docs/paper-comparison.md.

``scripts/reproduce_paper.sh`` runs every config of ``configs/paper/`` into ``out/paper/<name>``
and then calls this script, which reads those folders (through ``drumsweep.analysis``), draws
one comparison figure per paper figure into ``docs/figures/`` (drumsweep in colour, the
paper's digitised data in grey) and writes the Markdown report with, per figure, a table
"quantity | paper | drumsweep | difference" and the reasons for the differences.

    python scripts/paper_comparison.py --out out/paper --doc docs/paper-comparison.md \\
        --figures docs/figures --wall-time 312.4 --command "scripts/reproduce_paper.sh"

The paper values come from the picture coordinates of its LaTeX source (see "Paper data"
below); nothing here reruns a simulation.
"""
from __future__ import annotations

import argparse
import datetime
import math
import os
import platform
import sys
import time
from pathlib import Path

import numpy as np
import pandas as pd

from drumsweep import analytic
from drumsweep.analysis import (
    load_run,
    load_sweep,
    rate_on_first_rise,
    regime_boundaries,
    steady_oscillation,
)
from drumsweep.calibrate import RECORD, TARGET_COPY, CalibrationData, evaluation_folder, load_calibration
from drumsweep.outcome import oscillation
from drumsweep.plot import (
    COLUMN_WIDTH_IN,
    LINE_COLOURS,
    LINE_STYLES,
    new_figure,
    paper_style,
    plot_angle,
    plot_critical_n,
    plot_grid,
    plot_regime_map,
    plot_snapshot,
    protocol_curves,
    save,
)
from drumsweep.store import git_commit, package_version

GREY = "#8c8c8c"
R_ONE = analytic.centre_radius(0.10, 0.01)  # R = (D - d)/2 = 0.045 m

# --------------------------------------------------------------------------------------
# Paper data, digitised from the LaTeX source of Ristow (1998)
# --------------------------------------------------------------------------------------
# Every figure of the paper is an eepic/gnuplot `picture`; a point is a pair of picture
# units.  Each axis is calibrated on two of its labelled ticks (`Axis(p0, v0, p1, v1)`), and
# a value is read off linearly.  Circles (`\put(x,y){\circle{18}}`) are exact positions;
# curves are the `\path` vertices.  "Hz" on the paper's axes means rad/s.


class Axis:
    """Linear map from picture units to data: p0 -> v0, p1 -> v1 (two labelled ticks)."""

    def __init__(self, p0: float, v0: float, p1: float, v1: float):
        self.p0, self.v0, self.scale = p0, v0, (v1 - v0) / (p1 - p0)

    def __call__(self, p):
        return self.v0 + (np.asarray(p, dtype=float) - self.p0) * self.scale


def _points(text: str) -> np.ndarray:
    """'x,y x,y ...' -> (n, 2) array of picture coordinates."""
    return np.array([[float(v) for v in pair.split(",")] for pair in text.split()])


FIG1B_CURVE = _points('''
179,186 182,202 184,219 187,236 189,253 191,270 194,287 196,304 199,321 201,337 203,354 206,371
208,387 211,404 213,420 215,437 218,453 220,469 223,486 225,502 227,518 230,535 232,550 235,567
237,584 239,601 242,617 244,633 247,645 249,662 251,678 254,694 256,711 259,726 261,740 263,756
266,773 268,789 270,802 273,819 275,835 278,849 280,862 282,878 285,888 287,900 290,909 292,914
294,919 297,923 299,923 302,919 304,914 306,906 309,897 311,883 314,871 316,857 318,844 321,828
323,811 326,797 328,781 330,769 333,756 335,747 338,739 340,731 342,726 345,726 347,726 350,728
352,735 354,740 357,752 359,761 362,773 364,785 366,802 369,819 371,831 374,849 376,862 378,875
381,888 383,900 386,909 388,914 390,919 393,923 395,923 398,919 400,914 402,906 405,897 407,888
410,875 412,857 414,845 417,828 419,814 421,799 424,785 426,773 429,759 431,747 433,740 436,731
438,726 441,726 443,726 445,726 448,731 450,740 453,747 455,761 457,773 460,785 462,802 465,814
467,831 469,845 472,862 474,875 477,888 479,897 481,906 484,914 486,919 489,923 491,923 493,919
496,914 498,909 501,897 503,888 505,875 508,862 510,845 513,831 515,814 517,802 520,785 522,773
525,761 527,749 529,740 532,735 534,726 537,726 539,726 541,726 544,731 546,740 549,747 551,759
553,769 556,785 558,799 560,814 563,828 565,845 568,857 570,875 572,887 575,897 577,906 580,914
582,919 584,923 587,923 589,919 592,914 594,909 596,900 599,888 601,875 604,862 606,849 608,831
611,819 613,802 616,789 618,773 620,761 623,752 625,740 628,735 630,728 632,726 635,726 637,726
640,731 642,739 644,747 647,756 649,768 652,781 654,797 656,811 659,828 661,840 664,857 666,871
668,883 671,897 673,906 676,914 678,919 680,923 683,923 685,919 688,914 690,909 692,900 695,892
697,880 700,866 702,849 704,837 707,819 709,802 712,790 714,776 716,764 719,752 721,744 724,735
726,731 728,726 731,726 733,726 735,731 738,739 740,747 743,756 745,768 747,781 750,794 752,811
755,823 757,840 759,857 762,871 764,883 767,897 769,906 771,914 774,917 776,923 779,923 781,919
783,917 786,909 788,900 791,892 793,880 795,866 798,852 800,837 803,819 805,806 807,790 810,776
812,764 815,752 817,744 819,735 822,731 824,726 827,726 829,726 831,731 834,735 836,744 839,756
841,764 843,781 846,794 848,807 851,823 853,840 855,854 858,866 860,883 863,892 865,906 867,911
870,917 872,923 875,923 877,923 879,917 882,911 884,902 886,892 889,880 891,866 894,854 896,837
''')
FIG6A_CURVE = _points('''
177,179 185,208 192,292 200,420 207,569 215,713 223,819 230,863 238,832 245,732 253,594 260,434
268,318 276,242 283,216 291,246 298,325 306,441 314,574 321,698 329,789 336,826 344,801 351,720
359,600 367,467 374,345 382,255 389,210 397,214 405,269 412,366 420,492 427,624 435,738 442,810
450,822 458,774 465,674 473,546 480,415 488,304 496,231 503,204 511,210 518,243 526,301 533,376
541,460 549,542 556,609 564,651 571,660 579,633 587,577 594,501 602,417 609,336 617,269 624,223
632,204 640,212 647,248 655,308 662,384 670,468 678,549 685,614 693,653 700,658 708,629 715,571
723,493 731,409 738,330 746,264 753,221 761,204 769,215 776,253 784,314 791,392 799,476 807,555
814,618 822,654 829,656 837,624 844,564 852,486 860,402 867,323 875,260 882,219 890,204 898,218
905,258 913,321 920,399 928,483 935,562
''')
FIG4B_CURVE_1 = _points('''
225,945 231,945 237,944 243,943 249,943 255,942 261,942 267,941 273,940 279,940 285,939 291,938
296,938 302,937 308,937 314,936 320,936 326,935 331,935 338,934 344,933 349,933 355,932 361,932
366,931 373,931 379,930 384,930 390,929 396,928 401,928 407,928 413,927 418,926 424,926 430,925
435,925 441,925 447,924 452,923 458,923 464,923 470,922 475,921 481,910 487,887 491,851 496,804
499,749 501,686 503,618 503,548 502,479 500,412 498,351 494,298 490,255 485,223 479,204 474,197
468,203 463,222 457,253 453,294 449,343 447,401 444,463 444,529 444,596 444,661 447,723 450,780
453,829 458,869 463,899 469,916 474,921 480,914 485,893 490,860
''')
FIG4B_CURVE_2 = _points('''
225,833 237,945 249,944 261,943 273,943 285,942 296,942 309,941 320,940 332,940 344,939 356,939
368,938 379,938 392,937 403,937 415,936 426,936 439,935 450,935 462,934 474,933 485,930 496,914
507,886 517,844 525,791 531,729 535,660 538,587 537,513 535,440 530,373 523,313 514,263 504,225
494,199 483,186 470,187 459,202 448,228 439,265 430,312 423,367 418,427 415,492 414,558 415,625
418,689 423,750 430,805 439,852 448,889 459,916 470,931 482,932 493,920 504,895 514,857 523,807
''')
FIG4B_CURVE_5 = _points('''
225,669 238,777 259,884 288,944 318,943 348,943 378,942 408,942 438,941 467,941 497,940 526,936
556,918 582,886 606,840 626,782 641,713 650,637 652,557 649,477 640,401 625,333 605,275 581,230
554,199 525,182 496,179 466,189 438,212 412,245 389,287 370,335 354,390 344,448 337,509 336,571
339,632 347,692 359,749 376,802 397,848 421,887 448,916 477,934 506,940 535,932
''')
FIG4B_CURVE_11 = _points('''
225,609 238,659 259,707 289,754 326,798 370,839 422,874 478,903 539,924 603,934 667,931 729,916
789,886 841,842 885,784 917,714 937,637 944,555 936,474 915,397 881,329 836,272 783,229 724,201
660,186 596,186 533,197 472,218 416,248 366,284 322,325 285,369 257,416 236,465 224,515 221,564
226,614 240,664 262,712 292,759
''')
FIG4B_CURVE_20 = _points('''
223,576 227,592 235,608 246,625 259,640 276,656 295,671 318,686 343,700 370,713 401,725 432,736
466,746 502,754 539,760 577,764 616,765 654,765 692,762 729,755 766,747 799,735 831,720 859,703
885,682 906,660 922,636 934,611 941,584 944,557 941,530 933,504 920,478 902,454 881,433 855,413
826,396 794,382 760,371 724,362 686,356 647,354 609,353 570,355 533,360 496,366 461,374 427,384
395,396 366,408 339,421 314,435 292,450 273,465 257,481 244,497 233,513 226,529 222,546 221,562
''')

# Fig. 1b: phi(t), t: 0 s at 177, 1 s at 435; phi: 0 deg at 179, 10 deg at 434.
FIG1B_T, FIG1B_PHI = Axis(177, 0.0, 435, 1.0), Axis(179, 0.0, 434, 10.0)
FIG1B_TEXT_OMEGA = 16.5   # rad/s, "the frequency is 16.5 Hz for the simulation"
FIG1B_TEXT_ANALYTIC = 16.9  # rad/s, "and 16.9 Hz for the analytic expression"

# Fig. 2a: Delta phi(mu_w), open circles = simulation; mu_w: 0 at 199, 0.2 at 400;
# Delta phi: 0 at 179, 60 deg at 421.
FIG2A_MU, FIG2A_DPHI = Axis(199, 0.0, 400, 0.2), Axis(179, 0.0, 421, 60.0)
FIG2A_CIRCLES = _points("""249,203 299,226 350,250 400,274 450,299 500,325 550,351 601,380 651,410
701,446 751,486 801,541 852,618 872,671 882,711 892,778""")

# Fig. 2b: <phi>(Omega); Omega: 0 at 177, 5 at 371; <phi>: 15 deg at 179, 20 deg at 371.
FIG2B_OMEGA, FIG2B_PHI = Axis(177, 0.0, 371, 5.0), Axis(179, 15.0, 371, 20.0)
FIG2B_SIMULATION = _points("""196,568 216,572 255,583 293,600 332,629 371,663 390,681 410,704 429,729
448,754 468,758 487,758 565,758 661,758 758,758 855,763""")
FIG2B_EXPERIMENT = _points("""196,719 197,731 198,685 200,696 200,684 201,686 203,399 204,374 207,243
211,317 214,408 221,584 226,569 231,568 235,578 242,536 247,554 258,616 267,633 271,644 305,615
311,615 324,642 333,784 344,672 357,665 375,796 389,754 402,735 479,765 503,690 550,777 907,802""")

# Fig. 3a: Omega_c(mu_w); mu_w: 0.6 at 177, 0.7 at 371; Omega_c: 0 at 179, 20 rad/s at 371.
# Regime boundaries are the dotted verticals at x = 279 and 395.
FIG3A_MU, FIG3A_OMEGA = Axis(177, 0.6, 371, 0.7), Axis(179, 0.0, 371, 20.0)
FIG3A_CIRCLES = _points("""952,320 855,321 758,324 661,325 565,325 468,329 448,329 429,330 410,330
400,331 390,394 380,397 371,414 361,426 351,461 342,509 332,423 322,461 313,557 303,586 293,720
284,873""")
FIG3A_BOUNDARIES = {"I/II": 279, "II/III": 395}
FIG3B_T_CENTRIFUGAL = 1.7  # s, "reaches the centrifugal regime for t > 1.7 s"

# Fig. 4b: (phi, dphi/dt / Omega); phi: 0 at 221, pi/8 at 404; dphi/dt/Omega: 0 at 559, 1 at 945.
FIG4B_PHI, FIG4B_RATE = Axis(221, 0.0, 404, math.pi / 8), Axis(559, 0.0, 945, 1.0)

# Fig. 5: drum circle centre (449, 418), diameter 738 units = D = 0.10 m; particles d = 73.8.
FIG5_CENTRE, FIG5_METRES = (449.0, 418.0), 0.10 / 738.0
FIG5_PARTICLES = {
    5: _points("722,230 474,87 547,101 674,175 614,131"),
    15: _points("""364,190 464,161 682,328 650,261 395,91 536,173 772,363 323,112 609,128 670,171
467,87 540,99 755,291 604,204 716,228"""),
    20: _points("""769,331 274,699 737,582 729,240 257,148 170,239 781,418 379,742 766,514 211,648
118,400 508,92 609,128 575,725 410,89 131,326 483,748 692,644 150,562 125,489"""),
}
FIG5_CENTRIFUGAL = {5: False, 15: False, 20: True}  # caption and text: (c) N = 20 is the centrifugal ring

# Fig. 6a: <phi>(t); t: 0 s at 177, 1 s at 435; <phi>: 0 at 179, 20 deg at 434.
FIG6A_T, FIG6A_PHI = Axis(177, 0.0, 435, 1.0), Axis(179, 0.0, 434, 20.0)
FIG6A_REORGANISATION = 1.25  # s, "reorganize into one layer at t ~ 1.25 s"

# Fig. 6b: N_c(mu_w); mu_w: 0.2 at 177, 0.3 at 332; N: 0 at 179, 10 at 434.  Each point is
# drawn half-way inside an error bar one particle tall: the bar (N_c - 1, N_c] says N_c - 1
# particles were not centrifugal and N_c were.  circle x, circle y per series.
FIG6B_MU, FIG6B_N = Axis(177, 0.2, 332, 0.3), Axis(179, 0.0, 434, 10.0)
FIG6B_POINTS = {
    0.25: _points("""293,881 313,830 332,805 351,779 371,702 390,651 410,651 429,626 448,600 468,626
487,575 526,524 565,524 603,473 642,473 681,473 720,473 758,524 797,473 836,447"""),
    0.5: _points("""332,830 371,754 410,651 448,600 487,549 526,473 565,473 603,422 642,371 681,371
720,371 758,319 797,319 875,319"""),
}


def fig6b_paper(friction: float) -> tuple[np.ndarray, np.ndarray]:
    """(mu_w, N_c) of the paper's Fig. 6b series, N_c = top of the one-particle error bar."""
    pts = FIG6B_POINTS[friction]
    mu = np.round(FIG6B_MU(pts[:, 0]) / 0.0125) * 0.0125  # the paper's mu_w grid steps by 0.0125
    n_c = np.round(FIG6B_N(pts[:, 1]) + 0.5)
    return mu, n_c


def fig4b_curve(omega: int) -> tuple[np.ndarray, np.ndarray]:
    pts = globals()[f"FIG4B_CURVE_{omega}"]
    return FIG4B_PHI(pts[:, 0]), FIG4B_RATE(pts[:, 1])


def first_rise_value(phi: np.ndarray, value: np.ndarray, at: float) -> float:
    """value at phi = ``at`` on the first rise of a digitised curve (before phi first decreases)."""
    falling = np.nonzero(np.diff(phi) < 0)[0]
    end = int(falling[0]) + 1 if falling.size else phi.size
    return float(np.interp(at, phi[:end], value[:end]))

# --------------------------------------------------------------------------------------
# Small helpers
# --------------------------------------------------------------------------------------
def fmt(x, digits: int = 3) -> str:
    """A number for a table: ``digits`` significant digits, "–" for nan/None."""
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "–"
    if isinstance(x, (bool, np.bool_)):
        return "yes" if x else "no"
    if isinstance(x, (int, np.integer)):
        return str(int(x))
    return f"{float(x):.{digits}g}"


def fmt_diff(ours, paper, digits: int = 2) -> str:
    if ours is None or paper is None or not (math.isfinite(ours) and math.isfinite(paper)):
        return "–"
    return f"{ours - paper:+.{digits}g}"


def table(header: list[str], rows: list[list[str]]) -> str:
    lines = ["| " + " | ".join(header) + " |", "|" + "|".join(["---"] * len(header)) + "|"]
    lines += ["| " + " | ".join(str(c) for c in row) + " |" for row in rows]
    return "\n".join(lines) + "\n"


#: Smallest swing [rad] between a maximum and a minimum of a digitised curve that counts as a
#: turn: the curves are read to about 0.1-0.3 deg, so the kernel's 0.05 deg would count noise.
CURVE_HYSTERESIS = math.radians(0.5)


def curve_oscillation(t: np.ndarray, phi_deg: np.ndarray, since: float, until: float | None = None) -> dict[str, float]:
    """The oscillation of a digitised angle curve [deg] in [since, until] [s], by the rule of the
    outcome columns (``outcome.oscillation``, with ``CURVE_HYSTERESIS``); keys as
    ``analysis.steady_oscillation``."""
    return oscillation(t, np.radians(phi_deg), since=since, until=until, hysteresis=CURVE_HYSTERESIS).degrees()


def the_run(data):
    """The one run of a single-scene folder."""
    return load_run(data.run_path(str(data.results["run_id"].iloc[0])))


def of_protocol(summary: pd.DataFrame, protocol: str = "impulsive") -> pd.DataFrame:
    """The rows of one drive protocol of a critical sweep's summary (all rows of a summary
    without protocols); ``impulsive``, the drum at Omega from t = 0, is the paper's start of
    one particle and the default."""
    if "protocol" not in summary:
        return summary
    return summary[summary["protocol"].astype(str) == protocol]


def runs_by(data, column: str) -> dict[float, object]:
    """Runs of a grid keyed by one swept column."""
    return {float(row[column]): load_run(data.run_path(str(row["run_id"])))
            for _, row in data.results.iterrows()}


def grid_value(data, column: str, at: float, outcome: str) -> float:
    rows = data.results[np.isclose(data.results[column].astype(float), at)]
    return float(rows[outcome].iloc[0]) if len(rows) else math.nan


class Section:
    def __init__(self, title: str):
        self.title, self.parts = title, []

    def add(self, text: str) -> None:
        self.parts.append(text.strip("\n") + "\n")

    def markdown(self) -> str:
        return f"## {self.title}\n\n" + "\n".join(self.parts)


# --------------------------------------------------------------------------------------
# The figures
# --------------------------------------------------------------------------------------
def fig1b(out: Path, figdir: Path, notes: dict) -> Section:
    data = load_sweep(out / "fig1b")
    run = the_run(data)
    t_p, phi_p = FIG1B_T(FIG1B_CURVE[:, 0]), FIG1B_PHI(FIG1B_CURVE[:, 1])
    paper = curve_oscillation(t_p, phi_p, since=0.3)
    ours = steady_oscillation(run, since=0.3)
    focus = analytic.small_oscillation_omega(0.47, R_ONE)
    fig, ax = new_figure()
    plot_angle(run, ax)
    ax.plot(t_p, phi_p, color=GREY, ls="--", lw=0.8, label="paper Fig. 1b")
    ax.legend(fontsize=6, loc="lower right")
    ax.set_ylim(0, 32)
    save(fig, figdir / "fig1b.png")
    rows = [
        ["mean angle ⟨φ⟩ after the transient (deg)", fmt(paper["mean_deg"]), fmt(ours["mean_deg"]),
         fmt_diff(ours["mean_deg"], paper["mean_deg"])],
        ["minimum φ (deg)", fmt(paper["min_deg"]), fmt(ours["min_deg"]), fmt_diff(ours["min_deg"], paper["min_deg"])],
        ["maximum φ (deg)", fmt(paper["max_deg"]), fmt(ours["max_deg"]), fmt_diff(ours["max_deg"], paper["max_deg"])],
        ["oscillation ω (rad/s), from the curve's maxima", fmt(paper["omega_rad_s"]), fmt(ours["omega_rad_s"]),
         fmt_diff(ours["omega_rad_s"], paper["omega_rad_s"])],
        ["oscillation ω (rad/s), as stated in the text", fmt(FIG1B_TEXT_OMEGA), fmt(ours["omega_rad_s"]),
         fmt_diff(ours["omega_rad_s"], FIG1B_TEXT_OMEGA)],
        ["eq. focus ω = √(g/(R cos φ0)) (rad/s)", f"{FIG1B_TEXT_ANALYTIC:g} (text)",
         f"{focus:.3g} (R = {R_ONE:g} m)", fmt_diff(focus, FIG1B_TEXT_ANALYTIC)],
        ["arctan μ_w (deg)", "25.2 (dotted line)", fmt(math.degrees(math.atan(0.47))), "0"],
    ]
    r_paper = analytic.GRAVITY / (FIG1B_TEXT_ANALYTIC ** 2 * math.cos(math.atan(0.47)))
    notes["fig1b"] = (ours, paper, focus)
    s = Section("Fig. 1b — φ(t) of one non-rotating particle, μ_w = 0.47, Ω = 1 rad/s")
    s.add("Config `configs/paper/fig1b.yaml`; the particle starts at rest at φ = 0.\n\n"
          "![Fig. 1b](figures/fig1b.png)")
    s.add(table(["quantity", "paper", "drumsweep", "difference"], rows))
    s.add(f"The stick-slip oscillation about arctan μ_w matches in mean, minimum and maximum to a few "
          f"tenths of a degree.  The frequency does not: drumsweep oscillates at {ours['omega_rad_s']:.3g} rad/s, "
          f"which is eq. focus for R = (D − d)/2 = {R_ONE:g} m ({focus:.3g} rad/s), while the paper's curve "
          f"(period {2 * math.pi / paper['omega_rad_s']:.3f} s) and its own analytic value need "
          f"R cos φ0 = g/ω² , i.e. R ≈ {r_paper * 100:.1f} cm.  The paper gives d = 1 cm and D = 10 cm only for "
          "the rotating particles of its section 5; the size of the glued-sphere particle of sections 2–4 is not "
          "stated, so the paper's one-particle runs probably used a different R.  Amplitudes and the mean angle "
          "do not depend on R (eqs. one_part2 and one_part3 contain only φ and μ_w), which is why they agree.")
    return s


def fig2a(out: Path, figdir: Path, notes: dict) -> Section:
    data = load_sweep(out / "fig2a")
    mu_p, dphi_p = np.round(FIG2A_MU(FIG2A_CIRCLES[:, 0]), 2), FIG2A_DPHI(FIG2A_CIRCLES[:, 1])
    fig, ax = new_figure()
    plot_grid(data.results, "first_turning_point_deg", ax, parameters=data.parameter_columns,
              scene=data.config.get("scene"))
    ax.plot(mu_p, dphi_p, ls="none", marker="s", ms=4.5, mfc="none", mec=GREY, mew=0.7, label="paper simulation")
    ax.legend(fontsize=6.5, loc="upper left")
    save(fig, figdir / "fig2a.png")
    rows, worst = [], 0.0
    for mu, paper in zip(mu_p, dphi_p):
        ours = grid_value(data, "contact.wall_friction", mu, "first_turning_point_deg")
        theory = analytic.turning_angle_deg(mu)
        if math.isfinite(theory) and mu <= 0.6:
            worst = max(worst, abs(ours - theory))
        rows.append([f"{mu:g}", fmt(paper), fmt(theory, 4), fmt(ours, 4), fmt_diff(ours, theory, 2),
                     fmt_diff(ours, paper, 2)])
    notes["fig2a_worst"] = worst
    s = Section("Fig. 2a — turning angle Δφ(μ_w), full sliding (Ω = 60 rad/s)")
    s.add("Config `configs/paper/fig2a.yaml` (a grid over `contact.wall_friction`); Δφ is the outcome "
          "`first_turning_point_deg`, the first maximum of φ.\n\n![Fig. 2a](figures/fig2a.png)")
    s.add(table(["μ_w", "paper simulation (deg)", "eq. one_part3 (deg)", "drumsweep (deg)",
                 "drumsweep − eq.", "drumsweep − paper"], rows))
    s.add(f"Up to μ_w = 0.6 drumsweep agrees with eq. one_part3 to {worst:.2g} deg (the paper: "
          "\"perfect\"); the paper's circles sit on the line to the resolution of its plot (about "
          "1 deg).  Above 90 deg the particle leaves the wall on its way down, eq. one_part3 no longer applies "
          "and both simulations report the maximum before the free fall; they agree with each other there "
          "(e.g. μ_w = 0.69) and lie above the formal root of eq. one_part3.")
    return s


def fig2b(out: Path, figdir: Path, notes: dict) -> Section:
    data = load_sweep(out / "fig2b")
    om_p, phi_p = FIG2B_OMEGA(FIG2B_SIMULATION[:, 0]), FIG2B_PHI(FIG2B_SIMULATION[:, 1])
    om_e, phi_e = FIG2B_OMEGA(FIG2B_EXPERIMENT[:, 0]), FIG2B_PHI(FIG2B_EXPERIMENT[:, 1])
    fig, ax = new_figure()
    plot_grid(data.results, "mean_phi_deg", ax, parameters=data.parameter_columns, scene=data.config.get("scene"))
    ax.plot(om_p, phi_p, ls="none", marker="s", ms=4.5, mfc="none", mec=GREY, mew=0.7, label="paper simulation")
    ax.plot(om_e, phi_e, ls="none", marker="o", ms=2.2, color=GREY, label="paper: experiment (Betat 1997)")
    ax.set_ylim(15, 35)
    ax.legend(fontsize=6, loc="lower right")
    save(fig, figdir / "fig2b.png")
    rows = []
    omegas = sorted(set(np.round(om_p * 2) / 2))
    for om in omegas:
        paper = float(np.interp(om, om_p, phi_p))
        ours = grid_value(data, "drum.omega", om, "mean_phi_deg")
        rows.append([f"{om:g}", fmt(paper), fmt(ours), fmt_diff(ours, paper)])
    high = [r for r in rows if float(r[0]) >= 8]
    notes["fig2b"] = (float(high[-1][2]), float(high[-1][1]))
    fast = data.results[data.results["drum.omega"].astype(float) >= 10]
    midpoint = float(((fast["phi_max_deg"] + fast["phi_min_deg"]) / 2).median())
    s = Section("Fig. 2b — mean angle ⟨φ⟩(Ω), μ_w = 0.47")
    s.add("Config `configs/paper/fig2b.yaml` (a grid over `drum.omega`); ⟨φ⟩ is `mean_phi_deg`, the time "
          "average over whole cycles after the transient.  Paper values are its open circles (simulation); "
          "the filled grey dots are the experiment it compares with.\n\n![Fig. 2b](figures/fig2b.png)")
    s.add(table(["Ω (rad/s)", "paper simulation ⟨φ⟩ (deg)", "drumsweep ⟨φ⟩ (deg)", "difference"], rows))
    s.add("Both rise from arctan μ_w = 25.2 deg at the smallest Ω (stick-slip: the particle is carried up "
          "at the wall speed and released near the fixpoint, so the oscillation is small) to a plateau once "
          "the particle slides fully from the start and oscillates between 0 and Δφ = 60.3 deg.  drumsweep's "
          "plateau starts at Ω ≈ 7.5 rad/s like the paper's; its height, "
          f"{notes['fig2b'][0]:.3g} deg, is {notes['fig2b'][1] - notes['fig2b'][0]:.2g} deg below the paper's.  "
          "On the plateau the particle follows the full-sliding orbit of eq. one_part1 from rest, whose shape "
          "in φ does not depend on R or Ω (with time in units of sqrt(R/g) the equation has μ_w as its only "
          "parameter) and which drumsweep reproduces (Fig. 2a); its time average is "
          f"{notes['fig2b'][0]:.3g} deg.  The midpoint of the same orbit, (φ_max + φ_min)/2, is "
          f"{midpoint:.3g} deg — the paper's value.  The paper does not say how it averaged; an average of the "
          "extremes (as its Fig. 2a measured Δφ \"via the maxima and minima\") would explain the offset on the "
          "plateau, and a smaller part of it on the rise, where the orbit is less asymmetric.")
    return s


def fig3a(out: Path, figdir: Path, notes: dict) -> Section:
    data = load_sweep(out / "fig3a")
    summary = of_protocol(data.summary).sort_values("wall_friction")
    mu_p, om_p = FIG3A_MU(FIG3A_CIRCLES[:, 0]), FIG3A_OMEGA(FIG3A_CIRCLES[:, 1])
    fig, ax = new_figure((COLUMN_WIDTH_IN, 2.7))
    plot_regime_map(summary, ax, omega_max=80.0, reference={"x": mu_p, "y": om_p, "label": "paper Fig. 3a"},
                    **data.geometry)
    for x in FIG3A_BOUNDARIES.values():
        ax.axvline(float(FIG3A_MU(x)), color=GREY, ls=":", lw=1.0)
    ax.legend(loc="center right", fontsize=5.5, handlelength=1.8)
    save(fig, figdir / "fig3a.png")
    ours_b = regime_boundaries(summary)
    rows = [[f"μ_w of the {k} boundary", fmt(float(FIG3A_MU(x)), 3), fmt(ours_b[k], 3),
             fmt_diff(ours_b[k], float(FIG3A_MU(x)), 2)] for k, x in FIG3A_BOUNDARIES.items()]
    by_mu = {round(float(m), 3): row for m, row in zip(summary["wall_friction"], summary.to_dict("records"))}
    for mu, om in sorted(zip(np.round(mu_p * 200) / 200, om_p)):
        row = by_mu.get(round(float(mu), 3))
        if row is None:
            continue
        ours = float(row["omega_c"])
        rows.append([f"Ω_c at μ_w = {mu:g} (rad/s)", fmt(om), fmt(ours) + f" ({row['regime']})", fmt_diff(ours, om)])
    third_p = om_p[mu_p >= 0.715]
    third = summary[summary["regime"] == "III"]["omega_c"].astype(float)
    rows.append(["Ω_c in regime III, range (rad/s)", f"{third_p.min():.3g}–{third_p.max():.3g}",
                 f"{third.min():.3g}–{third.max():.3g}", "–"])
    second = summary[summary["regime"] == "II"]["omega_c"].astype(float)
    second_p = om_p[(mu_p > 0.65) & (mu_p < 0.715)]
    rows.append(["Ω_c in regime II, range (rad/s)", f"{second_p.min():.3g}–{second_p.max():.3g}",
                 f"{second.min():.3g}–{second.max():.3g}" if len(second) else "–", "–"])
    n_runs = int(summary["runs"].sum())
    radius, wall = R_ONE, 0.05
    stick = [analytic.omega_stick_all_round(m, radius, wall) for m in (0.72, 1.0)]
    t_second = summary[summary["regime"] == "II"]["t_centrifugal_s"].astype(float)
    over_top = analytic.omega_contact_over_top(radius, wall)
    notes["fig3a"] = (ours_b, third.min(), third.max(), third_p.min(), third_p.max(), second.min() if len(second) else math.nan,
                      second.max() if len(second) else math.nan)
    s = Section("Fig. 3a — regime map Ω_c(μ_w), one non-rotating particle from rest")
    s.add(f"Config `configs/paper/fig3a.yaml` (`critical_omega`: 41 μ_w in [0.6, 1.0], coarse scan of 16 Ω in "
          f"[5, 80] rad/s, bisection to 0.25 rad/s, {n_runs} runs), its impulsive protocol: the drum turns at Ω "
          "from t = 0 and the particle starts at rest at the bottom, as the paper's does (\"a particle initially "
          "at rest\", \"starting initially at (φ, φ̇) = (0, 0)\").  The other protocols of the same sweep follow "
          "in the next section.  Grey squares and dotted verticals: the paper's "
          "points and regime boundaries.\n\n![Fig. 3a](figures/fig3a.png)")
    s.add(table(["quantity", "paper", "drumsweep", "difference"], rows))
    s.add(
        "The regime boundaries agree to the sweep's resolution (0.01 in μ_w): no centrifugal state up to "
        "80 rad/s below μ_w ≈ 0.65 (regime I), centrifugal only after oscillations up to μ_w ≈ 0.71 (II), "
        "within the first revolution above (III).  In regime III drumsweep's Ω_c "
        f"({third.min():.3g}–{third.max():.3g} rad/s) lies 0.6–0.9 rad/s above the paper's "
        f"({third_p.min():.3g}–{third_p.max():.3g}) and falls slowly with μ_w.  It lies between the speed at "
        f"which a particle stuck to drumsweep's wall keeps contact over the top ({over_top:.3g} rad/s, the "
        f"dotted line) and the speed at which it can stick all the way round ({stick[0]:.3g} rad/s at μ_w = 0.72, "
        f"{stick[1]:.3g} at 1.0, dashed): the particle slips on part of the way and still rides over.  The "
        "paper's values sit at sqrt(g/R) = 14.8 rad/s, the contact-over-the-top speed of a particle that "
        "orbits at Ω.  Two model differences account for the offset: (i) drumsweep's wall surface moves at "
        "Ω·D/2, so a particle riding with it orbits at up to Ω·(D/2)/R = 1.11 Ω, while the "
        "paper's particle sticks at φ̇ = Ω (Fig. 4); (ii) drumsweep's centrifugal criterion (every particle "
        "on the wall and advancing at least half as fast as the drum over two revolutions, held for four "
        "more) asks for more than the paper's "
        "\"makes overturns ... and touches the wall all the time\".  In regime II the paper's Ω_c rises "
        "steeply towards the I/II boundary (43 rad/s at μ_w = 0.665, 72 at 0.655); drumsweep's stays at "
        f"{notes['fig3a'][5]:.3g}–{notes['fig3a'][6]:.3g} rad/s.  The bisection finds the lowest Ω at which "
        "the particle ends centrifugal, and in drumsweep such low-Ω states, reached after long transients "
        f"(t_centrifugal {t_second.min():.2g}–{t_second.max():.2g} s), exist right down to the boundary.  Whether a "
        "regime-II run ends centrifugal depends on the sequence of slips and flights (the paper: \"the "
        "dynamics depends on the initial state\"), so this part of the map is the most sensitive to k_n, "
        "γ_s, e_n and the 10 s run length; none of these is given for the paper's runs.  The next section "
        "shows that a 30x smaller γ_s brings back the paper's steep rise.")
    return s


def fig3a_protocols(out: Path, figdir: Path, notes: dict) -> Section | None:
    """Fig. 3a under every drive protocol its config runs."""
    data = load_sweep(out / "fig3a")
    curves = protocol_curves(data.summary.sort_values("wall_friction"))
    if len(curves) < 2:
        return None
    mu_p, om_p = FIG3A_MU(FIG3A_CIRCLES[:, 0]), FIG3A_OMEGA(FIG3A_CIRCLES[:, 1])
    fig, ax = new_figure((COLUMN_WIDTH_IN, 2.9))
    plot_regime_map(data.summary, ax, omega_max=80.0, reference={"x": mu_p, "y": om_p, "label": "paper Fig. 3a"},
                    **data.geometry)
    ax.legend(loc="upper right", fontsize=5.0, handlelength=1.8)
    save(fig, figdir / "fig3a_protocols.png")
    rows = []
    found_by = {}
    for label, frame in curves:
        omega_c = frame["omega_c"].astype(float)
        found = frame[omega_c.notna()]
        found_by[str(frame["protocol"].iloc[0])] = found
        bounds = regime_boundaries(frame)
        third = found[found["regime"] == "III"]["omega_c"].astype(float)
        at = {mu: found[np.isclose(found["wall_friction"], mu)]["omega_c"].astype(float) for mu in (0.7, 0.8, 1.0)}
        rows.append([label, f"{len(found)} of {len(frame)}",
                     f"{found['wall_friction'].min():.3g}" if len(found) else "–",
                     fmt(bounds["II/III"], 3), *[fmt(float(v.iloc[0])) if len(v) else "–" for v in at.values()],
                     f"{third.min():.3g}–{third.max():.3g}" if len(third) else "–", str(int(frame["runs"].sum()))])
    notes_text = sorted({str(n) for n in data.summary.get("notes", pd.Series(dtype=str)).dropna() if str(n)})
    s = Section("Fig. 3a by drive protocol")
    s.add("The same search of `configs/paper/fig3a.yaml` under four protocols: impulsive (above), spun up from rest "
          "at 10 rad/s² (`spin_up`), turned at 80 rad/s first and ramped down at 10 rad/s² (`spin_down`), and spun "
          "up ever more slowly until Ω_c stops moving (`quasi_static`, from 20 rad/s²).\n\n"
          "![Fig. 3a by protocol](figures/fig3a_protocols.png)")
    s.add(table(["protocol", "μ_w with an Ω_c", "lowest such μ_w", "II/III boundary μ_w", "Ω_c at μ_w = 0.7",
                 "at 0.8", "at 1.0", "Ω_c in regime III (rad/s)", "runs"], rows))
    if notes_text:
        s.add("Notes of the summary: " + "; ".join(f"\"{n}\"" for n in notes_text[:4])
              + (f" (and {len(notes_text) - 4} more)" if len(notes_text) > 4 else "") + ".")
    impulsive = found_by.get("impulsive")
    spun = found_by.get("spin_up")
    results = data.results
    if impulsive is not None and spun is not None and "protocol" in results:
        def runs(protocol, centrifugal):
            rows = results[results["protocol"].astype(str) == protocol]
            return rows[(rows["state"].astype(str) == "centrifugal") == centrifugal]

        sliding = runs("spin_up", False)
        offset = (sliding["mean_phi_deg"].astype(float)
                  - np.degrees(np.arctan(sliding["wall_friction"].astype(float)))).dropna()
        swing = {p: pd.concat([runs(p, True), runs(p, False)])["first_turning_point_deg"].astype(float).dropna()
                 for p in ("impulsive", "spin_up")}
        s.add(f"Spun up from rest, one particle ends centrifugal at {len(spun)} of the {len(curves[0][1])} wall "
              f"frictions, switched on at once at {len(impulsive)}.  The spun-up runs that stay at the bottom "
              f"({len(sliding)}) oscillate about the friction angle: their mean angle lies "
              f"{np.median(offset):+.1f}° (median; {offset.min():+.1f} to {offset.max():+.1f}) from arctan μ_w, "
              "whatever Ω the ramp reached, as the full-sliding oscillation does (eq. focus: its centre does not "
              "depend on Ω).  The first turning point of the particle's swing is "
              f"{np.median(swing['impulsive']):.0f}° (median over the impulsive runs) when the drum meets it at "
              f"full speed and {np.median(swing['spin_up']):.0f}° when it is spun up: the impulsive start's "
              "first swing is what carries it over the top.")
    return s


def fig3a_shear(out: Path, figdir: Path, notes: dict) -> Section:
    """Fig. 3a again with a 30x smaller gamma_s: what the regime-II branch depends on."""
    default = of_protocol(load_sweep(out / "fig3a").summary).sort_values("wall_friction")
    low = load_sweep(out / "fig3a_low_shear").summary.sort_values("wall_friction")
    mu_p, om_p = FIG3A_MU(FIG3A_CIRCLES[:, 0]), FIG3A_OMEGA(FIG3A_CIRCLES[:, 1])
    fig, ax = new_figure((COLUMN_WIDTH_IN, 2.5))
    ax.plot(mu_p, om_p, "s", mfc="none", color=GREY, ms=4, label="paper Fig. 3a")
    for frame, label, style in ((default, "default γ_s = 5.76 N s/m", "o-"), (low, "γ_s = 0.17 N s/m", "^-")):
        ok = frame["omega_c"].notna()
        ax.plot(frame["wall_friction"][ok], frame["omega_c"][ok].astype(float), style, ms=3, lw=0.8, label=label)
    ax.set_xlabel("wall friction $\\mu_w$")
    ax.set_ylabel("$\\Omega_c$ (rad/s)")
    ax.set_ylim(0, 85)
    ax.legend(fontsize=6)
    save(fig, figdir / "fig3a_shear.png")

    def at(frame, mu):
        row = frame[np.isclose(frame["wall_friction"].astype(float), mu)]
        return (float(row["omega_c"].iloc[0]), str(row["regime"].iloc[0])) if len(row) else (math.nan, "")

    rows = []
    for mu in (0.66, 0.68, 0.70, 0.72, 0.80, 0.90, 1.00):
        paper = om_p[np.isclose(np.round(mu_p * 200) / 200, mu)]
        ours, regime = at(default, mu)
        soft, soft_regime = at(low, mu)
        rows.append([f"Ω_c at μ_w = {mu:g} (rad/s)", fmt(float(paper[0])) if paper.size else "–",
                     f"{fmt(ours)} ({regime})", f"{fmt(soft)} ({soft_regime})"])
    third = low[low["regime"] == "III"]["omega_c"].astype(float)
    rows.append(["Ω_c in regime III, range (rad/s)", "14.7–15.7",
                 f"{notes['fig3a'][1]:.3g}–{notes['fig3a'][2]:.3g}",
                 f"{third.min():.3g}–{third.max():.3g}" if len(third) else "–"])
    s = Section("Fig. 3a and γ_s — what the regime-II branch depends on")
    s.add("Config `configs/paper/fig3a_low_shear.yaml`: the Fig. 3a search (21 μ_w) with γ_s = 0.17 N s/m, 30x "
          "below the default.  The paper only says γ_s was \"high enough to ensure that mostly the Coulomb "
          "friction law applies\".\n\n![Fig. 3a and gamma_s](figures/fig3a_shear.png)")
    s.add(table(["quantity", "paper", "drumsweep, default γ_s", "drumsweep, γ_s / 30"], rows))
    s.add("In regime II the particle climbs past 90°, flies and lands.  With the default γ_s the tangential force "
          "during the landing impact is Coulomb-limited (μ_w f_n, with f_n large), the landing brings the particle "
          "up to the wall speed, and from then on it rides round whenever Ω exceeds the stick-all-round speed "
          "(17.9 rad/s at μ_w = 0.665): Ω_c stays near 18 rad/s down to the I/II boundary.  With a 30x smaller "
          "γ_s the short impacts are viscous-limited (γ_s |v_rel| < μ_w f_n), the landing no longer catches the "
          "wall, and Ω_c rises steeply towards the boundary as in the paper (79, 31, 28 rad/s at μ_w = 0.66, "
          "0.68, 0.70 against the paper's ~56, 25, 25), with fluctuations from one μ_w to the next.  The same "
          "change raises Ω_c in regime III by 1–1.5 rad/s, away from the paper's 14.7–15.7: no single γ_s "
          "reproduces both branches, so drumsweep keeps the default that resolves sticking (docs/benchmarks.md "
          "shows Ω_c in regime III converged to 0.05 rad/s with it).")
    return s


def fig3b(out: Path, figdir: Path, notes: dict) -> Section:
    data = load_sweep(out / "fig3b")
    run = the_run(data)
    fig, ax = new_figure()
    plot_angle(run, ax)
    ax.axvline(FIG3B_T_CENTRIFUGAL, color=GREY, ls=":", lw=1.0, label="paper: centrifugal for t > 1.7 s")
    ax.legend(fontsize=6, loc="center right")
    save(fig, figdir / "fig3b.png")
    o = run.outcome
    rows = [["regime", "II", str(o["regime"]), "–"],
            ["centrifugal from t (s)", f"> {FIG3B_T_CENTRIFUGAL:g}", fmt(o["t_centrifugal_s"]),
             fmt_diff(o["t_centrifugal_s"], FIG3B_T_CENTRIFUGAL)],
            ["drum revolutions until then", f"> {FIG3B_T_CENTRIFUGAL * 43 / (2 * math.pi):.3g}",
             fmt(o["revolutions_to_centrifugal"]), "–"],
            ["free flight before", "yes (text)", fmt(bool(o["free_flight"])), "–"]]
    notes["fig3b"] = o["t_centrifugal_s"]
    s = Section("Fig. 3b — φ(t) in regime II, μ_w = 0.665, Ω = 43 rad/s")
    s.add("Config `configs/paper/fig3b.yaml`.  The paper's panel (b) is an external file (`\\input few_f3b`) "
          "that is not in its LaTeX source, so only the text's numbers can be compared.\n\n"
          "![Fig. 3b](figures/fig3b.png)")
    s.add(table(["quantity", "paper", "drumsweep", "difference"], rows))
    s.add(f"Both are regime II: oscillations of changing amplitude with flights, then the centrifugal state.  "
          f"drumsweep gets there after {o['t_centrifugal_s']:.2g} s instead of > 1.7 s.  At μ_w = 0.665 the particle "
          "sits at the I/II boundary where the paper's own Ω_c jumps between 25 and 43 rad/s from one μ_w to the "
          "next; the time to the centrifugal state depends on each slip and landing, i.e. on the contact "
          "parameters the paper does not give (k_n, γ_s) and on the particle size (see Fig. 1b).")
    return s


def fig4(out: Path, figdir: Path, notes: dict) -> Section:
    main = load_sweep(out / "fig4")
    other = load_sweep(out / "fig4_mu0.47")
    runs = dict(sorted(runs_by(main, "drum.omega").items()))
    runs47 = dict(sorted(runs_by(other, "drum.omega").items()))
    from drumsweep.plot import plot_phase_space

    fig, (top, bottom) = new_figure((COLUMN_WIDTH_IN, 4.6), 2, 1)
    labels = [f"Ω = {om:g} rad/s" for om in runs]
    plot_phase_space(list(runs.values()), top, labels=labels)
    plot_phase_space(list(runs.values()), bottom, normalized=True, labels=labels, legend=False)
    for i, om in enumerate(runs):
        phi, rate = fig4b_curve(int(om))
        bottom.plot(phi, rate, color=GREY, lw=0.6, ls=LINE_STYLES[i % len(LINE_STYLES)], zorder=0,
                    label="paper Fig. 4b" if i == 0 else None)
    for ax in (top, bottom):
        ax.set_xlim(-0.05, math.pi / 2 + 0.05)
    handles = [h for h, text in zip(*bottom.get_legend_handles_labels()) if text == "paper Fig. 4b"]
    bottom.legend(handles, ["paper Fig. 4b"], fontsize=6, loc="lower left")
    top.set_title("drumsweep, $\\mu_w$ = 0.6 (colour); paper Fig. 4b in grey below", fontsize=7)
    save(fig, figdir / "fig4.png")
    rows = []
    for om, run in runs.items():
        phi_p, rate_p = fig4b_curve(int(om))
        paper = first_rise_value(phi_p, rate_p, 0.2)
        ours = rate_on_first_rise(run, 0.2) / om
        ours47 = rate_on_first_rise(runs47[om], 0.2) / om if om in runs47 else math.nan
        rows.append([f"φ̇/Ω at φ = 0.2 rad, first rise, Ω = {om:g} rad/s", fmt(paper), fmt(ours), fmt(ours47),
                     fmt_diff(ours, paper)])
    phi1, rate1 = fig4b_curve(1)
    falling = np.nonzero(np.diff(phi1) < 0)[0]
    loop = phi1[falling[0]:] if falling.size else phi1
    centre_p = 0.5 * (loop.min() + loop.max())
    slow = steady_oscillation(runs[1.0], since=0.5)
    centre = math.radians(slow["mean_deg"])
    rows.append(["centre of the Ω = 1 rad/s orbit, φ (rad)", fmt(centre_p), fmt(centre),
                 fmt(math.radians(steady_oscillation(runs47[1.0], since=0.5)["mean_deg"])) if 1.0 in runs47 else "–",
                 fmt_diff(centre, centre_p)])
    phi11, _ = fig4b_curve(11)
    fast = steady_oscillation(runs[11.0], since=0.5)
    rows.append(["largest φ of the Ω = 11 rad/s orbit (rad)", fmt(phi11.max()), fmt(math.radians(fast["max_deg"])),
                 fmt(math.radians(steady_oscillation(runs47[11.0], since=0.5)["max_deg"])) if 11.0 in runs47 else "–",
                 fmt_diff(math.radians(fast["max_deg"]), phi11.max())])
    stuck = main.geometry["drum_diameter"] / 2 / R_ONE
    sliding = [float(r[2]) / float(r[1]) - 1 for r in rows[3:5]]
    s = Section("Fig. 4 — phase space for Ω = 1, 2, 5, 11, 20 rad/s")
    s.add("Configs `configs/paper/fig4.yaml` (μ_w = 0.6) and `configs/paper/fig4_mu0.47.yaml`.  The paper's "
          "caption does not give μ_w.  Its figure does: the small orbits circle φ = "
          f"{centre_p:.2f} rad = {math.degrees(centre_p):.0f} deg = arctan(0.60), and the full-sliding orbits "
          "span 0–90 deg, the turning angle of μ_w = 0.6 (88.97 deg; the text: \"φ ∈ [0°, 90°]\").  "
          "drumsweep's main run therefore uses μ_w = 0.6; the μ_w = 0.47 column is the value of Figs. 1b/2b.  "
          "Top: drumsweep (φ, φ̇); bottom: (φ, φ̇/Ω) with the paper's Fig. 4b in grey.\n\n"
          "![Fig. 4](figures/fig4.png)")
    s.add(table(["quantity", "paper (μ_w = 0.6)", "drumsweep μ_w = 0.6", "drumsweep μ_w = 0.47",
                 "difference (0.6)"], rows))
    s.add(f"The shapes agree: at Ω = 1, 2, 5 rad/s the particle first sticks (a horizontal line), then slides "
          "into an orbit about arctan μ_w; at 11 and 20 rad/s it slides from the start and the orbits of 11 and 20 "
          "coincide in (φ, φ̇), as the full-sliding theory says (Ω does not enter eq. one_part1).  The sticking "
          f"line is the one systematic difference: φ̇/Ω = {stuck:.2f} in drumsweep and 1.00 in the paper.  "
          "drumsweep's wall surface moves at Ω·D/2 (the contact-point velocity), so a non-rotating particle stuck to it "
          f"orbits at Ω·(D/2)/R = {stuck:.2f} Ω; the paper's particle orbits at exactly Ω, i.e. its wall moved at "
          "Ω·R at the particle centre, or its φ̇ was normalised so.  In full sliding (Ω = 11, 20) drumsweep's "
          f"φ̇ is that of eq. one_part2 for R = 4.5 cm, {100 * min(sliding):.0f}–{100 * max(sliding):.0f} % above "
          "the paper's digitised curve; φ̇ in full sliding scales as sqrt(g/R), so this is the particle-size "
          "question of Fig. 1b again (R ≈ 3.8 cm would raise drumsweep's values further, so the paper's "
          "curve is not explained by R alone; its φ̇ may be smoothed or the wall contact slightly soft).")
    return s


def fig5(out: Path, figdir: Path, notes: dict) -> Section:
    data = load_sweep(out / "fig5")
    runs = dict(sorted(runs_by(data, "particles.count").items()))
    fig, axes = new_figure((COLUMN_WIDTH_IN + 0.3, 2.55), 2, 3)
    from matplotlib.patches import Circle

    rows = []
    for j, (n, run) in enumerate(runs.items()):
        plot_snapshot(run, None, axes[0, j])
        axes[0, j].set_title(f"drumsweep N = {int(n)}", fontsize=6.5)
        ax = axes[1, j]
        pts = (FIG5_PARTICLES[int(n)] - np.array(FIG5_CENTRE)) * FIG5_METRES
        ax.add_patch(Circle((0, 0), 0.05, fill=False, lw=1.6, color="k"))
        for x, y in pts:
            ax.add_patch(Circle((x, y), 0.005, facecolor="#d0d0d0", edgecolor="k", lw=0.5))
        lim = 1.13 * 0.05
        ax.set_xlim(-lim, lim)
        ax.set_ylim(-lim, lim)
        ax.set_aspect("equal")
        ax.set_axis_off()
        ax.set_title(f"paper Fig. 5, N = {int(n)}", fontsize=6.5)
        on_wall_p = int((np.hypot(pts[:, 0], pts[:, 1]) > 0.045 - 0.0008).sum())
        traj = run.trajectory
        on_wall = int(traj.wall_contact[-1].sum())
        rows.append([f"N = {int(n)}: centrifugal", fmt(FIG5_CENTRIFUGAL[int(n)]), fmt(bool(run.outcome["centrifugal"])),
                     "same" if FIG5_CENTRIFUGAL[int(n)] == bool(run.outcome["centrifugal"]) else "differs"])
        rows.append([f"N = {int(n)}: particles touching the wall in the snapshot", str(on_wall_p),
                     f"{on_wall} (t = {traj.time[-1]:g} s)", f"{on_wall - on_wall_p:+d}"])
    save(fig, figdir / "fig5.png")
    notes["fig5"] = ", ".join(fmt(bool(runs[n].outcome["centrifugal"])) for n in runs)
    nc = of_protocol(load_sweep(out / "fig6b").summary)
    nc_05 = nc[np.isclose(nc["friction"], 0.5) & np.isclose(nc["wall_friction"], 0.35)]["n_c"]
    x_p, n_p = fig6b_paper(0.5)
    paper_05 = float(n_p[np.argmin(np.abs(x_p - 0.35))])
    s = Section("Fig. 5 — N = 5, 15, 20 rotating particles, Ω = 50 rad/s, μ = 0.75, μ_w = 0.35")
    s.add("Config `configs/paper/fig5.yaml` (a grid over `particles.count`, seed 1, 3 s).  Top: drumsweep at the "
          "end of the run (the red mark on the rim turns with the drum); bottom: the paper's snapshots redrawn "
          "from its picture coordinates.\n\n![Fig. 5](figures/fig5.png)")
    s.add(table(["quantity", "paper", "drumsweep", "difference"], rows))
    if (figdir / "fig5_N20.gif").is_file():
        s.add("The N = 20 run as an animation (`drumsweep animate`): [figures/fig5_N20.gif](figures/fig5_N20.gif).")
    s.add("N = 5 forms a line at the bottom in both.  For N = 15 the paper shows two layers near the bottom, "
          "drumsweep a ring that rides round with the wall: drumsweep's N_c at this friction is lower than the "
          f"paper's (Fig. 6b: drumsweep's N_c for μ = 0.5 at μ_w = 0.35 is {fmt(float(pd.to_numeric(nc_05).iloc[0]))}, the paper's "
          f"{paper_05:.0f}; μ = 0.75 was not swept).  Which "
          "state a 15-particle pile reaches depends on the initial packing (drumsweep: random placement from the "
          "seed, settled 0.5 s with the drum at rest, then an impulsive start; the paper does not describe its "
          "start) and on the contact parameters.  N = 20 is the centrifugal ring in both.")
    return s


def fig6a(out: Path, figdir: Path, notes: dict) -> Section:
    data = load_sweep(out / "fig6a")
    run = the_run(data)
    t_p, phi_p = FIG6A_T(FIG6A_CURVE[:, 0]), FIG6A_PHI(FIG6A_CURVE[:, 1])
    from drumsweep.plot import plot_mean_angle

    fig, ax = new_figure()
    plot_mean_angle(run, ax)
    ax.plot(t_p, phi_p, color=GREY, ls="--", lw=0.8, label="paper Fig. 6a")
    ax.legend(fontsize=6, loc="upper right")
    save(fig, figdir / "fig6a.png")
    late_p = curve_oscillation(t_p, phi_p, since=1.5)
    late = steady_oscillation(run, since=1.5)
    first = float(run.outcome["first_turning_point_deg"])
    off_wall = np.nonzero(~run.trajectory.wall_contact.all(axis=1))[0]
    one_layer = float(run.trajectory.time[off_wall[-1] + 1]) if off_wall.size and off_wall[-1] + 1 < len(
        run.trajectory.time) else math.nan
    early_p_amp = curve_oscillation(t_p, phi_p, 0.0, 1.2)["amplitude_deg"]
    first_p = float(phi_p[t_p < 0.35].max())
    rows = [["first maximum of ⟨φ⟩ (deg)", fmt(first_p), fmt(first), fmt_diff(first, first_p)],
            ["after t = 1.5 s: maximum of ⟨φ⟩ (deg)", fmt(late_p["max_deg"]), fmt(late["max_deg"]),
             fmt_diff(late["max_deg"], late_p["max_deg"])],
            ["after t = 1.5 s: minimum of ⟨φ⟩ (deg)", fmt(late_p["min_deg"]), fmt(late["min_deg"]),
             fmt_diff(late["min_deg"], late_p["min_deg"])],
            ["after t = 1.5 s: mean ⟨φ⟩ (deg); arctan μ_w = 19.3", fmt(late_p["mean_deg"]), fmt(late["mean_deg"]),
             fmt_diff(late["mean_deg"], late_p["mean_deg"])],
            ["after t = 1.5 s: oscillation ω (rad/s)", fmt(late_p["omega_rad_s"]), fmt(late["omega_rad_s"]),
             fmt_diff(late["omega_rad_s"], late_p["omega_rad_s"])],
            ["all particles on the wall from t (s)", f"≈ {FIG6A_REORGANISATION:g} (one layer)", fmt(one_layer),
             fmt_diff(one_layer, FIG6A_REORGANISATION)]]
    notes["fig6a"] = (late, late_p)
    s = Section("Fig. 6a — ⟨φ⟩(t) of N = 5 rotating particles, Ω = 50 rad/s, μ = 0.75, μ_w = 0.35")
    s.add("Config `configs/paper/fig6a.yaml` (seed 1).\n\n![Fig. 6a](figures/fig6a.png)")
    s.add(table(["quantity", "paper", "drumsweep", "difference"], rows))
    amp = late["amplitude_deg"]
    start_on_wall = int(run.trajectory.wall_contact[0].sum())
    amp_p = late_p["amplitude_deg"]
    s.add("After the transient both oscillate about arctan μ_w = 19.3 deg like one non-rotating particle (the "
          "frustrated rotations the paper describes), with the same frequency.  Both piles start in two layers "
          f"(drumsweep: {start_on_wall} of the five on the wall at t = 0) and spread into one; drumsweep's does so by "
          f"t = {one_layer:.2g} s, earlier than the paper's ≈ 1.25 s, and keeps a larger amplitude "
          f"({amp:.3g} deg against the paper's {amp_p:.3g} deg after, {early_p_amp:.3g} deg before its "
          "reorganisation).  The settled start (random placement from seed 1, 0.5 s of settling with the drum at "
          "rest, impulsive start) is drumsweep's choice; the paper does not describe its initial packing, and the "
          "late amplitude depends on it (the oscillation is marginally stable, eq. focus: nothing damps a given "
          "amplitude down to a preferred one).")
    return s


#: The contact-law variants of Fig. 3a and of the reduced Fig. 6b grid (configs/paper/*_<law>.yaml).
FIG3A_LAWS = (("fig3a", "paper's law (viscous, linear)"), ("fig3a_spring", "tangential spring"),
              ("fig3a_hertz", "Hertz normal"))
FIG6B_LAWS = (("fig6b_viscous", "paper's law"), ("fig6b_spring", "tangential spring"),
              ("fig6b_rolling", "rolling friction μ_r = 0.05"), ("fig6b_hertz", "Hertz normal"))


def contact_laws(out: Path, figdir: Path, notes: dict) -> Section:
    """Fig. 3a and (a reduced) Fig. 6b under the contact laws beyond the paper's."""
    s = Section("Contact laws — Fig. 3a and Fig. 6b under the laws beyond the paper's")
    present = [(name, label) for name, label in FIG3A_LAWS if (out / name / "summary.csv").is_file()]
    mu_p, om_p = FIG3A_MU(FIG3A_CIRCLES[:, 0]), FIG3A_OMEGA(FIG3A_CIRCLES[:, 1])
    fig, ax = new_figure((COLUMN_WIDTH_IN, 2.6))
    ax.plot(mu_p, om_p, "s", mfc="none", color=GREY, ms=4, label="paper Fig. 3a")
    rows, frames = [], {}
    for (name, label), style in zip(present, ("o-", "^-", "v-")):
        frame = of_protocol(load_sweep(out / name).summary).sort_values("wall_friction")
        frames[name] = frame
        ok = frame["omega_c"].notna()
        ax.plot(frame["wall_friction"][ok], frame["omega_c"][ok].astype(float), style, ms=2.5, lw=0.8, label=label)
        bounds = regime_boundaries(frame)
        second = frame[frame["regime"] == "II"]["omega_c"].astype(float)
        third = frame[frame["regime"] == "III"]["omega_c"].astype(float)
        rows.append([label, fmt(bounds["I/II"], 3), fmt(bounds["II/III"], 3),
                     f"{second.min():.3g}–{second.max():.3g}" if len(second) else "–",
                     f"{third.min():.3g}–{third.max():.3g}" if len(third) else "–", str(int(frame["runs"].sum()))])
    for x in FIG3A_BOUNDARIES.values():
        ax.axvline(float(FIG3A_MU(x)), color=GREY, ls=":", lw=1.0)
    ax.set_xlabel("wall friction $\\mu_w$")
    ax.set_ylabel("$\\Omega_c$ (rad/s)")
    ax.set_ylim(0, 85)
    ax.legend(fontsize=5.5)
    save(fig, figdir / "fig3a_laws.png")
    paper_row = ["paper", fmt(float(FIG3A_MU(FIG3A_BOUNDARIES["I/II"])), 3),
                 fmt(float(FIG3A_MU(FIG3A_BOUNDARIES["II/III"])), 3),
                 f"{om_p[(mu_p > 0.65) & (mu_p < 0.715)].min():.3g}–{om_p[(mu_p > 0.65) & (mu_p < 0.715)].max():.3g}",
                 f"{om_p[mu_p >= 0.715].min():.3g}–{om_p[mu_p >= 0.715].max():.3g}", "–"]
    s.add("Configs `configs/paper/fig3a.yaml`, `fig3a_spring.yaml` (Cundall–Strack tangential spring, k_t = 2/7 "
          "k_n, static = dynamic friction), `fig3a_hertz.yaml` (Hertz normal law, k_h = 5.7e5 N/m^1.5): the same "
          "critical_omega search, one non-rotating particle (so rolling friction does not enter).  The laws are "
          "defined and validated in [contact-laws.md](contact-laws.md).\n\n![Fig. 3a under the contact laws]"
          "(figures/fig3a_laws.png)")
    s.add(table(["law", "I/II boundary μ_w", "II/III boundary μ_w", "Ω_c in regime II (rad/s)",
                 "Ω_c in regime III (rad/s)", "runs"], [paper_row, *rows]))
    if "fig3a" in frames and len(frames) > 1:
        base = frames["fig3a"].set_index("wall_friction")["omega_c"].astype(float)
        diffs = []
        for name, label in present[1:]:
            other = frames[name].set_index("wall_friction")["omega_c"].astype(float)
            delta = (other - base).dropna()
            changed = int((delta.abs() > 0.5).sum())
            diffs.append(f"{label}: Ω_c differs from the paper's law by more than 0.5 rad/s (twice the bisection "
                         f"tolerance) at {changed} of {len(delta)} μ_w, largest |ΔΩ_c| = {delta.abs().max():.3g} rad/s")
        s.add("; ".join(diffs) + ".")

    present6 = [(name, label) for name, label in FIG6B_LAWS if (out / name / "summary.csv").is_file()]
    if present6:
        fig, ax = new_figure((COLUMN_WIDTH_IN, 2.6))
        rows6 = []
        frames6 = {name: of_protocol(load_sweep(out / name).summary).sort_values("wall_friction")
                   for name, _ in present6}
        mus = sorted(set().union(*[set(np.round(f["wall_friction"].astype(float), 3)) for f in frames6.values()]))
        for i, (name, label) in enumerate(present6):
            frame = frames6[name]
            x = frame["wall_friction"].astype(float) + 0.006 * (i - 1.5)
            n_c = frame["n_c"].astype(float)
            err = np.vstack([n_c - frame["n_c_low"].astype(float), frame["n_c_high"].astype(float) - n_c])
            ax.errorbar(x, n_c, yerr=err, marker="o", ms=2.5, lw=0.8, capsize=1.5, label=label,
                        color=LINE_COLOURS[i % len(LINE_COLOURS)])
        x_p, n_p = fig6b_paper(0.25)
        ax.plot(x_p, n_p - 0.5, ls="none", marker="s", ms=2.5, mfc="none", color=GREY, label="paper μ = 0.25")
        ax.set_xlabel("wall friction $\\mu_w$")
        ax.set_ylabel("critical number $N_c$")
        ax.legend(fontsize=5.5)
        save(fig, figdir / "fig6b_laws.png")
        for mu in mus:
            cells = []
            for name, _ in present6:
                row = frames6[name][np.isclose(frames6[name]["wall_friction"].astype(float), mu)]
                cells.append(f"{fmt(float(row['n_c'].iloc[0]))} [{fmt(float(row['n_c_low'].iloc[0]))}, "
                             f"{fmt(float(row['n_c_high'].iloc[0]))}]" if len(row) else "–")
            rows6.append([f"{mu:g}", *cells])
        runs = [str(int(frames6[name]["runs"].sum())) for name, _ in present6]
        rows6.append(["runs", *runs])
        s.add("Configs `configs/paper/fig6b_viscous.yaml`, `fig6b_spring.yaml`, `fig6b_rolling.yaml` (epsd, μ_r = "
              "0.05 at wall and pair contacts), `fig6b_hertz.yaml`: a reduced Fig. 6b (μ = 0.25, 6 μ_w in [0.2, "
              "0.7], seeds 1–3 and up to 7 where the interval straddles one half, 10-s runs, the default ring "
              "criterion); N in [2, 20] (below the ring capacity of 28, where a full ring of the spring law pushed particles off the wall in a first run of these configs with N up to 28, and left N_c undefined); N_c with its 95 % interval.  Grey: the paper's μ = 0.25 points.\n\n"
              "![Fig. 6b under the contact laws](figures/fig6b_laws.png)")
        s.add(table(["μ_w", *[label for _, label in present6]], rows6))
        if "fig6b_viscous" in frames6:
            base = frames6["fig6b_viscous"].set_index("wall_friction")["n_c"].astype(float)
            notes_n = []
            for name, label in present6[1:]:
                delta = (frames6[name].set_index("wall_friction")["n_c"].astype(float) - base).dropna()
                notes_n.append(f"{label}: N_c − N_c(paper's law) from {delta.min():+.0f} to {delta.max():+.0f} over "
                               f"the {len(delta)} μ_w where both are defined")
            none = [f"{mu:g}" for mu in mus if all(
                frames6[name][np.isclose(frames6[name]["wall_friction"].astype(float), mu)]["n_c"].isna().all()
                for name, _ in present6)]
            tail = (f"  At μ_w = {', '.join(none)} no N of the search goes centrifugal under any law." if none else "")
            s.add("; ".join(notes_n) + "." + tail)
    return s


def stored_calibration(folder: Path) -> CalibrationData | None:
    """The calibration ``folder`` holds, or None if it holds none (its section is left out)."""
    return load_calibration(folder) if (folder / RECORD).is_file() else None


#: The calibration of Fig. 3a (``drumsweep calibrate configs/paper/calibrate_fig3a.yaml``).
CALIBRATE_FIG3A = "calibrate_fig3a"


def calibration_fig3a(out: Path, figdir: Path, notes: dict) -> Section | None:
    """Fig. 3a's points fitted over gamma_s, e_n, the tangential law and the wall speed's point."""
    calibration = stored_calibration(out / CALIBRATE_FIG3A)
    if calibration is None:
        return None
    folder, record = calibration.root, calibration.record
    search = calibration.table[calibration.table["purpose"] == "search"]
    target = pd.read_csv(folder / TARGET_COPY)
    mu_t, om_t = target["wall_friction"].to_numpy(float), target["omega_c"].to_numpy(float)
    second_t, third_t = (mu_t > 0.65) & (mu_t < 0.715), mu_t >= 0.715
    fig, ax = new_figure((COLUMN_WIDTH_IN, 2.6))
    ax.plot(mu_t, om_t, "s", mfc="none", color=GREY, ms=4, label="paper Fig. 3a (target)")
    rows, fits = [], []
    combos = search.groupby(["contact.tangential", "contact.wall_speed_at"], sort=False)
    for i, ((law, where), group) in enumerate(combos):
        best = group.loc[group["loss"].idxmin()]
        summary = pd.read_csv(evaluation_folder(folder, int(best["evaluation"])) / "summary.csv")
        summary = summary.sort_values("wall_friction")
        fitted = summary.set_index("wall_friction")["omega_c"].astype(float).reindex(mu_t).to_numpy()
        res = fitted - om_t
        bounds = regime_boundaries(summary)
        rms = [float(np.sqrt(np.nanmean(res[m] ** 2))) for m in (second_t, third_t)]
        fits.append({"label": f"{law}, wall speed at the {where}", "where": where, "rms_second": rms[0],
                     "rms_third": rms[1], "mean_third": float(np.nanmean(res[third_t])),
                     "at_lowest": float(fitted[np.argmin(mu_t)]), "law": law,
                     "second_range": (float(np.nanmin(fitted[second_t])), float(np.nanmax(fitted[second_t])))})
        rows.append([f"{law}, wall speed at the {where}", fmt(float(best["contact.tangential_damping"]), 3),
                     fmt(float(best["contact.restitution"]), 3), fmt(float(best["loss"]), 3),
                     fmt(rms[0], 2), fmt(rms[1], 2), fmt(bounds["II/III"], 3), str(len(group))])
        ok = np.isfinite(fitted)
        ax.plot(mu_t[ok], fitted[ok], ("o-", "^-", "v-", "D-")[i % 4], ms=2.5, lw=0.8,
                color=LINE_COLOURS[i % len(LINE_COLOURS)], label=f"{law}, {where}")
    ax.set_xlabel("wall friction $\\mu_w$")
    ax.set_ylabel("$\\Omega_c$ (rad/s)")
    ax.set_ylim(0, 85)
    ax.legend(fontsize=5.5)
    save(fig, figdir / "fig3a_calibrated.png")
    best = record["best"]
    error = record["uncertainty"]["standard_error"]
    paper_b = fmt(float(FIG3A_MU(FIG3A_BOUNDARIES["II/III"])), 3)
    wall = float(record.get("wall_time_s", float("nan")))
    ranges = record["config"]["calibrate"]["parameters"]
    notes["calibration_fig3a"] = (best, record["best_loss"])
    s = Section("Calibration — Fig. 3a's points over γ_s, e_n, the tangential law and the wall speed")
    s.add(f"`drumsweep calibrate configs/paper/calibrate_fig3a.yaml`: the paper's {len(target)} Fig. 3a points "
          f"(regimes II and III, μ_w from {mu_t.min():g} to {mu_t.max():g}; regime I has none, it begins where "
          "Ω_c diverges) as one target with a standard deviation of 10 % of each Ω_c, the loss a χ²; per "
          "evaluation the critical_omega search of Fig. 3a at those μ_w (12 coarse Ω in [5, 80] rad/s, bisection "
          f"to 0.5 rad/s, 10-s runs).  Fitted: γ_s in [{ranges['contact.tangential_damping']['min']:g}, "
          f"{ranges['contact.tangential_damping']['max']:g}] N s/m and e_n in [{ranges['contact.restitution']['min']:g}, "
          f"{ranges['contact.restitution']['max']:g}] (differential evolution, then Nelder–Mead, "
          f"{record['config']['calibrate']['max_evaluations']} evaluations per combination) for each combination "
          "of the tangential law (viscous, spring) and of where the wall's speed is taken "
          "(`contact.wall_speed_at`: at the contact point, Ω D/2, drumsweep's default; at the particle "
          "centre, Ω R, which makes a particle riding with the wall orbit at Ω as the paper's does).  "
          f"{record['evaluations']} evaluations in {wall:.0f} s on 2 cores.\n\n"
          "![Fig. 3a calibrated](figures/fig3a_calibrated.png)")
    s.add(table(["combination (best of each)", "γ_s (N s/m)", "e_n", "χ²", "rms residual II (rad/s)",
                 "rms residual III (rad/s)", f"II/III boundary μ_w (paper {paper_b})", "evaluations"], rows))
    s.add(f"Best: {best['contact.tangential']} law, wall speed at the {best['contact.wall_speed_at']}, γ_s = "
          f"{best['contact.tangential_damping']:.3g} ± {error['contact.tangential_damping']:.2g} N s/m, e_n = "
          f"{best['contact.restitution']:.3g} ± {error['contact.restitution']:.2g} (standard errors from the "
          f"loss curvature), χ² = {record['best_loss']:.4g} over {len(target)} points.")
    best_third = min(fits, key=lambda f: f["rms_third"])
    best_second = min(fits, key=lambda f: f["rms_second"])
    centre = [f for f in fits if f["where"] == "centre"]
    contact = [f for f in fits if f["where"] == "contact"]
    lowest = mu_t.min()
    at_bound = [name for name, value in best.items() if name in ranges and isinstance(value, float)
                and (math.isclose(value, ranges[name]["min"]) or math.isclose(value, ranges[name]["max"]))]
    rough = any(str(n).startswith("an uncertainty probe") for n in record.get("notes", []))

    def listed(group: list[dict]) -> str:
        return ", ".join(f"{f['rms_third']:.2g}" for f in group)

    others = listed([f for f in fits if f is not best_third])
    spring = min((f for f in fits if f["law"] == "spring"), key=lambda f: f["rms_second"] ** 2 + f["rms_third"] ** 2)
    s.add(
        f"What fits: the II/III boundary (all four combinations put it where the paper does), and regime III to "
        f"{best_third['rms_third']:.2g} rad/s rms ({best_third['label']}; the others "
        f"{others}).  drumsweep's Ω_c in regime III "
        f"stays above the paper's (mean residual {min(f['mean_third'] for f in fits):+.2g} rad/s at best), and taking "
        "the wall speed at the particle centre makes it worse, not better (rms "
        f"{listed(centre)} against {listed(contact)} at the contact point): a particle that orbits at Ω "
        "rather than 1.11 Ω needs a faster drum to press on the wall over the top.  What is left is the criterion "
        "(drumsweep asks for two revolutions on the wall at half the drum's rate or more, held for four more; the "
        "paper for \"overturns\" while touching the wall), not the wall speed.  What does not fit: regime II's "
        f"steep rise towards the I/II boundary.  The closest, {best_second['label']}, has rms "
        f"{best_second['rms_second']:.2g} rad/s there and Ω_c = {best_second['at_lowest']:.3g} rad/s at μ_w = "
        f"{lowest:g} against the paper's {om_t[np.argmin(mu_t)]:.3g}: a small γ_s (the landing does not catch the "
        "wall) and a high e_n (the particle bounces) raise it, at the cost of regime III, the trade-off of the "
        "γ_s section above.  Under the tangential spring the best candidates keep regime II's Ω_c within "
        f"{spring['second_range'][0]:.3g}–{spring['second_range'][1]:.3g} rad/s (the best spring fit) against the "
        f"paper's {om_t[second_t].min():.3g}–{om_t[second_t].max():.3g}."
        + (f"  {' and '.join(at_bound)} ended at a bound of its range" if at_bound else "")
        + ("; an uncertainty probe found a lower loss than the search's best, so the loss is rough on the scale "
           "of the probes (regime II's Ω_c depends on the sequence of slips and landings) and the standard "
           "errors above describe its local curvature, not a confidence interval." if rough else
           ("." if at_bound else "")))
    return s


#: The calibration of Fig. 6b at the paper's observation time (``configs/paper/calibrate_fig6b.yaml``).
CALIBRATE_FIG6B = "calibrate_fig6b"


def calibration_fig6b(out: Path, figdir: Path, notes: dict) -> Section | None:
    """Fig. 6b's N_c at 3 s fitted over the criterion's orbit-rate threshold."""
    calibration = stored_calibration(out / CALIBRATE_FIG6B)
    if calibration is None:
        return None
    folder, record = calibration.root, calibration.record
    evaluations = calibration.table.sort_values("outcome.min_orbit_rate")
    fit = calibration.fit.sort_values("wall_friction")
    key = "outcome.min_orbit_rate"
    best, error = record["best"][key], record["uncertainty"]["standard_error"][key]
    fig, (left, right) = new_figure((COLUMN_WIDTH_IN * 2, 2.4), 1, 2)
    x_p, n_p = fig6b_paper(0.25)
    left.plot(x_p, n_p, "s", mfc="none", color=GREY, ms=4, label="paper μ = 0.25")
    left.plot(fit["wall_friction"], fit["simulated"], "o-", ms=3, lw=0.8, color=LINE_COLOURS[0],
              label=f"drumsweep, 3 s, min_orbit_rate = {best:.3g}")
    left.set_xlabel("wall friction $\\mu_w$")
    left.set_ylabel("critical number $N_c$")
    left.legend(fontsize=5.5)
    search = evaluations[evaluations["purpose"] == "search"]
    right.plot(search[key], search["loss"], "o", ms=3, color=LINE_COLOURS[1])
    right.axvline(best, color=GREY, ls=":", lw=1.0)
    right.set_xlabel("criterion: min_orbit_rate")
    right.set_ylabel("loss $\\sum (N_c - N_c^{paper})^2$")
    save(fig, figdir / "fig6b_calibrated.png")
    rows = [[f"{mu:g}", fmt(obs), fmt(sim), fmt(res)] for mu, obs, sim, res in
            zip(fit["wall_friction"], fit["observed"], fit["simulated"], fit["residual"], strict=True)]
    wall = float(record.get("wall_time_s", float("nan")))
    rms = math.sqrt(record["best_loss"] / len(fit))
    notes["calibration_fig6b"] = (best, error, rms)
    s = Section("Calibration — Fig. 6b at the paper's observation time")
    seeds = record["config"]["sweep"]["seeds"]
    s.add("`drumsweep calibrate configs/paper/calibrate_fig6b.yaml`: the paper's N_c of its μ = 0.25 series at "
          f"{len(fit)} wall frictions as the target; per evaluation the critical_n search (N in [2, 28], seeds "
          f"{seeds[0]}–{seeds[-1]}) of runs of 3 s, the span of the paper's Fig. 6a, with no extension; a point whose "
          f"N_c lies beyond N = 28 counts {record['missing_residual']:g} particles off.  The paper states its "
          "criterion only in words, so the fitted parameter is the criterion's orbit-rate threshold "
          "`outcome.min_orbit_rate` in [0.5, 0.95] (Brent): every particle must advance at that fraction of the "
          f"drum's rate (0.5, the default, a ring on the wall; 0.9, riding with it).  {record['evaluations']} "
          f"evaluations ({record['search_evaluations']} of the search) in {wall:.0f} s on 2 cores.\n\n"
          "![Fig. 6b calibrated](figures/fig6b_calibrated.png)")
    s.add(table(["μ_w", "paper N_c", "drumsweep N_c (fit)", "residual"], rows))
    s.add(f"Best min_orbit_rate = {best:.3g} ± {error:.2g} (standard error from the loss curvature), loss "
          f"{record['best_loss']:.4g} particles² over {len(fit)} points (rms {rms:.2f} particles).  Right: the loss of "
          "every candidate of the search; it is a step function of the threshold, since N_c is an integer.")
    close = fit[fit["residual"].abs() <= 3]
    lowest_mu = float(fit["wall_friction"].iloc[0])
    highest_low = max(
        float(pd.read_csv(evaluation_folder(folder, int(e)) / "summary.csv")
              .set_index("wall_friction")["n_c"].get(lowest_mu, np.nan))
        for e in evaluations["evaluation"])
    s.add(
        f"What fits: with a co-rotation threshold (min_orbit_rate ≈ {best:.2g}: riding with the wall, not rolling "
        f"along it) drumsweep's N_c at 3 s matches the paper within 3 particles at {len(close)} of the {len(fit)} "
        f"wall frictions (μ_w = {', '.join(f'{m:g}' for m in close['wall_friction'])}).  What cannot be fitted by "
        f"the criterion: the paper's rise towards small μ_w (N_c = {fit['observed'].iloc[0]:.0f} at μ_w = "
        f"{fit['wall_friction'].iloc[0]:g}); drumsweep's N_c stays between {fit['simulated'].min():.0f} and "
        f"{fit['simulated'].max():.0f} at every μ_w, and no threshold the search tried gives more than "
        f"{highest_low:.0f} at μ_w = {fit['wall_friction'].iloc[0]:g} (a lower threshold lowers N_c at every μ_w), "
        "so the μ_w dependence comes from something the paper does not give: how its "
        "runs started (drumsweep settles a pile at rest and starts the drum at once), k_n, γ_s and e_n between "
        "particles.")
    return s


def summary_cell(frame: pd.DataFrame, mu: float, mu_w: float, column: str = "n_c") -> float:
    """One value of a critical_n summary at (mu, mu_w); nan where the row is missing."""
    row = frame[np.isclose(frame["friction"], mu) & np.isclose(frame["wall_friction"], mu_w)]
    return float(pd.to_numeric(row[column], errors="coerce").iloc[0]) if not row.empty else math.nan


def median_abs(values) -> float:
    finite = [abs(v) for v in values if math.isfinite(v)]
    return float(np.median(finite)) if finite else math.nan


def fig6b_rows(frames: dict[str, pd.DataFrame]) -> tuple[list[list[str]], dict[str, dict[float, list[float]]]]:
    """The Fig. 6b table against the paper's points (impulsive and quasi-static columns, the
    co-rotation value) and, per protocol and mu, N_c - paper at mu_w >= 0.5."""
    summary, quasi, corotation = frames["impulsive"], frames["quasi_static"], frames["co-rotation at 3 s"]
    rows = []
    diffs = {name: {0.25: [], 0.5: []} for name in frames}
    for mu in (0.25, 0.5):
        x, n_p = fig6b_paper(mu)
        for mu_w, paper in zip(x, n_p):
            if not np.isclose(mu_w * 40, round(mu_w * 40)):  # the 0.025 grid points of the paper's series
                continue
            ours, low, high = (summary_cell(summary, mu, mu_w, c) for c in ("n_c", "n_c_low", "n_c_high"))
            if math.isnan(ours) and math.isnan(low):
                continue
            slow, slow_low, slow_high, rate = (summary_cell(quasi, mu, mu_w, c)
                                               for c in ("n_c", "n_c_low", "n_c_high", "ramp_rate"))
            for name, frame in frames.items():
                if mu_w >= 0.5 - 1e-9:
                    diffs[name][mu].append(summary_cell(frame, mu, mu_w) - paper)
            rows.append([f"{mu:g}", f"{mu_w:g}", f"{int(paper) - 1}–{int(paper)}", fmt(ours),
                         f"[{fmt(low)}, {fmt(high)}]", fmt(slow), f"[{fmt(slow_low)}, {fmt(slow_high)}]", fmt(rate),
                         fmt(summary_cell(corotation, mu, mu_w)), fmt_diff(ours, paper, 2), fmt_diff(slow, paper, 2)])
    return rows, diffs


def fig6b(out: Path, figdir: Path, notes: dict) -> Section:
    data = load_sweep(out / "fig6b")
    everything = data.summary
    summary = of_protocol(everything)  # impulsive: the drum at Omega from t = 0
    quasi = of_protocol(everything, "quasi_static")
    corotation = of_protocol(load_sweep(out / "fig6b_corotation").summary)
    grid = load_sweep(out / "fig6b_mu0_grid").results
    refs = []
    for mu, marker, fill in ((0.25, "o", "none"), (0.5, "o", GREY)):
        x, n = fig6b_paper(mu)
        refs.append({"x": x, "y": n - 0.5, "yerr": 0.5, "marker": marker, "mfc": fill, "label": f"paper μ = {mu:g}"})
    fig, ax = new_figure((COLUMN_WIDTH_IN, 3.0))
    shown = everything[everything["friction"].astype(float) > 0]  # mu = 0 never centrifuges (below)
    plot_critical_n(shown, ax, count_max=28, reference=refs, **{k: v for k, v in data.geometry.items()
                                                               if k != "gravity"})
    ax.legend(loc="upper right", fontsize=4.8, handlelength=1.5, ncol=2)
    save(fig, figdir / "fig6b.png")

    fig, ax = new_figure()
    for i, mu in enumerate((0.25, 0.5)):
        for frame, ls, what in ((summary, "-", "ring, impulsive"), (quasi, "-.", "ring, quasi-static"),
                                (corotation, "--", "co-rotation at 3 s, impulsive")):
            rows = frame[np.isclose(frame["friction"], mu)].sort_values("wall_friction")
            if rows.empty:
                continue
            ax.plot(rows["wall_friction"], rows["n_c"].astype(float), color=LINE_COLOURS[i], ls=ls, marker="o",
                    ms=2.5, mfc="white", lw=0.8, label=f"μ = {mu:g}, {what}")
        x, n = fig6b_paper(mu)
        ax.plot(x, n - 0.5, ls="none", marker="s", ms=2.5, color=LINE_COLOURS[i], label=f"paper μ = {mu:g}")
    mu_grid = np.linspace(0.2, 0.7, 200)
    ax.plot(mu_grid, [analytic.critical_count_bound(m, 0.1, 0.01) for m in mu_grid], color="k", lw=0.8,
            label="eq. n_c bound (μ = 0)")
    ax.set_xlabel("wall friction $\\mu_w$")
    ax.set_ylabel("critical number $N_c$")
    ax.legend(fontsize=4.6, ncol=2)
    save(fig, figdir / "fig6b_criterion.png")

    frames = {"impulsive": summary, "quasi_static": quasi, "co-rotation at 3 s": corotation}
    rows, diffs = fig6b_rows(frames)
    distance = {name: {mu: median_abs(v) for mu, v in by_mu.items()} for name, by_mu in diffs.items()}
    distance_rows = [[name, *(f"{distance[name][mu]:.1f}" if math.isfinite(distance[name][mu]) else "–"
                              for mu in (0.25, 0.5)),
                      str(sum(math.isfinite(v) for mu in (0.25, 0.5) for v in diffs[name][mu]))]
                     for name in frames if not frames[name].empty]
    mu0 = summary[np.isclose(summary["friction"], 0.0)]
    analytic_rows = []
    for mu_w in (0.3, 0.5, 0.7):
        row = mu0[np.isclose(mu0["wall_friction"], mu_w)]
        g = grid[np.isclose(grid["contact.wall_friction"], mu_w)]
        analytic_rows.append([f"{mu_w:g}", fmt(analytic.critical_count(mu_w, 0.1, 0.01)),
                              fmt(float(pd.to_numeric(row["n_c"], errors="coerce").iloc[0])) if not row.empty else "–",
                              f"{int(g['centrifugal'].astype(str).str.lower().eq('true').sum())} of {len(g)}",
                              f"{g['orbit_rate'].astype(float).max():.2g}", f"{g['spin_rate'].astype(float).min():.2g}"])
    n_runs = int(everything["runs"].sum())
    seeds = len(data.sweep.get("seeds", []))
    med = {mu: float(np.median(v)) if v else math.nan for mu, v in diffs["impulsive"].items()}
    notes["fig6b"] = med
    notes["fig6b_quasi"] = {mu: float(np.nanmedian(v)) if v else math.nan for mu, v in diffs["quasi_static"].items()}

    def plateau(frame, mu):
        rows = frame[np.isclose(frame["friction"], mu) & (frame["wall_friction"] >= 0.5 - 1e-9)]
        return float(np.nanmedian(pd.to_numeric(rows["n_c"], errors="coerce").astype(float)))

    def plateau_paper(mu):
        x, n = fig6b_paper(mu)
        return float(np.median(n[x >= 0.5 - 1e-9]))

    widths = (pd.to_numeric(everything["n_c_high"], errors="coerce")
              - pd.to_numeric(everything["n_c_low"], errors="coerce"))
    widths = widths[(pd.to_numeric(everything["friction"]) > 0)].dropna()
    undecided = int(pd.to_numeric(everything["undecided"], errors="coerce").sum())
    quasi_rates = pd.to_numeric(quasi["ramp_rate"], errors="coerce").dropna() if not quasi.empty else pd.Series([])
    still_moving = int(quasi["notes"].astype(str).str.contains("still moved").sum()) \
        if not quasi.empty else 0
    s = Section("Fig. 6b — critical particle number N_c(μ_w), Ω = 50 rad/s, D/d = 10")
    s.add(f"Config `configs/paper/fig6b.yaml` (`critical_n`: μ = 0, 0.25, 0.5; 21 μ_w in [0.2, 0.7]; N in "
          f"[2, 28] by bisection; {seeds} seeds per N; the default centrifugal criterion, the ring: every particle "
          "on the wall making full overturns, held 4 revolutions; N_c = smallest N at which at least half of the "
          "decided runs end centrifugal; two drive protocols side by side: `impulsive`, the drum at Ω from "
          "t = 0 (runs of 10 s), and `quasi_static`, spun up from rest at 20 rad/s², then at halved rates until "
          "N_c stops moving, each ramp followed by 10 s at Ω; "
          f"{n_runs} runs, {undecided} of them undecided).  Error bars: the 95 % interval [n_c_low, n_c_high] "
          "(Wilson, undecided runs widening it).  Grey: the paper's points with their one-particle bars.\n\n"
          "![Fig. 6b](figures/fig6b.png)")
    s.add(table(["μ", "μ_w", "paper N_c (bar)", "impulsive N_c", "95 % interval", "quasi-static N_c",
                 "95 % interval", "rate reached (rad/s²)", "co-rotation at 3 s, impulsive", "impulsive − paper",
                 "quasi-static − paper"], rows))
    s.add("Median |N_c − paper| for μ_w ≥ 0.5 (the paper's plateau), by protocol:")
    s.add(table(["protocol", "μ = 0.25", "μ = 0.5", "points"], distance_rows))
    s.add("μ = 0, the paper's analytic curve (eq. n_c) against drumsweep (the impulsive `critical_n` sweep, and "
          "a grid over N = 4…27 with one seed, `configs/paper/fig6b_mu0_grid.yaml`):")
    s.add(table(["μ_w", "eq. n_c", "drumsweep N_c", "centrifugal runs in the N grid", "largest orbit_rate",
                 "smallest spin_rate"], analytic_rows))
    s.add("![N_c, the drive and the criterion](figures/fig6b_criterion.png)")
    quasi_text = (f"The quasi-static rate reached lies between {quasi_rates.min():g} and {quasi_rates.max():g} "
                  f"rad/s²; {still_moving} of {len(quasi)} curves still moved at their slowest rate (their notes say so).  "
                  if len(quasi_rates) else "")
    signed = {name: {mu: float(np.nanmedian(v)) if v else math.nan for mu, v in by_mu.items()}
              for name, by_mu in diffs.items()}

    def closest(mu):
        return min((name for name in frames if math.isfinite(distance[name][mu])), key=lambda n: distance[n][mu])

    s.add(
        "drumsweep reproduces the shape for μ > 0 under both protocols: N_c falls steeply with μ_w at low wall "
        "friction and levels off.  The levels depend on the drive.  Switched on at Ω, drumsweep's plateaus "
        f"(median N_c for μ_w ≥ 0.5) are {plateau(summary, 0.25):.0f} for μ = 0.25 and {plateau(summary, 0.5):.0f} "
        f"for μ = 0.5; spun up quasi-statically, {plateau(quasi, 0.25):.0f} and {plateau(quasi, 0.5):.0f}; the "
        f"paper's are {plateau_paper(0.25):.0f} and {plateau_paper(0.5):.0f}.  Against the paper's plateau points "
        f"the impulsive N_c lies {signed['impulsive'][0.25]:+.1f} and {signed['impulsive'][0.5]:+.1f} off (median, "
        f"μ = 0.25 and 0.5), the quasi-static {signed['quasi_static'][0.25]:+.1f} and "
        f"{signed['quasi_static'][0.5]:+.1f}; the closest reading is {closest(0.25)} at μ = 0.25 and "
        f"{closest(0.5)} at μ = 0.5.  " + quasi_text
        + f"The 95 % intervals are at most {widths.max():.0f} wide (median {widths.median():.0f}).\n\n"
        "What the paper says of its start.  For one particle it states it: \"a particle initially at rest\", "
        "\"starting initially at (φ, φ̇) = (0, 0)\" in a drum turning at Ω, which is the impulsive protocol.  For "
        "N particles it does not: Fig. 7a's five particles \"initially form two layers\", and nothing says "
        "whether the drum was spun up.  Its eq. n_c pictures the particles as one block resting at "
        "⟨φ⟩ = arctan μ_w, a quasi-static state.  What the runs show: the run length does not move the ring's "
        "N_c (it stays put from 10 s to 100 s, [thresholds.md](thresholds.md#n_c-against-the-run-length)), the "
        "drive does: a pile met by the drum at full speed is "
        "thrown up past the side of the drum in its first swing and forms a ring there, while a pile spun up "
        "slowly stays at the bottom up to a larger N "
        "([thresholds.md](thresholds.md#the-threshold-and-the-drive), where LAMMPS on a shared placement "
        "agrees).  A co-rotation criterion observed for 3 s after an impulsive start "
        "(`configs/paper/fig6b_corotation.yaml`, dashed) also lands near the paper's values "
        f"(median |N_c − paper| {distance['co-rotation at 3 s'][0.25]:.1f} and "
        f"{distance['co-rotation at 3 s'][0.5]:.1f}), but its N_c keeps falling with the run length and the "
        "paper's own words describe the ring (\"all particles will form a single ring again but make full "
        "overturns\").  k_n, γ_s and e_n between particles, which the paper does not give, remain a difference "
        "the runs cannot settle.\n\n"
        "For μ = 0 the difference is qualitative: rotating frictionless spheres never go centrifugal in "
        "drumsweep, at any N.  Nothing couples their spins, and a sphere rolling on the wall needs no "
        "tangential force, so the wall cannot drag the pile up: the particles stay near the bottom, orbit_rate "
        "≈ 0, spinning at several times Ω.  Eq. n_c assumes a block of particles resting at ⟨φ⟩ = arctan μ_w, "
        "which is what non-rotating (or rotation-frustrated) particles do; the paper shows no μ = 0 "
        "simulation, only the formula.")
    return s


# --------------------------------------------------------------------------------------
# The report
# --------------------------------------------------------------------------------------
def disk_usage(root: Path) -> tuple[int, int, int]:
    """(bytes on disk, apparent bytes, files) under ``root``."""
    on_disk = apparent = files = 0
    for dirpath, _, names in os.walk(root):
        for name in names:
            st = os.lstat(os.path.join(dirpath, name))
            on_disk += st.st_blocks * 512
            apparent += st.st_size
            files += 1
    return on_disk, apparent, files


def parameters_section(out: Path) -> str:
    one = load_sweep(out / "fig1b").record.get("resolved_scene") or {}
    many = load_sweep(out / "fig6b").record.get("resolved_scene") or {}
    c1, cn = one.get("contact", {}), many.get("contact", {})
    t1, tn = one.get("time", {}), many.get("time", {})
    crit = many.get("outcome", {})
    rows = [
        ["D, d", "D = 10 cm, d = 1 cm (section 5 only)", "D = 0.10 m, d = 0.01 m for every figure"],
        ["particle", "spheres in 2D; one glued-sphere particle in sections 2–4 (size not given)",
         "spheres (m = ρ 4/3 π r³, I = 2/5 m r²), ρ = 2500 kg/m³; non-rotating for Figs. 1–4"],
        ["k_n", "not given", f"{c1.get('stiffness', float('nan')):g} N/m"],
        ["e_n", "0.9", f"{c1.get('restitution', float('nan')):g}"],
        ["γ_s", "\"high enough that mostly the Coulomb law applies\"",
         f"{c1.get('tangential_damping', float('nan')):.3g} N s/m (one particle), "
         f"{cn.get('tangential_damping', float('nan')):.3g} N s/m (rotating), = 5 m_t / t_c"],
        ["time step", "not given", f"dt = t_c/50: {t1.get('dt', float('nan')):.3g} s (one particle), "
                                   f"{tn.get('dt', float('nan')):.3g} s (pairs)"],
        ["wall speed", "not stated (sticking at φ̇ = Ω in Fig. 4)", "Ω·D/2 at the wall surface (contact-point velocities)"],
        ["start", "one particle at rest at φ = 0; N particles: not described",
         "one particle at rest at φ = 0; N placed from the seed, settled 0.5 s with the drum at rest, "
         "then the drum starts impulsively"],
        ["centrifugal", "\"overturns\", \"touches the wall all the time\"",
         f"every particle within {crit.get('wall_gap_tolerance', float('nan')):g} m of the wall and advancing "
         f"≥ {crit.get('min_orbit_rate', float('nan')):g} × the drum over {crit.get('window_revolutions', float('nan')):g} "
         "drum revolutions"],
    ]
    return ("## What the paper leaves open, and what drumsweep used\n\n"
            + table(["", "paper", "drumsweep"], rows))


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("out/paper"), help="folder holding the paper sweeps")
    parser.add_argument("--doc", type=Path, default=Path("docs/paper-comparison.md"))
    parser.add_argument("--figures", type=Path, default=Path("docs/figures"))
    parser.add_argument("--wall-time", type=float, default=None,
                        help="wall time [s] of the runs and plots before this script (from reproduce_paper.sh)")
    parser.add_argument("--jobs", type=int, default=2, help="-j the sweeps ran with")
    parser.add_argument("--timings", type=Path, default=None, help="TSV of 'step seconds' lines from the shell script")
    args = parser.parse_args(argv)
    began = time.perf_counter()
    args.figures.mkdir(parents=True, exist_ok=True)
    notes: dict = {}
    with paper_style():
        sections = [f(args.out, args.figures, notes) for f in (fig1b, fig2a, fig2b, fig3a, fig3a_protocols, fig3a_shear, fig3b, fig4,
                                                                  fig5, fig6a, fig6b, contact_laws,
                                                                  calibration_fig3a, calibration_fig6b)]
        sections = [section for section in sections if section is not None]
    own = time.perf_counter() - began
    on_disk, apparent, files = disk_usage(args.out)
    total = (args.wall_time or 0.0) + own
    steps = []
    if args.timings and args.timings.is_file():
        for line in args.timings.read_text().splitlines():
            name, _, seconds = line.partition("\t")
            if seconds:
                steps.append([name, f"{float(seconds):.1f}"])
    steps.append(["scripts/paper_comparison.py (this report and docs/figures)", f"{own:.1f}"])
    today = datetime.date.today().isoformat()
    ours_b, third_min, third_max, third_p_min, third_p_max, *_ = notes["fig3a"]
    late, late_p = notes["fig6a"]
    ours1, paper1, focus = notes["fig1b"]
    head = f"""# drumsweep against Ristow (1998)

Generated by `scripts/reproduce_paper.sh` (which ends with `scripts/paper_comparison.py`) on {today},
drumsweep {package_version()}, commit {git_commit() or 'unknown'}, Python {platform.python_version()}, {os.cpu_count()} cores,
sweeps run with `-j {args.jobs}`.  Do not edit by hand: rerun the script.

- **Wall time** of `scripts/reproduce_paper.sh`: **{total:.0f} s** ({total / 60:.1f} min) for every config of
  `configs/paper/`, `drumsweep plot` of each output folder and this report.
- **Disk**: the outputs in `{args.out}` take **{on_disk / 1e6:.0f} MB** on disk ({apparent / 1e6:.0f} MB of data in
  {files} files; per folder below).

"Paper" values are digitised from the LaTeX source of the paper: its figures are picture
environments whose coordinates map linearly onto the axes, calibrated on two labelled ticks per
axis (`scripts/paper_comparison.py`, section "Paper data"); the reading error is about one
picture unit, i.e. 0.1 deg in Fig. 1b, 0.3 deg in Fig. 2a, 0.03 deg in Fig. 2b, 0.1 rad/s in
Fig. 3a and 0.04 particles in Fig. 6b.  The paper writes drum speeds in "Hz" and means rad/s; so
does this page (rad/s throughout).  Grey in the figures is the paper, colour is drumsweep.

## Highlights

| figure | quantity | paper | drumsweep |
|---|---|---|---|
| 1b | ⟨φ⟩, min, max (deg) | {paper1['mean_deg']:.1f}, {paper1['min_deg']:.1f}, {paper1['max_deg']:.1f} | {ours1['mean_deg']:.1f}, {ours1['min_deg']:.1f}, {ours1['max_deg']:.1f} |
| 1b | oscillation ω (rad/s) | 16.5 (text), {paper1['omega_rad_s']:.1f} (curve) | {ours1['omega_rad_s']:.2f} (eq. focus for R = 4.5 cm: {focus:.2f}) |
| 2a | Δφ − eq. one_part3, μ_w ≤ 0.6 | "perfect" | ≤ {notes['fig2a_worst']:.2g} deg |
| 2b | ⟨φ⟩ plateau at high Ω (deg) | {notes['fig2b'][1]:.1f} | {notes['fig2b'][0]:.1f} |
| 3a | I/II and II/III boundaries (μ_w) | {float(FIG3A_MU(FIG3A_BOUNDARIES['I/II'])):.3f}, {float(FIG3A_MU(FIG3A_BOUNDARIES['II/III'])):.3f} | {ours_b['I/II']:.3f}, {ours_b['II/III']:.3f} |
| 3a | Ω_c in regime III (rad/s) | {third_p_min:.1f}–{third_p_max:.1f} | {third_min:.1f}–{third_max:.1f} |
| 3b | centrifugal from (s) | > 1.7 | {notes['fig3b']:.2f} |
| 5 | centrifugal for N = 5, 15, 20 | no, no, yes | {notes['fig5']} |
| 6a | late ⟨φ⟩ mean (deg) | {late_p['mean_deg']:.1f} | {late['mean_deg']:.1f} |
| 6b | median N_c − paper for μ_w ≥ 0.5, μ = 0.25 / 0.5: impulsive | – | {notes['fig6b'][0.25]:+.1f} / {notes['fig6b'][0.5]:+.1f} |
| 6b | the same, quasi-static | – | {notes['fig6b_quasi'][0.25]:+.1f} / {notes['fig6b_quasi'][0.5]:+.1f} |

"""
    folders = []
    for sub in sorted(p for p in args.out.iterdir() if p.is_dir()):
        used, _, n_files = disk_usage(sub)
        folders.append([f"`{sub.name}`", f"{used / 1e6:.1f}", str(n_files)])
    timing = ("## Timing and disk use of the reproduction\n\n" + table(["step", "wall time (s)"], steps) + "\n"
              + table(["output folder", "MB on disk", "files"], folders))
    text = head + "\n".join(s.markdown() for s in sections) + "\n" + parameters_section(args.out) + "\n" + timing
    args.doc.parent.mkdir(parents=True, exist_ok=True)
    args.doc.write_text(text)
    mine = [p for p in args.figures.iterdir() if p.name.startswith("fig")]
    print(f"paper_comparison: wrote {args.doc} and {len(mine)} figures in {args.figures} "
          f"({own:.1f} s); reproduction total {total:.0f} s, outputs {on_disk / 1e6:.0f} MB")
    return 0


if __name__ == "__main__":
    sys.exit(main())
