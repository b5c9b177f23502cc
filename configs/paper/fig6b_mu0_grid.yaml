# Check of fig6b's mu = 0 curve at every N, not only at the N = 28 that the critical_n
# bisection probes first: N rotating frictionless (mu = 0) particles, Omega = 50 rad/s,
# one seed, a grid over N and mu_w.  Frictionless rotating spheres roll on the wall (rolling
# needs no tangential force), so they stay near the bottom (orbit_rate ~ 0, spin_rate >> 1)
# instead of forming the block at arctan mu_w that eq. n_c assumes.
#   drumsweep run configs/paper/fig6b_mu0_grid.yaml && drumsweep plot out/fig6b-mu0-grid
name: fig6b-mu0-grid
scene:
  drum:      {diameter: 0.10, omega: 50.0}
  particles: {count: 10, diameter: 0.01, density: 2500.0, rotating: true}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.5, friction: 0.0}
  time:      {end: 3.0, steps_per_contact: 50, sample_interval: 1.0e-3}
  seed: 1
sweep:
  kind: grid
  contact.wall_friction: [0.3, 0.5, 0.7]
  particles.count: [4, 8, 12, 16, 20, 24, 27]
output:
  trajectory: false
