# One bed, no sweep: D/d = 80, fill 0.4 (N = 2202 rotating spheres of 1 cm), mu = mu_w = 0.5, Froude 0.03
# (Omega = 0.858 rad/s: a rolling bed).  The scene of scripts/bench_scaling.py's comparison with LAMMPS
# and of its threads: drumsweep run configs/beds/bed_d80.yaml -j 2 (docs/scaling.md).
name: bed-d80
scene:
  drum:      {diameter: 0.8, omega: 0.8578}
  particles: {fill: 0.4, diameter: 0.01, density: 2500.0, rotating: true}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.5, friction: 0.5}
  time:      {end: 1.0, sample_interval: 0.01, settle_time: 0.5}
  outcome:   {max_end_factor: 1.0}
