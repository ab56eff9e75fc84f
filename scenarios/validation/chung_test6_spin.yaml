# Chung & Ooi (2011) test 6: a spinning aluminium-alloy sphere (omega_0 = 21 rad/s about y) hits a
# rigid plane at v_n = 0.2 m/s, v_t = 0 (docs/physics.md §9.3). e = 0.5, mu = 0.4; the decks' dt 5e-7 s.
# Expected (LIGGGHTS semantics): beta_t = -0.766 (rigid-body sliding limit -0.800) and
# V'_ct/v'_n = 16.09; at omega_0 = 10 rad/s, beta_t = -0.508.
name: chung-test6-spin
precision: float64
gravity: [0.0, 0.0, 0.0]
time_step: 5.0e-7
materials:
  al_alloy: {youngs_modulus: 7.0e10, poisson_ratio: 0.33, density: 2700}
  rigid:    {youngs_modulus: 7.0e17, poisson_ratio: 0.33, density: 2700}
interactions:
  - {between: [al_alloy, rigid], restitution: 0.5, friction: 0.4, rolling_friction: 0.0}
container: {shape: floor, material: rigid}
grains:
  material: al_alloy
  inline:
    - {position: [0.0, 0.0, 0.100001], radius: 0.10, velocity: [0.0, 0.0, -0.2], angular_velocity: [0.0, 21.0, 0.0]}
stages:
  - run: {time: 2.0e-3}
output:
  directory: ../../runs/chung-test6-spin
  observables_every: 50
