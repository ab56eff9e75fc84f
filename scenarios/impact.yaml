# The default scene: a scaled-down crater. A 10 mm steel sphere dropped from h = 0.1 m onto ~10^4 sand
# grains (Table I proportions at twice the study's sizes: 1.2-2.8 mm) in a 60 mm steel cylinder;
# settle (low friction, as the study did to pack the bed) -> trim -> relax -> impact.
# Sand is softened to E = 1e7 Pa (the study: 1e8) so the Rayleigh step 0.1 T_R is 5.3e-6 s.
# Its run time: docs/figures.md (a first run compiles Warp's kernels for about 30 s more).
# Full-scale: scenarios/paper/.
# Measured (mixed precision, CPU, 2026-12-17): 9901 grains after trim, surface at 25.8 mm, bulk packing
# fraction 0.600 (core 0.630), penetration 3.53 mm, peak deceleration 431 m/s^2, crater diameter 34.7 mm. The
# penetration depends on the bed's realisation (float32 settles to another bed: 2.9 mm): the sphere (5 grains
# across) lands on a handful of grains.
name: impact-small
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
container: {shape: cylinder, diameter: 0.06, material: wall}
grains:
  material: sand
  count: 10000
  diameters: [0.0012, 0.0016, 0.0020, 0.0024, 0.0028]
  weights:   [21524, 128125, 643002, 128053, 21421]
stages:
  - settle: {friction: 0.1, rolling_friction: 0.05, max_time: 0.5, kinetic_energy_per_grain: 1.0e-9}
  - trim: {}
  - relax: {time: 0.01}
  - impact:
      projectile: {material: steel, diameter: 0.01, drop_height: 0.1, spin: [0.0, 0.0, 0.0]}
      duration: 0.1
output:
  directory: ../runs/impact-small
  observables_every: 500
  snapshot_every: 0.01
  projectile_every: 1
