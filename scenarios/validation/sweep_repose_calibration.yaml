# The calibration of the study's friction by the angle of repose (issue 34): the lifted-cylinder heap of
# angle_of_repose.yaml at 3 x 3 sand-sand friction coefficients around the study's choice (mu 0.52, mu_r 0.3),
# each run the whole scene (a heap has no bed to share). About 15 minutes a run on one CPU core; in slots:
#   python -m demwarp.sweep scenarios/validation/sweep_repose_calibration.yaml --scheduler serial --max-time 3000
# The figure (the angle against mu and mu_r, the study's point marked): docs/figures/repose_calibration.png, by
#   python benchmarks/repose_vs_liggghts.py calibration
base: angle_of_repose.yaml
out: ../../runs/repose-calibration
device: cpu
grid:
  interactions.0.friction: [0.3, 0.52, 0.8]
  interactions.0.rolling_friction: [0.1, 0.3, 0.5]
