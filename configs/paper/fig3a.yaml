# Paper Fig. 3a: Omega_c(mu_w) of one non-rotating particle started at rest, the regime map
# I / II / III, under four drive protocols: the drum at Omega from t = 0 (impulsive, the paper's),
# spun up from rest at 10 rad/s^2 (spin_up), turned at 80 rad/s first and ramped down at 10
# rad/s^2 (spin_down), and spun up ever more slowly until Omega_c stops moving (quasi_static).
# 41 wall frictions in [0.6, 1.0]; per mu_w a coarse scan of 16 Omega in [5, 80] rad/s, then
# bisection of the lowest centrifugal bracket to 0.25 rad/s; 10 s per run (runs stop early
# once centrifugal or periodic).  Paper: I for mu_w < ~0.65, II for
# 0.65-0.71, III above with Omega_c ~ 15-16 rad/s.
#   drumsweep run configs/paper/fig3a.yaml && drumsweep plot out/fig3a
name: fig3a
scene:
  drum:      {diameter: 0.10, omega: 20.0}
  particles: {count: 1, diameter: 0.01, density: 2500.0, rotating: false}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.47, friction: 0.0}
  time:      {end: 10.0, steps_per_contact: 50, sample_interval: 1.0e-3}
sweep:
  kind: critical_omega
  wall_friction: {start: 0.6, stop: 1.0, num: 41}
  omega: {min: 5.0, max: 80.0, tolerance: 0.25, coarse_points: 16}   # [rad/s]
  protocols: [impulsive, spin_up, spin_down, quasi_static]
output:
  trajectory: true
  trajectory_interval: 0.02          # [s] coarse: enough for the per-run figures, small on disk
