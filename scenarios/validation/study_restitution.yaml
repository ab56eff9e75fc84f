# Restitution actually obtained at the study's time step (docs/physics.md §2.4, §9.1): a 0.6 mm sand grain
# hits the 15 mm steel projectile (made immovable by a huge density; R* = 0.2885 mm) head-on at
# 4.4 m/s, dt = 8e-7 s (about 22 steps per contact). Expected e = 0.6009 (limit_force off).
name: study-restitution
precision: float64
gravity: [0.0, 0.0, 0.0]
time_step: 8.0e-7
materials:
  sand:  {youngs_modulus: 1.0e8,  poisson_ratio: 0.3, density: 2600}
  steel: {youngs_modulus: 2.0e10, poisson_ratio: 0.3, density: 7.865e12}
interactions:
  - {between: [sand, steel], restitution: 0.6, friction: 0.5, rolling_friction: 0.0}
  - {between: [sand, sand], restitution: 0.6, friction: 0.52, rolling_friction: 0.3}
grains:
  inline:
    - {position: [0.0, 0.0, 0.0078], radius: 0.0003, material: sand, velocity: [0.0, 0.0, -4.4]}
    - {position: [0.0, 0.0, 0.0], radius: 0.0075, material: steel}
stages:
  - run: {time: 5.0e-5}
output:
  directory: ../../runs/study-restitution
  observables_every: 10
