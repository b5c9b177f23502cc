# Paper Fig. 6a: <phi>(t) of N = 5 rotating particles, Omega = 50 rad/s, mu = 0.75,
# mu_w = 0.35.  Paper: two layers at first, one layer from t ~ 1.25 s, then oscillation about
# arctan(0.35) = 19.3 deg.
#   drumsweep run configs/paper/fig6a.yaml && drumsweep plot out/fig6a
name: fig6a
scene:
  drum:      {diameter: 0.10, omega: 50.0}
  particles: {count: 5, diameter: 0.01, density: 2500.0, rotating: true}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.35, friction: 0.75}
  time:      {end: 3.0, steps_per_contact: 50, sample_interval: 1.0e-3}
  outcome:   {early_stop: false}
  seed: 1
output:
  trajectory: true
