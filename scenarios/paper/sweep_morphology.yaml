# The study's Figs. 2-3: drop heights x packing fractions. Each packing fraction is one bed (the settle friction
# sets it: 0.52 -> phi ~0.55, lower -> denser), settled once and reused by every drop height.
# 4 beds x 6 heights = 24 impacts of ~9.4e5 grains: a GPU sweep (one Dask worker per GPU).
#   python -m demwarp.sweep scenarios/paper/sweep_morphology.yaml
base: impact_dense.yaml
out: runs/paper/sweep-morphology
device: cuda
grid:
  stages.settle.friction: [0.52, 0.3, 0.1, 0.0]
  stages.impact.projectile.drop_height: [0.075, 0.1, 0.25, 0.5, 0.75, 1.0]
