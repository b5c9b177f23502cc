# A centrifuged bed on a slow ramp down: configs/beds/ramp_up.yaml's bed held 2 s at 30 rad/s
# (drum.hold_time: every bed of fill 0.2-0.6 centrifuges within it), then Omega from 30 down to
# 5 rad/s at 1 rad/s^2 (a spin-up ramp may run downwards).  The run records its riding series and
# omega_riding_down_rad_s, the loss (docs/beds.md, "Riding on a ramp"; python scripts/bed_ramps.py).
name: beds-ramp-down
scene:
  drum:      {diameter: 0.2, omega: 5.0, omega_start: 30.0, hold_time: 2.0, spin_up_time: 25.0}
  particles: {fill: 0.4, diameter: 0.01, density: 2500.0, rotating: true}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.9, friction: 0.5}
  time:      {end: 27.0, sample_interval: 0.01, settle_time: 0.5}
  outcome:   {max_end_factor: 1.0}
output: {trajectory: false}
