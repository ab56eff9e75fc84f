# The study's friction check (its Supplemental Material; docs/physics.md §9.6): the angle of repose of a
# lifted-cylinder heap with the study's grains and friction (sand-sand mu 0.52, mu_r 0.3; walls mu 0.5, mu_r 0.05;
# EPSD2; dt = 8e-7 s). 3000 grains settle in a 16 mm steel cylinder 30 mm tall; the bottom layer (centres below
# 0.7 mm) is glued as a rough base; the cylinder is lifted at 0.1 m/s by 25 mm and taken away; the heap settles on
# its translational energy (the floor grains' spin about z is unresisted, as in LIGGGHTS) and is measured: the flank
# fit in 8 sectors and atan(H/R) go into /results. About 12 minutes on one CPU core:
#   python -m demwarp.scenario scenarios/validation/angle_of_repose.yaml --device cpu
# LIGGGHTS 3.8 on the same grains after the glue (benchmarks/liggghts/repose/): docs/validation.md.
name: angle-of-repose
precision: mixed
seed: 11
gravity: [0.0, 0.0, -9.81]
time_step: 8.0e-7
materials:
  sand:  {youngs_modulus: 1.0e8,  poisson_ratio: 0.3, density: 2600}
  wall:  {youngs_modulus: 2.0e11, poisson_ratio: 0.3, density: 7865}
interactions:
  - {between: [sand, sand],  restitution: 0.6, friction: 0.52, rolling_friction: 0.3}
  - {between: [sand, wall],  restitution: 0.6, friction: 0.5,  rolling_friction: 0.05}
contact: {rolling_model: epsd2}
container: {shape: cylinder, diameter: 0.016, height: 0.03, material: wall}
grains:
  material: sand
  count: 3000
  diameters: [0.0006, 0.0008, 0.0010, 0.0012, 0.0014]
  weights:   [21524, 128125, 643002, 128053, 21421]
solver: {skin: 0.0003}
stages:
  - settle: {max_time: 0.25, kinetic_energy_per_grain: 1.0e-10, check_every: 0.01}
  - glue: {below: 0.0007}
  - move_wall: {wall: cylinder, velocity: [0, 0, 0.1], time: 0.25, remove: true}
  - settle: {max_time: 0.4, energy: translational, kinetic_energy_per_grain: 1.0e-11, check_every: 0.01}
  - heap: {sectors: 8}
output:
  directory: ../../runs/angle-of-repose
  observables_every: 1000
  snapshot_every: 0.05
  checkpoint_every: 300
  vtk: false
