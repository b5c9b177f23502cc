# Fit the paper's Fig. 3a simulation points (Omega_c over mu_w, regimes II and III at once;
# regime I begins where Omega_c diverges) over gamma_s, e_n, the tangential law and where the
# wall speed is taken.  The scene is that of configs/paper/fig3a.yaml (one non-rotating
# particle from rest, 10 s runs); the critical_omega search is coarser (12 coarse points,
# 0.5 rad/s) to keep an evaluation near 3 s on 2 cores.  The target
# (calibrate_fig3a_target.csv, written by `python scripts/calibration_study.py targets`) gives
# each point a standard deviation of 10 % of its Omega_c.  About 10 min:
#   drumsweep calibrate configs/paper/calibrate_fig3a.yaml -o out/paper/calibrate_fig3a
name: calibrate-fig3a
scene:
  drum:      {diameter: 0.10, omega: 20.0}
  particles: {count: 1, diameter: 0.01, density: 2500.0, rotating: false}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.47, friction: 0.0}
  time:      {end: 10.0, steps_per_contact: 50, sample_interval: 1.0e-3}
sweep:
  kind: critical_omega
  wall_friction: [0.7]               # replaced by the target's wall frictions
  omega: {min: 5.0, max: 80.0, tolerance: 0.5, coarse_points: 12}   # [rad/s]
output:
  trajectory: false
calibrate:
  target: calibrate_fig3a_target.csv     # columns wall_friction, omega_c [rad/s], uncertainty [rad/s]
  observe: omega_c
  uncertainty: uncertainty
  parameters:
    contact.tangential_damping: {min: 0.05, max: 6.0}   # [N s/m]; the default resolves to 5.7
    contact.restitution: {min: 0.3, max: 0.99}
    contact.tangential: {choices: [viscous, spring]}
    contact.wall_speed_at: {choices: [contact, centre]}
  max_evaluations: 30
