# Paper Fig. 4 at mu_w = 0.47 (the mu_w of Figs. 1b and 2b; fig4.yaml uses the 0.6 the
# paper's figure shows): phase space of one non-rotating particle started at rest,
# Omega = 1, 2, 5, 11, 20 rad/s.
#   drumsweep run configs/paper/fig4_mu0.47.yaml && drumsweep plot out/fig4-mu0.47
name: fig4-mu0.47
scene:
  drum:      {diameter: 0.10, omega: 1.0}
  particles: {count: 1, diameter: 0.01, density: 2500.0, rotating: false}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.47, friction: 0.0}
  time:      {end: 1.5, steps_per_contact: 50, sample_interval: 1.0e-3}
  outcome:   {early_stop: false}
sweep:
  kind: grid
  drum.omega: [1.0, 2.0, 5.0, 11.0, 20.0]
output:
  trajectory: true
  trajectory_interval: 1.0e-3        # every sample: the phase-space loops need it
