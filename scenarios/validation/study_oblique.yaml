# The study's regime (docs/physics.md §9.4): a 0.6 mm sand grain hits the steel projectile, treated as rigid
# (a plane of the projectile's material: E* = 1.0934e8 Pa, R* = R_grain), at |v| = 4.4 m/s, 45 deg from
# the normal, dt = 8e-7 s. e = 0.6, mu = 0.5. Expected e_t: 0.714 (LIGGGHTS' uncapped dashpot), 0.690
# with --set contact.friction_cap=total; e_n about 0.60. At about 20 steps per contact the result
# depends on where in a step the contact starts (+-0.003): the test averages over that phase.
name: study-oblique
precision: float64
gravity: [0.0, 0.0, 0.0]
time_step: 8.0e-7
materials:
  sand:  {youngs_modulus: 1.0e8,  poisson_ratio: 0.3, density: 2600}
  steel: {youngs_modulus: 2.0e10, poisson_ratio: 0.3, density: 7865}
interactions:
  - {between: [sand, steel], restitution: 0.6, friction: 0.5, rolling_friction: 0.0}
container: {shape: floor, material: steel}
grains:
  material: sand
  inline:
    - {position: [0.0, 0.0, 0.0003001], radius: 0.0003, velocity: [3.111269837, 0.0, -3.111269837]}
stages:
  - run: {time: 6.0e-5}
output:
  directory: ../../runs/study-oblique
  observables_every: 25
