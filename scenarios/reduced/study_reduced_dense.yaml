# The reduced campaign on the dense bed (issue 35: the full-scale runs give craters 15 % wider on the beds at
# phi 0.60-0.63 than at 0.555, where the study finds D_c independent of phi; do both engines give that at reduced
# scale too?). The same impact as study_reduced.yaml (impact.yaml: a 5 mm steel sphere, 5 ms relax, a fixed 60 ms
# window) on the bed scenarios/reduced/bed_dense.yaml (settled at mu = mu_r = 0.05), whose last frame is
# benchmarks/data/reduced_bed_dense.h5. Four heights on the axis first, then a second point 3 mm off it. In slots,
# on the CPU, one engine per core:
#   python -m demwarp.sweep scenarios/reduced/study_reduced_dense.yaml --scheduler serial --max-time 3000 \
#       --skip-done docs/study/reduced/dense/demwarp.csv
#   python benchmarks/reduced_study.py --bed benchmarks/data/reduced_bed_dense.h5 \
#       --sweep scenarios/reduced/study_reduced_dense.yaml --keep benchmarks/liggghts/reduced_dense \
#       --docs docs/study/reduced/dense liggghts --max-time 3000
base: impact.yaml
out: ../../runs/reduced/demwarp_dense
device: cpu
impact_keys: [stages.impact, stages.relax, interactions, contact]
set:
  grains.file: ../../benchmarks/data/reduced_bed_dense.h5
runs:
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[0, 0]"}
  - {stages.impact.projectile.drop_height: 0.2, stages.impact.projectile.position: "[0, 0]"}
  - {stages.impact.projectile.drop_height: 0.1, stages.impact.projectile.position: "[0, 0]"}
  - {stages.impact.projectile.drop_height: 0.02, stages.impact.projectile.position: "[0, 0]"}
  - {stages.impact.projectile.drop_height: 0.05, stages.impact.projectile.position: "[0.003, 0]"}
  - {stages.impact.projectile.drop_height: 0.2, stages.impact.projectile.position: "[0.003, 0]"}
  - {stages.impact.projectile.drop_height: 0.1, stages.impact.projectile.position: "[0.003, 0]"}
  - {stages.impact.projectile.drop_height: 0.02, stages.impact.projectile.position: "[0.003, 0]"}
