# The study campaign on the loosest bed (Table I, first row): phi = 0.554 +- 0.005, reached with a settle at
# mu = 1.0, mu_r = 0.8 (benchmarks/bed_packing.py on an H100, 2026-12-17: phi 0.550, surface 75.2 mm at full
# scale; the grains' own friction gives 0.574). One bed, then the impacts in the order the figures need them
# (the spin K_w/K_v = 2 run moved ahead of Fig. 7's pair on 2026-12-22: its claim alone was "not measured"):
#   Figs. 4a/5 (and the phi = 0.554 series of Figs. 2-3): h = 0.075, 0.1, 0.25, 0.5, 1 m on the axis;
#   Fig. 7: mu = 0 (every friction and rolling friction zero) and mu_gg = 0 (grain-grain only) at h = 0.075 m,
#     to rest or 0.2 s (on 2026-12-20 both still sank at 14-39 mm/s at 0.1 s on an H200);
#   Figs. 8/10: spin about y, K_w/K_v = 0.1, 0.5, 1, 2 at h = 0.1 m (0 is the h = 0.1 run above);
#   then realisations: the same impacts 15 mm off the axis (+x, then +y), for error bars.
# A GPU sweep in slots (each call of a lent machine: the bed, then as many impacts as fit):
#   python -m demwarp.sweep scenarios/paper/study_phi0554.yaml --scheduler serial --max-time 540 \
#       --skip-done docs/study/runs.csv --out /tmp/study
# (tools/study_campaign.py packs a slot's table and trajectories and merges them into docs/study/).
base: impact_phi0554.yaml
out: ../../runs/paper/study-phi0554
device: cuda
impact_keys: [stages.impact, stages.relax, interactions]
set:
  name: paper-phi0554
  stages.settle.friction: 1.0
  stages.settle.rolling_friction: 0.8
  stages.impact.duration: 0.1
  output.snapshot_every: 0
  output.vtk: false
runs:
  - {stages.impact.projectile.drop_height: 0.075}
  - {stages.impact.projectile.drop_height: 0.25}
  - {stages.impact.projectile.drop_height: 1.0}
  - {stages.impact.projectile.drop_height: 0.1, stages.impact.projectile.spin: "{ratio: 2.0, axis: [0, 1, 0]}"}
  - {stages.impact.duration: 0.2, stages.impact.projectile.drop_height: 0.075, interactions: "[{between: [sand, sand], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [sand, steel], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [sand, wall], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [steel, wall], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}]"}
  - {stages.impact.duration: 0.2, stages.impact.projectile.drop_height: 0.075, interactions: "[{between: [sand, sand], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [sand, steel], restitution: 0.6, friction: 0.5, rolling_friction: 0.05}, {between: [sand, wall], restitution: 0.6, friction: 0.5, rolling_friction: 0.05}, {between: [steel, wall], restitution: 0.6, friction: 0.5, rolling_friction: 0.05}]"}
  - {stages.impact.projectile.drop_height: 0.1}
  - {stages.impact.projectile.drop_height: 0.1, stages.impact.projectile.spin: "{ratio: 0.5, axis: [0, 1, 0]}"}
  - {stages.impact.projectile.drop_height: 0.5}
  - {stages.impact.projectile.drop_height: 0.1, stages.impact.projectile.spin: "{ratio: 1.0, axis: [0, 1, 0]}"}
  - {stages.impact.projectile.drop_height: 0.1, stages.impact.projectile.spin: "{ratio: 0.1, axis: [0, 1, 0]}"}
  # realisations: 15 mm off the axis
  - {stages.impact.projectile.drop_height: 0.075, stages.impact.projectile.position: "[0.015, 0.0]"}
  - {stages.impact.projectile.drop_height: 0.25, stages.impact.projectile.position: "[0.015, 0.0]"}
  - {stages.impact.projectile.drop_height: 1.0, stages.impact.projectile.position: "[0.015, 0.0]"}
  - {stages.impact.projectile.drop_height: 0.1, stages.impact.projectile.position: "[0.015, 0.0]"}
  - {stages.impact.projectile.drop_height: 0.1, stages.impact.projectile.position: "[0.015, 0.0]", stages.impact.projectile.spin: "{ratio: 2.0, axis: [0, 1, 0]}"}
  - {stages.impact.projectile.drop_height: 0.5, stages.impact.projectile.position: "[0.015, 0.0]"}
  - {stages.impact.projectile.drop_height: 0.075, stages.impact.projectile.position: "[0.0, 0.015]"}
  - {stages.impact.projectile.drop_height: 0.25, stages.impact.projectile.position: "[0.0, 0.015]"}
  - {stages.impact.projectile.drop_height: 1.0, stages.impact.projectile.position: "[0.0, 0.015]"}
  - {stages.impact.projectile.drop_height: 0.1, stages.impact.projectile.position: "[0.0, 0.015]"}
  - {stages.impact.projectile.drop_height: 0.1, stages.impact.projectile.position: "[0.0, 0.015]", stages.impact.projectile.spin: "{ratio: 2.0, axis: [0, 1, 0]}"}
  - {stages.impact.projectile.drop_height: 0.5, stages.impact.projectile.position: "[0.0, 0.015]"}
