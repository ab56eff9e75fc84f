# The benchmarks' bed tile: ~1100 grains of the study's sand (Table I sizes, Table II-III materials) settled
# and trimmed flat in a 10 mm x 10 mm box. benchmarks/make_tile.py runs it and stores the grains in tile.npz;
# throughput.py stacks copies of the tile into beds of 10^4-10^6 grains.
name: benchmark-tile
device: cpu
precision: float64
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
container: {shape: box, size: [0.010, 0.010], material: wall}
grains:
  material: sand
  count: 1300
  diameters: [0.0006, 0.0008, 0.0010, 0.0012, 0.0014]
  weights:   [21483, 128214, 642847, 127831, 21340]
solver: {skin: 0.0003}
stages:
  - settle: {friction: 0.2, rolling_friction: 0.1, max_time: 0.3, kinetic_energy_per_grain: 1.0e-11, check_every: 0.005}
  - trim: {}
  - relax: {time: 0.005}
output:
  directory: runs/benchmark-tile
  observables_every: 5000
  snapshot_every: 0
