# The paper's Fig. 2b: fit mu_w to the experimental mean angles (filled circles, digitised from
# the figure's picture coordinates by `python scripts/calibration_study.py targets`).  The scene
# is that of configs/paper/fig2b.yaml (one non-rotating particle, 6 s runs).  About 30 s:
#   drumsweep calibrate configs/calibrate_fig2b.yaml -o out/calibrate_fig2b
name: calibrate-fig2b
scene:
  drum:      {diameter: 0.10}
  particles: {count: 1, diameter: 0.01, density: 2500.0, rotating: false}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.47, friction: 0.0}
  time:      {end: 6.0, steps_per_contact: 50, sample_interval: 1.0e-3}
output:
  trajectory: false
calibrate:
  target: calibrate_fig2b_target.csv       # columns drum.omega [rad/s], mean_phi_deg [deg]
  observe: mean_phi_deg
  parameters:
    contact.wall_friction: {min: 0.3, max: 0.7}
  max_evaluations: 30
