# The base scene of sweep_small.yaml: the default scene shrunk to ~1500 grains in a 30 mm cylinder, a 6 mm
# projectile, short stages.
name: sweep-small
precision: mixed
seed: 1
gravity: [0.0, 0.0, -9.81]
time_step: {rayleigh_fraction: 0.1}
materials:
  sand:  {youngs_modulus: 1.0e7,  poisson_ratio: 0.3, density: 2600}
  steel: {youngs_modulus: 2.0e10, poisson_ratio: 0.3, density: 7865}
  wall:  {youngs_modulus: 2.0e11, poisson_ratio: 0.3, density: 7865}
interactions:
  - {between: [sand, sand],  restitution: 0.6, friction: 0.52, rolling_friction: 0.3}
  - {between: [sand, steel], restitution: 0.6, friction: 0.5,  rolling_friction: 0.05}
  - {between: [sand, wall],  restitution: 0.6, friction: 0.5,  rolling_friction: 0.05}
  - {between: [steel, wall], restitution: 0.6, friction: 0.5,  rolling_friction: 0.05}
contact: {rolling_model: epsd2}
container: {shape: cylinder, diameter: 0.03, material: wall}
grains:
  material: sand
  count: 1500
  diameters: [0.0012, 0.0016, 0.0020, 0.0024, 0.0028]
  weights:   [21524, 128125, 643002, 128053, 21421]
stages:
  - settle: {friction: 0.1, rolling_friction: 0.05, max_time: 0.3, kinetic_energy_per_grain: 1.0e-8}
  - trim: {}
  - relax: {time: 0.002}
  - impact:
      projectile: {material: steel, diameter: 0.006, drop_height: 0.1, spin: [0.0, 0.0, 0.0]}
      duration: 0.012
output:
  directory: ../runs/sweep-small
  observables_every: 500
  snapshot_every: 0.004
  projectile_every: 2
  vtk: false
