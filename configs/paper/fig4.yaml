# Paper Fig. 4: phase space (phi, dphi/dt) and (phi, dphi/dt / Omega) of one non-rotating
# particle started at rest, for Omega = 1, 2, 5, 11, 20 rad/s.  The caption gives no mu_w;
# the figure says mu_w = 0.6: its small orbits circle phi = 0.54 rad = 31 deg = arctan(0.60),
# and its full-sliding orbits span 0-90 deg, the turning angle of mu_w = 0.6 (88.97 deg) that
# the text quotes ("phi in [0, 90 deg]").  fig4_mu0.47.yaml runs the same at mu_w = 0.47.
# `drumsweep plot` overlays the five runs (overlay_phase_space).
#   drumsweep run configs/paper/fig4.yaml && drumsweep plot out/fig4
name: fig4
scene:
  drum:      {diameter: 0.10, omega: 1.0}
  particles: {count: 1, diameter: 0.01, density: 2500.0, rotating: false}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.6, friction: 0.0}
  time:      {end: 1.5, steps_per_contact: 50, sample_interval: 1.0e-3}
  outcome:   {early_stop: false}
sweep:
  kind: grid
  drum.omega: [1.0, 2.0, 5.0, 11.0, 20.0]
output:
  trajectory: true
  trajectory_interval: 1.0e-3        # every sample: the phase-space loops need it
