# The study campaign on a denser bed for Figs. 2-3 (Table I: phi = 0.575-0.632): a settle at mu = 0.05, mu_r = 0.05
# (benchmarks/bed_packing.py on an H100, 2026-12-17: phi 0.629, surface 66.4 mm at full scale). One bed, then
# h = 0.075, 0.25, 0.5, 1 m on the axis, then the same 15 mm off the axis (+x), for error bars.
#   python -m demwarp.sweep scenarios/paper/study_phi0629.yaml --scheduler serial --max-time 540 \
#       --skip-done docs/study/runs.csv --out /tmp/study
base: impact_phi0554.yaml
out: ../../runs/paper/study-phi0629
device: cuda
impact_keys: [stages.impact, stages.relax, interactions]
set:
  name: paper-phi0629
  stages.settle.friction: 0.05
  stages.settle.rolling_friction: 0.05
  stages.impact.duration: 0.1
  output.snapshot_every: 0
  output.vtk: false
runs:
  - {stages.impact.projectile.drop_height: 0.075}
  - {stages.impact.projectile.drop_height: 0.25}
  - {stages.impact.projectile.drop_height: 1.0}
  - {stages.impact.projectile.drop_height: 0.5}
  - {stages.impact.projectile.drop_height: 0.075, stages.impact.projectile.position: "[0.015, 0.0]"}
  - {stages.impact.projectile.drop_height: 0.25, stages.impact.projectile.position: "[0.015, 0.0]"}
  - {stages.impact.projectile.drop_height: 1.0, stages.impact.projectile.position: "[0.015, 0.0]"}
  - {stages.impact.projectile.drop_height: 0.5, stages.impact.projectile.position: "[0.015, 0.0]"}
