# N_c of rotating particles at Omega = 50 rad/s, D/d = 10, mu = 0.25, eight seeds, by drive protocol:
# the drum switched on at Omega (impulsive), spun up from rest over 5 s (spin_up at 10 rad/s^2),
# and quasi-statically (spin_up at 20 rad/s^2 halved until two rates agree).  15 s of observation
# after each ramp.  docs/thresholds.md quotes its summary.
#   drumsweep run configs/protocols/critical_n_mu0.25.yaml -o out/protocols_nc && drumsweep plot out/protocols_nc
name: critical-n-protocols
scene:
  drum:      {diameter: 0.10, omega: 50.0}
  particles: {count: 10, diameter: 0.01, density: 2500.0, rotating: true}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.5, friction: 0.25}
  time:      {end: 15.0, steps_per_contact: 50, sample_interval: 1.0e-3}
sweep:
  kind: critical_n
  wall_friction: [0.3, 0.5]
  friction: [0.25]
  count: {min: 2, max: 28}
  seeds: [1, 2, 3, 4, 5, 6, 7, 8]
  protocols: [impulsive, spin_up, quasi_static]
output:
  trajectory: false
