# N_c under the co-rotation criterion at the paper's observation time: fig6b.yaml with
# min_orbit_rate 0.9 (every particle advances >= 0.9 x the drum: riding with the wall, not
# rolling along it) and runs of 3 s, the span of the paper's Fig. 6a.  A rolling ring reaches
# co-rotation only as its spin decays, so this N_c falls with the run length (15 at 3 s, 6 at
# 100 s for mu = 0.25, mu_w = 0.5: docs/thresholds.md).
#   drumsweep run configs/paper/fig6b_corotation.yaml -o out/fig6b_corotation
name: fig6b-corotation-3s
scene:
  drum:      {diameter: 0.10, omega: 50.0}
  particles: {count: 10, diameter: 0.01, density: 2500.0, rotating: true}
  contact:   {stiffness: 1.0e4, restitution: 0.9, wall_friction: 0.5, friction: 0.0}
  time:      {end: 3.0, steps_per_contact: 50, sample_interval: 1.0e-3}
  outcome:   {min_orbit_rate: 0.9, max_end_factor: 1.0}   # no extension: the state at 3 s
sweep:
  kind: critical_n
  wall_friction: {start: 0.2, stop: 0.7, num: 21}
  friction: [0.0, 0.25, 0.5]
  count: {min: 2, max: 28}
  seeds: [1, 2, 3, 4, 5]
output:
  trajectory: false
