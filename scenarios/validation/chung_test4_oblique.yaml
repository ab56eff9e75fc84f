# Chung & Ooi (2011) test 4: oblique impact on a rigid plane at constant speed |v| = 3.9 m/s and
# incident angle theta from the normal (here 45 deg; docs/physics.md §9.3). e = 0.98, mu = 0.092.
# Expected at 45 deg (LIGGGHTS semantics): e_t = 0.818, omega' = -502 rad/s, rebound angle +20.3 deg.
# Change the angle by setting the velocity: --set "grains.inline.0.velocity=[vx, 0, -vz]".
name: chung-test4-oblique
precision: float64
gravity: [0.0, 0.0, 0.0]
time_step: 2.0e-8
materials:
  al_oxide: {youngs_modulus: 3.8e11, poisson_ratio: 0.23, density: 4000}
  rigid:    {youngs_modulus: 3.8e18, poisson_ratio: 0.23, density: 4000}
interactions:
  - {between: [al_oxide, rigid], restitution: 0.98, friction: 0.092, rolling_friction: 0.0}
container: {shape: floor, material: rigid}
grains:
  material: al_oxide
  inline:
    - {position: [0.0, 0.0, 0.00250001], radius: 0.0025, velocity: [2.757716447, 0.0, -2.757716447]}
stages:
  - run: {time: 2.0e-5}
output:
  directory: ../../runs/chung-test4-oblique
  observables_every: 50
