# One big bed, no sweep: D/d = 242, fill 0.4 (N = 20146 rotating spheres of 1 cm), mu = mu_w = 0.5,
# Froude 0.03 (Omega = 0.493 rad/s), 1 s.  scripts/bench_scaling.py times it and reads its peak memory
# (docs/scaling.md): drumsweep run configs/beds/bed_20000.yaml -j 2
name: bed-20000
scene:
  drum:      {diameter: 2.42, omega: 0.4932}
  particles: {fill: 0.4, diameter: 0.01, density: 2500.0, rotating: true}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.5, friction: 0.5}
  time:      {end: 1.0, sample_interval: 0.01, settle_time: 0.5}
  outcome:   {max_end_factor: 1.0}
