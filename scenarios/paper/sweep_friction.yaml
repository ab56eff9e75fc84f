# The study's Fig. 7: the frictional bed, the frictionless bed (every mu and mu_r zero) and the partly frictionless
# one (grain-projectile contacts without friction), at h = 0.5 m, from one settled bed (the interactions are an
# impact key here: the bed is settled with its own settle friction and reused).
#   python -m demwarp.sweep scenarios/paper/sweep_friction.yaml
base: impact_dense.yaml
out: runs/paper/sweep-friction
device: cuda
impact_keys: [stages.impact, stages.relax, interactions]
runs:
  - {stages.impact.projectile.drop_height: 0.5}
  - stages.impact.projectile.drop_height: 0.5
    interactions: "[{between: [sand, sand], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [sand, steel], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [sand, wall], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [steel, wall], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}]"
  - stages.impact.projectile.drop_height: 0.5
    interactions: "[{between: [sand, sand], restitution: 0.6, friction: 0.52, rolling_friction: 0.3}, {between: [sand, steel], restitution: 0.6, friction: 0.0, rolling_friction: 0.0}, {between: [sand, wall], restitution: 0.6, friction: 0.5, rolling_friction: 0.05}, {between: [steel, wall], restitution: 0.6, friction: 0.5, rolling_friction: 0.05}]"
