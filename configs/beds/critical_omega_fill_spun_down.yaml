# Where a centrifuged bed falls, over the filling degree: configs/beds/critical_omega_fill.yaml
# with every run started centrifuged (30 rad/s, slowed to its Omega over 3 s, held 3 s) and
# counted centrifugal only when every particle rides with the wall.  Omega_c rises with the fill
# (docs/beds.md, "Critical speed of a bed"):
#   python scripts/bed_critical_omega.py --variant down_all --seeds 15   (its variant down_all)
name: beds-critical-omega-fill-spun-down
scene:
  drum:      {diameter: 0.2, omega: 10.0, omega_start: 30.0, spin_up_time: 3.0}
  particles: {fill: 0.4, diameter: 0.01, density: 2500.0, rotating: true}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.9, friction: 0.5}
  time:      {end: 6.0, sample_interval: 0.01, settle_time: 0.5}
  outcome:   {max_end_factor: 1.0}
sweep:
  kind: critical_omega
  wall_friction: [0.9]
  fill: [0.2, 0.4, 0.6]
  omega: {min: 6.0, max: 26.0, coarse_points: 6, tolerance: 0.5}
  min_centrifuged_fraction: 1.0   # every particle (the form of motion's centrifuging is 0.95 of them)
output: {trajectory: false}
