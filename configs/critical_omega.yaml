# Omega_c(mu_w) of one non-rotating particle started at rest (paper Fig. 3a),
# the benchmark sweep of scripts/bench_sweep.py: 41 wall frictions in [0.6, 1.0],
# coarse scan of 16 Omega values in [5, 80] rad/s, then bisection to 0.25 rad/s
# (at most 41 x (16 + 5) = 861 runs).
# No trajectories: the regime map needs the outcomes only, which go to one runs.jsonl instead of
# 831 H5MD files (encoding one costs several times this sweep's ~5 ms kernels; per-run
# figures: configs/paper/fig3a.yaml stores trajectories).
#   drumsweep run configs/critical_omega.yaml -o out/critical_omega
name: fig3a-critical-omega
scene:
  drum:      {diameter: 0.10, omega: 20.0}
  particles: {count: 1, diameter: 0.01, density: 2500.0, rotating: false}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.47, friction: 0.0}
  time:      {end: 10.0, steps_per_contact: 50, sample_interval: 1.0e-3}
sweep:
  kind: critical_omega
  wall_friction: {start: 0.6, stop: 1.0, num: 41}
  omega: {min: 5.0, max: 80.0, tolerance: 0.25, coarse_points: 16}   # [rad/s]
output:
  trajectory: false
