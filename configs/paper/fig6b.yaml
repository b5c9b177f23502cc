# Paper Fig. 6b: critical particle number N_c(mu_w) of N rotating particles at
# Omega = 50 rad/s, D/d = 10, for particle friction mu = 0, 0.25, 0.5; five placement seeds
# per N, N_c = smallest N for which at least half of the decided runs end centrifugal, with
# its 95 % interval [n_c_low, n_c_high].  Default criterion (the ring: every particle on the
# wall making full overturns, held 4 revolutions) and the default run length of 10 s, where
# N_c no longer moves with the run length (docs/thresholds.md).  Two drive protocols side by
# side: the drum switched on at Omega (impulsive) and spun up from rest slowly enough that N_c
# stops moving (quasi_static).  Analytic for mu = 0 (eq. n_c): N_c > (D/d)(pi/2 - arctan mu_w) + 1/2.
#   drumsweep run configs/paper/fig6b.yaml -o out/fig6b && drumsweep plot out/fig6b
name: fig6b
scene:
  drum:      {diameter: 0.10, omega: 50.0}
  particles: {count: 10, diameter: 0.01, density: 2500.0, rotating: true}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.5, friction: 0.0}
  time:      {end: 10.0, steps_per_contact: 50, sample_interval: 1.0e-3}
sweep:
  kind: critical_n
  wall_friction: {start: 0.2, stop: 0.7, num: 21}
  friction: [0.0, 0.25, 0.5]
  count: {min: 2, max: 28}
  seeds: [1, 2, 3, 4, 5]
  protocols: [impulsive, quasi_static]
output:
  trajectory: false
