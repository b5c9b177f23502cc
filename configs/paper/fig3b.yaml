# Paper Fig. 3b: phi(t) in regime II, mu_w = 0.665, Omega = 43 rad/s: oscillations of
# varying amplitude, then the centrifugal state (paper: for t > 1.7 s).
#   drumsweep run configs/paper/fig3b.yaml && drumsweep plot out/fig3b
name: fig3b
scene:
  drum:      {diameter: 0.10, omega: 43.0}
  particles: {count: 1, diameter: 0.01, density: 2500.0, rotating: false}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.665, friction: 0.0}
  time:      {end: 4.0, steps_per_contact: 50, sample_interval: 1.0e-3}
  outcome:   {early_stop: false}
output:
  trajectory: true
