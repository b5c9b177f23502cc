# Paper Fig. 3a, sensitivity check: the same critical_omega search with a 30x smaller viscous
# shear coefficient gamma_s (0.17 N s/m instead of the default 5 m_t / t_c = 5.76 N s/m).
# Short impacts are then viscous-limited (gamma_s |v_rel| < mu_w |f_n|), so a landing after a
# free flight no longer brings the particle up to the wall speed: this is what moves Omega_c in
# regime II (scripts/paper_comparison.py, section "Fig. 3a and gamma_s").
#   drumsweep run configs/paper/fig3a_low_shear.yaml
name: fig3a-low-shear
scene:
  drum:      {diameter: 0.10, omega: 20.0}
  particles: {count: 1, diameter: 0.01, density: 2500.0, rotating: false}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.47, friction: 0.0, tangential_damping: 0.17}
  time:      {end: 10.0, steps_per_contact: 50, sample_interval: 1.0e-3}
sweep:
  kind: critical_omega
  wall_friction: {start: 0.6, stop: 1.0, num: 21}
  omega: {min: 5.0, max: 80.0, tolerance: 0.25, coarse_points: 16}   # [rad/s]
output:
  trajectory: false
