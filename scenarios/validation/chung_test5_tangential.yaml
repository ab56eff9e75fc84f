# Chung & Ooi (2011) test 5: impact on a rigid plane at constant normal speed v_n = 5 m/s and
# tangential speed v_t (here v_t = 5 * mu * v_n: Psi_1 = 5; docs/physics.md §9.3). e = 1, mu = 0.3.
# Expected for steel (LIGGGHTS semantics): Psi_2 = -1.44, R omega'/(mu v_n) = -4.60 at Psi_1 = 5;
# gross sliding (Psi_1 >= 7): Psi_2 = Psi_1 - 7, spin -5 (-4.99 with the lever arm R - delta/2).
name: chung-test5-tangential
precision: float64
gravity: [0.0, 0.0, 0.0]
time_step: 2.0e-10
materials:
  steel: {youngs_modulus: 2.08e11, poisson_ratio: 0.30, density: 7850}
  rigid: {youngs_modulus: 2.08e18, poisson_ratio: 0.30, density: 7850}
interactions:
  - {between: [steel, rigid], restitution: 1.0, friction: 0.3, rolling_friction: 0.0}
container: {shape: floor, material: rigid}
grains:
  material: steel
  inline:
    - {position: [0.0, 0.0, 1.00001e-5], radius: 1.0e-5, velocity: [7.5, 0.0, -5.0]}
stages:
  - run: {time: 6.0e-8}
output:
  directory: ../../runs/chung-test5-tangential
  observables_every: 50
