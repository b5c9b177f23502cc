# Paper Fig. 3a under another contact law: the same critical_omega search (41 mu_w in
# [0.6, 1.0], coarse scan of 16 Omega in [5, 80] rad/s, bisection to 0.25 rad/s, 10 s runs)
# with the Cundall-Strack tangential spring (k_t = 2/7 k_n, static = dynamic friction).
# Compared with the paper's law in docs/paper-comparison.md, section "Contact laws".
#   drumsweep run configs/paper/fig3a_spring.yaml -o out/paper/fig3a_spring
name: fig3a-spring
scene:
  drum:      {diameter: 0.10, omega: 20.0}
  particles: {count: 1, diameter: 0.01, density: 2500.0, rotating: false}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.47, friction: 0.0, tangential: spring}
  time:      {end: 10.0, steps_per_contact: 50, sample_interval: 1.0e-3}
sweep:
  kind: critical_omega
  wall_friction: {start: 0.6, stop: 1.0, num: 41}
  omega: {min: 5.0, max: 80.0, tolerance: 0.25, coarse_points: 16}   # [rad/s]
output:
  trajectory: false
