# The study's friction check (its Supplemental Material; docs/physics.md §9.6): the angle of repose of a
# lifted-cylinder heap with the study's grains and friction (sand-sand mu 0.52, mu_r 0.3; walls mu 0.5, mu_r 0.05;
# EPSD2; dt = 8e-7 s). The grains (benchmarks/repose_grains.py): a layer of 1039 on the floor over a 48 mm disk,
# glued first as a rough base, and a column of 3000 that settles onto it inside a 16 mm steel cylinder (its rim
# 1.5 mm above the floor, over the base); the cylinder is lifted at 0.1 m/s by 20 mm and taken away; the heap
# settles on its translational energy (the floor grains' spin about z is unresisted, as in LIGGGHTS) and is
# measured: the flank fit in 8 sectors and atan(H/R) go into /results. About 15 minutes on one CPU core:
#   python -m demwarp.scenario scenarios/validation/angle_of_repose.yaml --device cpu
# LIGGGHTS 3.8 on the same grains from the lift on (benchmarks/repose_vs_liggghts.py): docs/validation.md.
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
container: {shape: cylinder, diameter: 0.016, height: 0.07, bottom: 0.0015, material: wall}
grains: {material: sand, file: angle_of_repose_grains.csv}
solver: {skin: 0.0003}
stages:
  - glue: {below: 0.0008}
  - settle: {max_time: 0.35, kinetic_energy_per_grain: 1.0e-10, check_every: 0.01}
  - move_wall: {wall: cylinder, velocity: [0, 0, 0.1], time: 0.2, remove: true}
  - settle: {max_time: 0.5, energy: translational, kinetic_energy_per_grain: 1.0e-11, check_every: 0.01}
  - heap: {sectors: 8}
output:
  directory: ../../runs/angle-of-repose
  observables_every: 1000
  snapshot_every: 0.05
  checkpoint_every: 300
  vtk: false
