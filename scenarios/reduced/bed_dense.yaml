# The dense reduced bed (issue 35: is D_c independent of phi in both engines?). As bed.yaml but settled at
# mu = mu_r = 0.05, the recipe of the full-scale phi 0.629 bed (scenarios/paper/study_phi0629.yaml), so that the
# grains pack dense; then the grains' own friction, trimmed flat and relaxed. Its last frame is
# benchmarks/data/reduced_bed_dense.h5 (python benchmarks/reduced_study.py --bed benchmarks/data/reduced_bed_dense.h5
# bed-file runs/reduced/bed_dense/result.h5); the sweep scenarios/reduced/study_reduced_dense.yaml starts from it.
# bed.yaml's own header:
# The reduced bed (issue 33): the study's grains (Table I sizes, 0.6-1.4 mm; sand E = 1e8 Pa, dt = 8e-7 s) at
# about 3e4 grains in a 40 mm steel cylinder, settled loose as the study's phi = 0.554 bed (settle friction
# mu = 1.0, mu_r = 0.8, then the grains' own), trimmed flat and relaxed. The reduced campaign's impacts, in
# demwarp (scenarios/reduced/study_reduced.yaml) and in LIGGGHTS 3.8 (benchmarks/liggghts/reduced/), all start
# from this bed's result.h5:
#   python -m demwarp.scenario scenarios/reduced/bed.yaml --device cpu
name: reduced-bed-dense
precision: mixed
seed: 7
gravity: [0.0, 0.0, -9.81]
time_step: 8.0e-7
materials:
  sand:  {youngs_modulus: 1.0e8,  poisson_ratio: 0.3, density: 2600}
  wall:  {youngs_modulus: 2.0e11, poisson_ratio: 0.3, density: 7865}
interactions:
  - {between: [sand, sand],  restitution: 0.6, friction: 0.52, rolling_friction: 0.3}
  - {between: [sand, wall],  restitution: 0.6, friction: 0.5,  rolling_friction: 0.05}
contact: {rolling_model: epsd2}
container: {shape: cylinder, diameter: 0.04, material: wall}
grains:
  material: sand
  count: 32000
  diameters: [0.0006, 0.0008, 0.0010, 0.0012, 0.0014]
  weights:   [21524, 128125, 643002, 128053, 21421]
solver: {skin: 0.0003}
stages:
  - settle: {friction: 0.05, rolling_friction: 0.05, max_time: 1.0, kinetic_energy_per_grain: 1.0e-10, check_every: 0.01}
  - trim: {}
  - relax: {time: 0.02}
output:
  directory: ../../runs/reduced/bed_dense
  observables_every: 1000
  snapshot_every: 0
  checkpoint_every: 300
