# Sensitivity of N_c to the centrifugal criterion (SPEC section 3): fig6b.yaml with
# min_orbit_rate 0.5 instead of the default 0.9, i.e. a ring that stays on the wall and
# advances at least half as fast as the drum counts as centrifugal (it may roll and lag).
#   drumsweep run configs/paper/fig6b_orbit_rate.yaml && drumsweep plot out/fig6b-orbit-rate-0.5
name: fig6b-orbit-rate-0.5
scene:
  drum:      {diameter: 0.10, omega: 50.0}
  particles: {count: 10, diameter: 0.01, density: 2500.0, rotating: true}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.5, friction: 0.0}
  time:      {end: 3.0, steps_per_contact: 50, sample_interval: 1.0e-3}
  outcome:   {min_orbit_rate: 0.5}   # default 0.9: every particle advances >= 0.9 x the drum
sweep:
  kind: critical_n
  wall_friction: {start: 0.2, stop: 0.7, num: 21}
  friction: [0.0, 0.25, 0.5]
  count: {min: 2, max: 28}
  seeds: [1, 2, 3, 4, 5]
output:
  trajectory: false
