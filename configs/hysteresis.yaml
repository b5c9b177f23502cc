# Ramp thresholds of one non-rotating particle: for each mu_w and ramp rate one run whose drum
# starts at omega.max (an impulsive start from rest: the particle goes centrifugal at once),
# ramps down to omega.min and back up.  summary.csv: omega_down (the loss on the way down),
# omega_up (a new onset on the way up; none for slow ramps) and the contact-over-the-top bound.
#   drumsweep run configs/hysteresis.yaml -o out/hysteresis && drumsweep plot out/hysteresis
name: hysteresis
scene:
  drum:      {diameter: 0.10}
  particles: {count: 1, diameter: 0.01, density: 2500.0, rotating: false}
  contact:   {stiffness: 1.0e4, restitution: 0.9, friction: 0.0}
  time:      {steps_per_contact: 50, sample_interval: 1.0e-3}
sweep:
  kind: hysteresis
  wall_friction: [0.9, 1.0]
  omega: {min: 10.0, max: 20.0, rate: [1.0, 0.5], order: down_up}   # rate [rad/s^2]
output:
  trajectory_interval: 0.02
