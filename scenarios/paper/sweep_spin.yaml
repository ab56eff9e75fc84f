# The study's Figs. 8-10: spin about the vertical and a horizontal axis, K_omega/K_v from 0.1 to 2, at h = 0.5 m,
# from one settled bed; the spin-free run is the K_omega/K_v = 0 point.
#   python -m demwarp.sweep scenarios/paper/sweep_spin.yaml
base: impact_dense.yaml
out: runs/paper/sweep-spin
device: cuda
grid:
  stages.impact.projectile.drop_height: [0.5]
  stages.impact.projectile.spin: ["{ratio: 0.1, axis: [0, 0, 1]}", "{ratio: 0.5, axis: [0, 0, 1]}", "{ratio: 1.0, axis: [0, 0, 1]}", "{ratio: 2.0, axis: [0, 0, 1]}", "{ratio: 0.1, axis: [0, 1, 0]}", "{ratio: 0.5, axis: [0, 1, 0]}", "{ratio: 1.0, axis: [0, 1, 0]}", "{ratio: 2.0, axis: [0, 1, 0]}", "[0, 0, 0]"]
