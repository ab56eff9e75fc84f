# A small CPU sweep (the test suite runs it on a local Dask cluster): one bed of ~1500 grains (the default scene's
# sizes, a 30 mm cylinder), impacts of a 6 mm sphere from three drop heights, and listed runs: a frictionless
# one and two spins (K_w/K_v = 1 about the vertical and a horizontal axis).
# Run it with  python -m demwarp.sweep scenarios/sweep_small.yaml  (its run time: docs/figures.md).
base: sweep_small_base.yaml
out: ../runs/sweep-small
device: cpu
impact_keys: [stages.impact, stages.relax, interactions]
grid:
  stages.impact.projectile.drop_height: [0.02, 0.05, 0.1]
runs:
  - {stages.impact.projectile.drop_height: 0.1, interactions: "[{between: [sand, sand], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [sand, steel], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [sand, wall], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [steel, wall], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}]"}
  - {stages.impact.projectile.drop_height: 0.1, stages.impact.projectile.spin: "{ratio: 1.0, axis: [0, 0, 1]}"}
  - {stages.impact.projectile.drop_height: 0.1, stages.impact.projectile.spin: "{ratio: 1.0, axis: [0, 1, 0]}"}
