# Fig. 7, case mu = 0: every friction and rolling friction zero, h = 0.075 m, phi = 0.554 counts.
# The other cases of Fig. 7 are interaction tables: zero the sand-sand row (mu_gp, mu_gw != 0), or
# also sand-wall (mu_gp != 0).
# Full scale, as the study (Carvalho, Lima & Franklin 2023): ~9.4e5 sand grains (Table I) in a 125 mm
# steel cylinder, a 15 mm steel projectile (E one order below real steel, as the study), Tables II-III,
# dt = 8e-7 s. GPU scene, not run in CI. Drop height: --set stages.impact.projectile.drop_height=…
# (the study: 0.075 to 1 m).
name: paper-frictionless
device: auto
precision: mixed
seed: 1
gravity: [0.0, 0.0, -9.81]
time_step: 8.0e-7
materials:
  sand:  {youngs_modulus: 1.0e8,  poisson_ratio: 0.3, density: 2600}
  steel: {youngs_modulus: 2.0e10, poisson_ratio: 0.3, density: 7865}
  wall:  {youngs_modulus: 2.0e11, poisson_ratio: 0.3, density: 7865}
interactions:
  - {between: [sand, sand],  restitution: 0.6, friction: 0.0, rolling_friction: 0.0}
  - {between: [sand, steel], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}
  - {between: [sand, wall],  restitution: 0.6, friction: 0.0, rolling_friction: 0.0}
  # not given in the study; the projectile does not reach the walls at these drop heights
  - {between: [steel, wall], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}
contact: {rolling_model: epsd2, limit_force: false, tangential_damping: true, friction_cap: spring}
container: {shape: cylinder, diameter: 0.125, material: wall}
grains:
  material: sand
  count: 942125
  diameters: [0.0006, 0.0008, 0.0010, 0.0012, 0.0014]
  weights:   [21524, 128125, 643002, 128053, 21421]
solver: {skin: 0.0003}
stages:
  - settle: {max_time: 1.5, kinetic_energy_per_grain: 1.0e-10, check_every: 0.01}
  - trim: {}
  - relax: {time: 0.02}
  - impact:
      projectile: {material: steel, diameter: 0.015, drop_height: 0.075, spin: [0.0, 0.0, 0.0]}
      duration: 0.15
output:
  directory: ../../runs/paper-frictionless
  observables_every: 1000
  snapshot_every: 0.01
  projectile_every: 1
  checkpoint_every: 600
