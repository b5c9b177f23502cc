# Paper Fig. 6b under one contact law, on a reduced grid: N_c(mu_w) of N rotating particles
# at Omega = 50 rad/s, D/d = 10, particle friction mu = 0.25, 6 wall frictions in [0.2, 0.7], N in [2, 20],
# seeds 1-3 at every N and up to 7 where the interval straddles one half; 10 s runs.
# Law: the paper's law (the reference of this reduced grid).
# Compared in docs/paper-comparison.md, section "Contact laws".
#   drumsweep run configs/paper/fig6b_viscous.yaml -o out/paper/fig6b_viscous
name: fig6b-viscous
scene:
  drum:      {diameter: 0.10, omega: 50.0}
  particles: {count: 10, diameter: 0.01, density: 2500.0, rotating: true}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.5, friction: 0.25}
  time:      {end: 10.0, steps_per_contact: 50, sample_interval: 1.0e-3}
sweep:
  kind: critical_n
  wall_friction: {start: 0.2, stop: 0.7, num: 6}
  friction: [0.25]
  count: {min: 2, max: 20}   # below the ring capacity (28): a ring of 28 pushes particles off the wall
  seeds: {start: 3, max: 7}
output:
  trajectory: false
