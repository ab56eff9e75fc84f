# Chung & Ooi (2011) test 3: normal impact on a rigid plane with restitution e_in (docs/physics.md §9.2).
# Expected: v_out/v_in = e_in within 2e-3 with limit_force off; with limit_force on, the table of
# docs/physics.md §2.4 (e_in 0.6 -> 0.632). Change e_in with --set interactions.0.restitution=0.2.
# Aluminium oxide sphere, R = 2.5 mm, 3.9 m/s; the decks' time step 1e-8 s. About 2 s on one CPU core.
name: chung-test3-restitution
precision: float64
gravity: [0.0, 0.0, 0.0]
time_step: 1.0e-8
materials:
  al_oxide: {youngs_modulus: 3.8e11, poisson_ratio: 0.23, density: 4000}
  rigid:    {youngs_modulus: 3.8e18, poisson_ratio: 0.23, density: 4000}
interactions:
  - {between: [al_oxide, rigid], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}
contact: {limit_force: false}
container: {shape: floor, material: rigid}
grains:
  material: al_oxide
  inline:
    - {position: [0.0, 0.0, 0.00250001], radius: 0.0025, velocity: [0.0, 0.0, -3.9]}
stages:
  - run: {time: 2.0e-5}
output:
  directory: ../../runs/chung-test3-restitution
  observables_every: 50
