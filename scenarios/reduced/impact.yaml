# The reduced campaign's impact (issue 33): a 5 mm steel sphere onto the reduced bed (scenarios/reduced/bed.yaml, its
# last frame kept in benchmarks/data/reduced_bed.h5 by benchmarks/reduced_study.py bed-file:
# ~3e4 study grains, 40 mm steel cylinder), the study's materials and contact model, dt = 8e-7 s. The bed's grains
# come from that file without their contact history (LIGGGHTS' twin starts from the same file, which holds
# none), relax 5 ms, then the sphere starts just above the surface at V_p = sqrt(2 g h). The impact runs a fixed
# 60 ms window (no end at rest: rest_time longer than the window), so both engines cover the same window.
# Run through the sweep scenarios/reduced/study_reduced.yaml, or alone:
#   python -m demwarp.scenario scenarios/reduced/impact.yaml --device cpu --set stages.impact.projectile.drop_height=0.2
name: reduced-impact
precision: mixed
seed: 7
gravity: [0.0, 0.0, -9.81]
time_step: 8.0e-7
materials:
  sand:  {youngs_modulus: 1.0e8,  poisson_ratio: 0.3, density: 2600}
  steel: {youngs_modulus: 2.0e10, poisson_ratio: 0.3, density: 7865}
  wall:  {youngs_modulus: 2.0e11, poisson_ratio: 0.3, density: 7865}
interactions:
  - {between: [sand, sand],  restitution: 0.6, friction: 0.52, rolling_friction: 0.3}
  - {between: [sand, steel], restitution: 0.6, friction: 0.5,  rolling_friction: 0.05}
  - {between: [sand, wall],  restitution: 0.6, friction: 0.5,  rolling_friction: 0.05}
  - {between: [steel, wall], restitution: 0.6, friction: 0.5,  rolling_friction: 0.05}
contact: {rolling_model: epsd2}
container: {shape: cylinder, diameter: 0.04, material: wall}
grains: {file: ../../benchmarks/data/reduced_bed.h5}
solver: {skin: 0.0003}
stages:
  - relax: {time: 0.005}
  - impact:
      projectile: {material: steel, diameter: 0.005, drop_height: 0.05}
      duration: 0.06
      rest_time: 1.0
output:
  directory: ../../runs/reduced/impact
  observables_every: 1000
  snapshot_every: 0
  projectile_every: 5
  checkpoint_every: 300
