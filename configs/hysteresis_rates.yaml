# The ramp rates of scripts/hysteresis_convergence.py as a sweep, outcomes only (one
# non-rotating particle, impulsive start at omega.max, down to omega.min and back up):
#   drumsweep run configs/hysteresis_rates.yaml -o out/hysteresis_rates && drumsweep plot out/hysteresis_rates
# Its hysteresis_thresholds figure is docs/figures/hysteresis_thresholds.png.
name: hysteresis-rates
scene:
  drum:      {diameter: 0.10}
  particles: {count: 1, diameter: 0.01, density: 2500.0, rotating: false}
  contact:   {stiffness: 1.0e4, restitution: 0.9, friction: 0.0}
  time:      {steps_per_contact: 50, sample_interval: 1.0e-3}
sweep:
  kind: hysteresis
  wall_friction: [0.9, 1.0]
  omega: {min: 10.0, max: 20.0, rate: [4.0, 2.0, 1.0, 0.5, 0.25, 0.125], order: down_up}   # rate [rad/s^2]
output:
  trajectory: false
