# Paper Fig. 2a: turning angle Delta phi(mu_w) of one non-rotating particle started at rest,
# simulated at Omega = 60 rad/s so that it slides fully (the wall always moves faster than the
# particle), against eq. one_part3 (analytic.turning_angle).  Delta phi is the outcome
# first_turning_point_deg (first maximum of phi).  The mu_w are those of the paper's circles;
# above 90 deg (mu_w > 0.603) the particle leaves the wall on its way down, and the paper took
# the maximum before the free fall, as first_turning_point_deg does.
#   drumsweep run configs/paper/fig2a.yaml && drumsweep plot out/fig2a --column first_turning_point_deg
name: fig2a
scene:
  drum:      {diameter: 0.10, omega: 60.0}
  particles: {count: 1, diameter: 0.01, density: 2500.0, rotating: false}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.47, friction: 0.0}
  time:      {end: 1.0, steps_per_contact: 50, sample_interval: 1.0e-3}
sweep:
  kind: grid
  contact.wall_friction: [0.05, 0.10, 0.15, 0.20, 0.25, 0.30, 0.35, 0.40, 0.45, 0.50,
                          0.55, 0.60, 0.65, 0.67, 0.68, 0.69]
output:
  trajectory: false                                  # outcomes only
