# Chung & Ooi (2011) test 8, case B: a spinning aluminium-alloy sphere (R1 = 0.1 m, 0.2 m/s, omega_0
# about y) hits a practically immovable sphere (R2 = 5 R1, density 1000x, equal moduli); R* = 0.0833 m
# (docs/physics.md §9.3). e = 0.5, mu = 0.4. Gross sliding above omega_0 = 4.2 rad/s:
# beta_t = 3.5 mu (1+e) v_n / (R1 omega_0) - 1 (rigid-body line; LIGGGHTS' uncapped dashpot sits below it).
name: chung-test8-unequal
precision: float64
gravity: [0.0, 0.0, 0.0]
time_step: 5.0e-7
materials:
  al_alloy: {youngs_modulus: 7.0e10, poisson_ratio: 0.33, density: 2700}
  al_heavy: {youngs_modulus: 7.0e10, poisson_ratio: 0.33, density: 2.7e6}
interactions:
  - {between: [al_alloy, al_heavy], restitution: 0.5, friction: 0.4, rolling_friction: 0.0}
grains:
  inline:
    - {position: [0.0, 0.0, 0.600001], radius: 0.10, material: al_alloy, velocity: [0.0, 0.0, -0.2], angular_velocity: [0.0, 21.0, 0.0]}
    - {position: [0.0, 0.0, 0.0], radius: 0.50, material: al_heavy}
stages:
  - run: {time: 2.5e-3}
output:
  directory: ../../runs/chung-test8-unequal
  observables_every: 50
