# The full-size variant of angle_of_repose.yaml, for a GPU: the same protocol and the study's grains and friction,
# 30000 grains in a 40 mm steel cylinder (its rim 1.5 mm above the floor) on a glued base of one layer over a
# 120 mm disk; the cylinder is lifted at 0.1 m/s by 40 mm and taken away; the heap settles and is measured in 16
# sectors. Its grains are written first (1.5 MB, not kept in the repository):
#   python benchmarks/repose_grains.py --full
#   python -m demwarp.scenario scenarios/validation/angle_of_repose_full.yaml --device cuda
name: angle-of-repose-full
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
container: {shape: cylinder, diameter: 0.04, height: 0.1, bottom: 0.0015, material: wall}
grains: {material: sand, file: angle_of_repose_full_grains.csv}
solver: {skin: 0.0003}
stages:
  - glue: {below: 0.0008}
  - settle: {max_time: 0.45, kinetic_energy_per_grain: 1.0e-10, check_every: 0.01}
  - move_wall: {wall: cylinder, velocity: [0, 0, 0.1], time: 0.4, remove: true}
  - settle: {max_time: 0.8, energy: translational, kinetic_energy_per_grain: 1.0e-11, check_every: 0.01}
  - heap: {sectors: 16}
output:
  directory: ../../runs/angle-of-repose-full
  observables_every: 1000
  snapshot_every: 0.05
  checkpoint_every: 300
  vtk: false
