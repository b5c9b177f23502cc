# Fit the paper's Fig. 6b (N_c over mu_w, mu = 0.25) at the paper's observation time: runs of
# 3 s, the span of its Fig. 6a, with no extension (the state at 3 s).  The paper defines its
# criterion only in words ("all particles will form a single ring again but make full
# overturns"), so the fitted parameter is the criterion's orbit-rate threshold
# outcome.min_orbit_rate: the fraction of the drum's rate every particle must advance at
# (0.5: a ring on the wall, the default; 0.9: riding with the wall).  The scene is that of
# configs/paper/fig6b_corotation.yaml; 7 of the paper's 20 points (calibrate_fig6b_target.csv,
# written by `python scripts/calibration_study.py targets`), seeds 1-5.  A point whose N_c lies
# beyond count.max = 28 counts 15 particles off (28 less the target's median, 14), not the
# default 10 standard deviations, which would make the loss count missing points only.
# About 5 min:
#   drumsweep calibrate configs/paper/calibrate_fig6b.yaml -o out/paper/calibrate_fig6b
name: calibrate-fig6b
scene:
  drum:      {diameter: 0.10, omega: 50.0}
  particles: {count: 10, diameter: 0.01, density: 2500.0, rotating: true}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.5, friction: 0.25}
  time:      {end: 3.0, steps_per_contact: 50, sample_interval: 1.0e-3}
  outcome:   {min_orbit_rate: 0.9, max_end_factor: 1.0}   # no extension: the state at 3 s
sweep:
  kind: critical_n
  wall_friction: [0.5]               # replaced by the target's
  friction: [0.25]
  count: {min: 2, max: 28}
  seeds: [1, 2, 3, 4, 5]
output:
  trajectory: false
calibrate:
  target: calibrate_fig6b_target.csv     # columns wall_friction, friction, n_c
  observe: n_c
  parameters:
    outcome.min_orbit_rate: {min: 0.5, max: 0.95}
  missing_residual: 15.0
  max_evaluations: 12
