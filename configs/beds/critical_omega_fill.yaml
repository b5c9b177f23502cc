# Whole-bed critical speed over the filling degree: D/d = 20, rotating spheres, mu 0.5, mu_w 0.9.
# python scripts/bed_critical_omega.py runs it and fits Omega_c against (1 - fill) (docs/beds.md).
name: beds-critical-omega-fill
scene:
  drum:      {diameter: 0.2, omega: 10.0}
  particles: {fill: 0.4, diameter: 0.01, density: 2500.0, rotating: true}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.9, friction: 0.5}
  time:      {end: 4.0, sample_interval: 0.01, settle_time: 0.5}
  outcome:   {max_end_factor: 1.0}
sweep:
  kind: critical_omega
  wall_friction: [0.9]
  fill: [0.2, 0.4, 0.6]
  omega: {min: 6.0, max: 22.0, coarse_points: 5, tolerance: 0.5}
output: {trajectory: false}
