# Chung & Ooi (2011) test 7: two identical aluminium-alloy spheres meet head-on at +-0.2 m/s with
# opposite spins +-omega_0 about y (docs/physics.md §9.3). cr_i w_i + cr_j w_j = 0: no relative slip, so
# omega' = omega_0 and v_t' = 0. Rolling friction off (a rolling model sees w_i - w_j = 2 omega_0).
name: chung-test7-opposite-spins
precision: float64
gravity: [0.0, 0.0, 0.0]
time_step: 5.0e-7
materials:
  al_alloy: {youngs_modulus: 7.0e10, poisson_ratio: 0.33, density: 2700}
interactions:
  - {between: [al_alloy, al_alloy], restitution: 0.5, friction: 0.4, rolling_friction: 0.0}
grains:
  material: al_alloy
  inline:
    - {position: [-0.100001, 0.0, 0.0], radius: 0.10, velocity: [0.2, 0.0, 0.0], angular_velocity: [0.0, 10.0, 0.0]}
    - {position: [0.100001, 0.0, 0.0], radius: 0.10, velocity: [-0.2, 0.0, 0.0], angular_velocity: [0.0, -10.0, 0.0]}
stages:
  - run: {time: 2.0e-3}
output:
  directory: ../../runs/chung-test7-opposite-spins
  observables_every: 50
