# Paper Fig. 1b: phi(t) of one non-rotating particle started at rest at phi = 0,
# mu_w = 0.47, Omega = 1 rad/s (the paper's "1 Hz"), e_n = 0.9.  The paper does not give
# k_n or gamma_s: drumsweep's defaults (k_n = 1e4 N/m, gamma_s = 5 m / t_c) are used.
# Paper values read off the figure: <phi> = arctan(0.47) = 25.2 deg, min ~21 deg,
# max ~29 deg, oscillation 16.5 rad/s (16.9 rad/s from eq. focus).
#   drumsweep run configs/paper/fig1b.yaml -o out/paper/fig1b && drumsweep plot out/paper/fig1b
name: fig1b
scene:
  drum:      {diameter: 0.10, omega: 1.0}            # [m], [rad/s]
  particles: {count: 1, diameter: 0.01, density: 2500.0, rotating: false}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.47, friction: 0.0}
  time:      {end: 3.0, steps_per_contact: 50, sample_interval: 1.0e-3}   # [s]
  outcome:   {early_stop: false}                     # keep the whole 3 s, as in the figure
output:
  trajectory: true                                   # every sample (1 ms)
