# Chung & Ooi (2011) test 1: elastic head-on impact of two identical glass spheres (docs/physics.md §9.2).
# Expected (closed form, docs/physics.md §8.2): delta_max = 274.1 um, F_max = 10.70 kN, t_c = 40.3 us.
# Runs in about a second on one CPU core.
name: chung-test1-glass
precision: float64
gravity: [0.0, 0.0, 0.0]
time_step: 2.0e-7              # t_c / 200
materials:
  glass: {youngs_modulus: 4.8e10, poisson_ratio: 0.20, density: 2800}
interactions:
  - {between: [glass, glass], restitution: 1.0, friction: 0.35, rolling_friction: 0.0}
grains:
  material: glass
  inline:
    - {position: [-0.0101, 0.0, 0.0], radius: 0.010, velocity: [10.0, 0.0, 0.0]}
    - {position: [0.0101, 0.0, 0.0], radius: 0.010, velocity: [-10.0, 0.0, 0.0]}
stages:
  - run: {time: 6.0e-5}
output:
  directory: ../../runs/chung-test1-glass
  observables_every: 5
  snapshot_every: 2.0e-6
