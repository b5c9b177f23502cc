# A bed on a slow ramp up from rest: configs/beds/critical_omega_fill.yaml's bed (D/d = 20,
# rotating spheres, mu 0.5, mu_w 0.9), Omega from 0 to 30 rad/s at 1 rad/s^2.  The run records
# its riding series (docs/beds.md, "Riding on a ramp") and omega_riding_up_rad_s, the onset;
#   python scripts/bed_ramps.py   runs it over fills and seeds, with ramp_down.yaml.
name: beds-ramp-up
scene:
  drum:      {diameter: 0.2, omega: 30.0, spin_up_time: 30.0}
  particles: {fill: 0.4, diameter: 0.01, density: 2500.0, rotating: true}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.9, friction: 0.5}
  time:      {end: 30.0, sample_interval: 0.01, settle_time: 0.5}
  outcome:   {max_end_factor: 1.0}
output: {trajectory: false}
