"""Calibration: fit scene parameters so that drumsweep's runs reproduce target data.

``drumsweep calibrate CONFIG`` reads the config's ``calibrate:`` block (``config.Calibrate``)
and a target table, and searches the parameters that minimise the loss

    L(p) = sum_i w_i (s_i(p) - y_i)^2

over the target's rows i: y_i the observed value, s_i(p) the value the runs give with the
candidate parameters p, w_i = 1 / sigma_i^2 from an ``uncertainty`` column (or that column
itself if it is named ``weight``; 1 without one).  A point whose run failed, ended
undecided, or gives no value (e.g. no oscillation to measure, Omega_c beyond omega.max)
counts with the residual ``missing_residual`` (default 10 standard deviations of the
observed values), so a candidate cannot improve its loss by losing points and a fit that
loses none is always preferred.

Contract.  This module plans and bookkeeps; runs go through ``sweep.execute`` (the same
workers, pools and Dask as ``drumsweep run``), one sweep per evaluation into
``OUTDIR/evaluations/<NNNN>/``:

* an outcome column of results.csv (``observe: mean_phi_deg``): a grid sweep over the
  target's key columns (the product of their distinct values; no sweep block in the config,
  and without key columns the one scene), the value read from that point's row;
* ``observe: omega_c`` / ``n_c``: the config's critical_omega / critical_n sweep with its
  ``wall_friction`` (and ``friction``) values replaced by the target's, the value read from
  summary.csv.

The search (``optimiser.minimise``) works in coordinates scaled to [0, 1] per parameter:
``bounded`` (Brent's bounded minimiser, ``scipy.optimize.minimize_scalar``) for one
continuous parameter; for several ``differential_evolution+nelder-mead``: seeded
differential evolution for half the budget, then Nelder-Mead with bounds from its best point
(``auto`` picks these two); or ``nelder-mead``, ``powell`` (with bounds) or
``differential_evolution`` alone.  Each
combination of categorical ``choices`` is fitted on its own and the best kept.  Candidates
are rounded to 12 significant digits, every distinct candidate is one evaluation, and the
search stops after ``max_evaluations`` of them (per combination) or when the candidates
agree within ``tolerance`` of each range.

Resume: every evaluation is a row of ``calibration.csv`` (rewritten atomically after each);
a rerun replays the deterministic search and takes the loss of every candidate it finds
there instead of running it, so it continues where it stopped and ends where an
uninterrupted run would.  Inside an evaluation, finished runs are reused by run id.

Uncertainty (:func:`gauss_newton`): at the optimum, the Jacobian J of the residuals by
central differences (step ``step`` x range; one-sided at a bound) gives the covariance
C = (J^T W J)^-1, scaled by s^2 = L / (n - p) when the weights are not absolute (no sigma
column).  These 2 evaluations per continuous parameter are rows of calibration.csv too.

Output folder (``OUTDIR``)::

    calibration.yaml   the record: config, target, method, best parameters, their
                       standard errors and correlations, loss, per-point residuals
    calibration.csv    one row per evaluation: evaluation, purpose, parameters, loss,
                       points_missing, wall_time_s
    fit.csv            per target point: keys, observed, weight, simulated, residual
    target.csv         a copy of the target table
    best.yaml          the config with the best parameters filled in and the sweep of the
                       target's points (``drumsweep run best.yaml`` reruns the best fit)
    evaluations/NNNN/  the sweep folder of each evaluation
    figures/           calibration_fit and calibration_loss (``drumsweep plot OUTDIR``)
"""
from .driver import CalibrationResult, Evaluation, evaluation_config, loss_of, missing_residual, run_calibration
from .optimiser import Bounds, gauss_newton, minimise
from .results import (
                      BEST,
                      FIT,
                      RECORD,
                      TABLE,
                      TARGET_COPY,
                      CalibrationData,
                      calibration_summary_text,
                      evaluation_folder,
                      is_calibration_folder,
                      load_calibration,
)
from .target import Target, load_target

__all__ = ["BEST", "FIT", "RECORD", "TABLE", "TARGET_COPY", "Bounds", "CalibrationData", "CalibrationResult",
           "Evaluation", "Target", "calibration_summary_text", "evaluation_config", "evaluation_folder", "gauss_newton",
           "is_calibration_folder", "load_calibration", "load_target", "loss_of", "minimise", "missing_residual",
           "run_calibration"]
