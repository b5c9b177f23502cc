# Smoke test: a small real critical_omega sweep (CI and the README's first command).
# Three wall frictions, one non-rotating particle each, Omega from 5 to 40 rad/s.
# Finishes in a few seconds on 2 cores:  drumsweep run configs/smoke.yaml -o out/smoke
name: smoke-critical-omega
scene:
  drum:      {diameter: 0.10}
  particles: {diameter: 0.01, density: 2500.0}
  contact:   {stiffness: 1.0e4, restitution: 0.9}
  time:      {end: 5.0, steps_per_contact: 50, sample_interval: 1.0e-3}
sweep:
  kind: critical_omega
  wall_friction: [0.5, 0.9, 1.0]     # expected regimes: I, III, III
  omega: {min: 5.0, max: 40.0, tolerance: 1.0, coarse_points: 8}   # [rad/s]
