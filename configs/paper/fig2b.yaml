# Paper Fig. 2b: mean angle <phi> after the transient against the drum speed Omega for one
# non-rotating particle with mu_w = 0.47, started at rest.  Omega values are those of the
# paper's open circles (simulation), 0.5 to 20 rad/s.
#   drumsweep run configs/paper/fig2b.yaml && drumsweep plot out/fig2b --column mean_phi_deg
name: fig2b
scene:
  drum:      {diameter: 0.10, omega: 1.0}
  particles: {count: 1, diameter: 0.01, density: 2500.0, rotating: false}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.47, friction: 0.0}
  time:      {end: 6.0, steps_per_contact: 50, sample_interval: 1.0e-3}
sweep:
  kind: grid
  drum.omega: [0.5, 1.0, 2.0, 3.0, 4.0, 5.0, 5.5, 6.0, 6.5, 7.0, 7.5, 8.0, 10.0, 12.5, 15.0, 17.5, 20.0]
output:
  trajectory: false
