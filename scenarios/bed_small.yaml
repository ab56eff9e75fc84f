# A small polydisperse sand bed: generated, settled with low friction, trimmed flat and relaxed.
# Grain sizes twice the study's (1.2-2.8 mm, Table I proportions) and sand softened to E = 1e7 Pa,
# so that the Rayleigh step (0.1 T_R = 5.3e-6 s) is 6.6x the study's.
# The settle takes ~0.12 s simulated (23k steps); packing fraction about 0.55. Its run time:
# docs/figures.md.
name: bed-small
precision: mixed
seed: 3
time_step: {rayleigh_fraction: 0.1}
materials:
  sand: {youngs_modulus: 1.0e7,  poisson_ratio: 0.3, density: 2600}
  wall: {youngs_modulus: 2.0e11, poisson_ratio: 0.3, density: 7865}
interactions:
  - {between: [sand, sand], restitution: 0.6, friction: 0.52, rolling_friction: 0.3}
  - {between: [sand, wall], restitution: 0.6, friction: 0.5,  rolling_friction: 0.05}
container: {shape: cylinder, diameter: 0.03, material: wall}
grains:
  material: sand
  count: 1000
  diameters: [0.0012, 0.0016, 0.0020, 0.0024, 0.0028]
  weights:   [21524, 128125, 643002, 128053, 21421]
stages:
  - settle: {friction: 0.1, rolling_friction: 0.05, max_time: 0.5, kinetic_energy_per_grain: 1.0e-9}
  - trim: {}
  - relax: {time: 0.01}
output:
  directory: ../runs/bed-small
  observables_every: 500
  snapshot_every: 0.02
