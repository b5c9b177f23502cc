# Calibration example: recover mu_w from mean angles that drumsweep itself made with mu_w = 0.52
# (configs/calibrate_synthetic_target.csv, from `python scripts/calibration_study.py targets`).
# The scene says 0.4; the fit searches [0.3, 0.7].  About 10 s on 2 cores:
#   drumsweep calibrate configs/calibrate_synthetic.yaml -o out/calibrate_synthetic
#   drumsweep summary out/calibrate_synthetic
name: calibrate-synthetic
scene:
  drum:      {diameter: 0.10}
  particles: {count: 1, diameter: 0.01, density: 2500.0, rotating: false}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.4}
  time:      {end: 3.0, steps_per_contact: 50, sample_interval: 1.0e-3}
output:
  trajectory: false          # evaluations need only the outcomes
calibrate:
  target: calibrate_synthetic_target.csv   # columns drum.omega, mean_phi_deg
  observe: mean_phi_deg
  parameters:
    contact.wall_friction: {min: 0.3, max: 0.7}
  max_evaluations: 40
