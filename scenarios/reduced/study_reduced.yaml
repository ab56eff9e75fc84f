# The reduced campaign (issue 33): demwarp's impacts on the reduced bed, in the order the claims need them. Each
# run is one scene (relax, impact) from the bed's file (benchmarks/data/reduced_bed.h5, in the repository), so no
# bed is computed here; it was made with
#   python -m demwarp.scenario scenarios/reduced/bed.yaml && python benchmarks/reduced_study.py bed-file
# The cases: h = 0.05 and 0.2 m at eight impact points (the late-time statistics, each point also with
# contact.pair_history: keep_until_rebuild, LIGGGHTS' bookkeeping), h = 0.1 m at three, h = 0.02 m at six,
# friction off (mu = 0, mu_gg = 0) at h = 0.05 m and spin about y (K_w/K_v = 0.5, 2) at h = 0.1 m at three. The
# points lie within 3 mm of the axis (the sphere is 5 mm, the cylinder 40 mm). LIGGGHTS runs the same list from this
# file (benchmarks/reduced_study.py liggghts), with the same run ids. In slots, on the CPU:
#   python -m demwarp.sweep scenarios/reduced/study_reduced.yaml --scheduler serial --max-time 3000 \
#       --skip-done docs/study/reduced/demwarp.csv
base: impact.yaml
out: ../../runs/reduced/demwarp
device: cpu
impact_keys: [stages.impact, stages.relax, interactions, contact]
runs:
  # h = 0.05 and 0.2 m at eight points, each in the default bookkeeping and in LIGGGHTS' (keep_until_rebuild:
  # a separated pair keeps its springs until the next rebuild), side by side (the late-time question)
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[0, 0]"}
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[0, 0]", contact.pair_history: keep_until_rebuild}
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[0.003, 0]"}
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[0.003, 0]", contact.pair_history: keep_until_rebuild}
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[0, 0.003]"}
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[0, 0.003]", contact.pair_history: keep_until_rebuild}
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[-0.003, 0]"}
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[-0.003, 0]", contact.pair_history: keep_until_rebuild}
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[0, -0.003]"}
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[0, -0.003]", contact.pair_history: keep_until_rebuild}
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[0.002, 0.002]"}
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[0.002, 0.002]", contact.pair_history: keep_until_rebuild}
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[-0.002, 0.002]"}
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[-0.002, 0.002]", contact.pair_history: keep_until_rebuild}
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[0.002, -0.002]"}
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[0.002, -0.002]", contact.pair_history: keep_until_rebuild}
  - {stages.impact.projectile.drop_height: 0.2, stages.impact.projectile.position: "[0, 0]"}
  - {stages.impact.projectile.drop_height: 0.2, stages.impact.projectile.position: "[0, 0]", contact.pair_history: keep_until_rebuild}
  - {stages.impact.projectile.drop_height: 0.2, stages.impact.projectile.position: "[0.003, 0]"}
  - {stages.impact.projectile.drop_height: 0.2, stages.impact.projectile.position: "[0.003, 0]", contact.pair_history: keep_until_rebuild}
  - {stages.impact.projectile.drop_height: 0.2, stages.impact.projectile.position: "[0, 0.003]"}
  - {stages.impact.projectile.drop_height: 0.2, stages.impact.projectile.position: "[0, 0.003]", contact.pair_history: keep_until_rebuild}
  - {stages.impact.projectile.drop_height: 0.2, stages.impact.projectile.position: "[-0.003, 0]"}
  - {stages.impact.projectile.drop_height: 0.2, stages.impact.projectile.position: "[-0.003, 0]", contact.pair_history: keep_until_rebuild}
  - {stages.impact.projectile.drop_height: 0.2, stages.impact.projectile.position: "[0, -0.003]"}
  - {stages.impact.projectile.drop_height: 0.2, stages.impact.projectile.position: "[0, -0.003]", contact.pair_history: keep_until_rebuild}
  - {stages.impact.projectile.drop_height: 0.2, stages.impact.projectile.position: "[0.002, 0.002]"}
  - {stages.impact.projectile.drop_height: 0.2, stages.impact.projectile.position: "[0.002, 0.002]", contact.pair_history: keep_until_rebuild}
  - {stages.impact.projectile.drop_height: 0.2, stages.impact.projectile.position: "[-0.002, 0.002]"}
  - {stages.impact.projectile.drop_height: 0.2, stages.impact.projectile.position: "[-0.002, 0.002]", contact.pair_history: keep_until_rebuild}
  - {stages.impact.projectile.drop_height: 0.2, stages.impact.projectile.position: "[0.002, -0.002]"}
  - {stages.impact.projectile.drop_height: 0.2, stages.impact.projectile.position: "[0.002, -0.002]", contact.pair_history: keep_until_rebuild}
  - {stages.impact.projectile.drop_height: 0.02, stages.impact.projectile.position: "[0, 0]"}
  - {stages.impact.projectile.drop_height: 0.02, stages.impact.projectile.position: "[0.003, 0]"}
  - {stages.impact.projectile.drop_height: 0.02, stages.impact.projectile.position: "[0, 0.003]"}
  - {stages.impact.projectile.drop_height: 0.1, stages.impact.projectile.position: "[0, 0]"}
  - {stages.impact.projectile.drop_height: 0.1, stages.impact.projectile.position: "[0.003, 0]"}
  - {stages.impact.projectile.drop_height: 0.1, stages.impact.projectile.position: "[0, 0.003]"}
  # friction off at h = 0.05 m (mu = 0: every friction zero; mu_gg = 0: grain-grain only) and spin about y at
  # h = 0.1 m (K_w/K_v = 0.5 and 2), interleaved point by point so that each claim has a point in both engines
  # before any has its third
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[0, 0]", interactions: "[{between: [sand, sand], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [sand, steel], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [sand, wall], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [steel, wall], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}]"}
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[0, 0]", interactions: "[{between: [sand, sand], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [sand, steel], restitution: 0.6, friction: 0.5, rolling_friction: 0.05}, {between: [sand, wall], restitution: 0.6, friction: 0.5, rolling_friction: 0.05}, {between: [steel, wall], restitution: 0.6, friction: 0.5, rolling_friction: 0.05}]"}
  - {stages.impact.projectile.drop_height: 0.1, stages.impact.projectile.position: "[0, 0]", stages.impact.projectile.spin: "{ratio: 0.5, axis: [0, 1, 0]}"}
  - {stages.impact.projectile.drop_height: 0.1, stages.impact.projectile.position: "[0, 0]", stages.impact.projectile.spin: "{ratio: 2.0, axis: [0, 1, 0]}"}
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[0.003, 0]", interactions: "[{between: [sand, sand], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [sand, steel], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [sand, wall], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [steel, wall], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}]"}
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[0.003, 0]", interactions: "[{between: [sand, sand], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [sand, steel], restitution: 0.6, friction: 0.5, rolling_friction: 0.05}, {between: [sand, wall], restitution: 0.6, friction: 0.5, rolling_friction: 0.05}, {between: [steel, wall], restitution: 0.6, friction: 0.5, rolling_friction: 0.05}]"}
  - {stages.impact.projectile.drop_height: 0.1, stages.impact.projectile.position: "[0.003, 0]", stages.impact.projectile.spin: "{ratio: 0.5, axis: [0, 1, 0]}"}
  - {stages.impact.projectile.drop_height: 0.1, stages.impact.projectile.position: "[0.003, 0]", stages.impact.projectile.spin: "{ratio: 2.0, axis: [0, 1, 0]}"}
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[0, 0.003]", interactions: "[{between: [sand, sand], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [sand, steel], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [sand, wall], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [steel, wall], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}]"}
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[0, 0.003]", interactions: "[{between: [sand, sand], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [sand, steel], restitution: 0.6, friction: 0.5, rolling_friction: 0.05}, {between: [sand, wall], restitution: 0.6, friction: 0.5, rolling_friction: 0.05}, {between: [steel, wall], restitution: 0.6, friction: 0.5, rolling_friction: 0.05}]"}
  - {stages.impact.projectile.drop_height: 0.1, stages.impact.projectile.position: "[0, 0.003]", stages.impact.projectile.spin: "{ratio: 0.5, axis: [0, 1, 0]}"}
  - {stages.impact.projectile.drop_height: 0.1, stages.impact.projectile.position: "[0, 0.003]", stages.impact.projectile.spin: "{ratio: 2.0, axis: [0, 1, 0]}"}
  # h = 0.02 m at three more points (2026-12-22): LIGGGHTS' sphere stopped 8-9 ms later than demwarp's at the first
  # three (Welch's t 3.2), the one height where the engines' stop times part
  - {stages.impact.projectile.drop_height: 0.02, stages.impact.projectile.position: "[-0.003, 0]"}
  - {stages.impact.projectile.drop_height: 0.02, stages.impact.projectile.position: "[0, -0.003]"}
  - {stages.impact.projectile.drop_height: 0.02, stages.impact.projectile.position: "[0.002, 0.002]"}
