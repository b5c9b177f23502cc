# Paper Fig. 5: N = 5, 15, 20 rotating particles at Omega = 50 rad/s, mu = 0.75, mu_w = 0.35:
# one line at the bottom (N = 5), two layers (N = 15), the centrifugal ring (N = 20).
# The particles are placed from the seed and settled with the drum at rest (the paper does
# not say how it started its runs).  `drumsweep plot` draws the three drums at the end.
#   drumsweep run configs/paper/fig5.yaml && drumsweep plot out/fig5
name: fig5
scene:
  drum:      {diameter: 0.10, omega: 50.0}
  particles: {count: 5, diameter: 0.01, density: 2500.0, rotating: true}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.35, friction: 0.75}
  time:      {end: 3.0, steps_per_contact: 50, sample_interval: 1.0e-3}
  outcome:   {early_stop: false}
  seed: 1
sweep:
  kind: grid
  particles.count: [5, 15, 20]
output:
  trajectory: true
  trajectory_interval: 5.0e-3
