# A sand grain rolling on a steel wall with rolling friction mu_r = 0.05 (docs/physics.md §9.5).
# Pure rolling start v0 = 0.05 m/s, omega0 = v0/R: stops after s = 7 v0^2/(10 mu_r g) = 3.568 mm
# in t = 7 v0/(5 mu_r g) = 0.1427 s, for EPSD2 (default) and CDT (--set contact.rolling_model=cdt).
# The closed form does not depend on R or E: a 10 mm grain allows a larger step. ~4 s on one CPU core.
# The grain starts at its static overlap with the wall (1.18 um), so it does not bounce.
name: rolling-on-plane
precision: float64
gravity: [0.0, 0.0, -9.81]
time_step: 1.0e-5
materials:
  sand:  {youngs_modulus: 1.0e8,  poisson_ratio: 0.3, density: 2600}
  steel: {youngs_modulus: 2.0e11, poisson_ratio: 0.3, density: 7865}
interactions:
  - {between: [sand, steel], restitution: 0.6, friction: 0.5, rolling_friction: 0.05}
container: {shape: floor, material: steel}
grains:
  material: sand
  inline:
    - {position: [0.0, 0.0, 0.0049988152], radius: 0.005, velocity: [0.05, 0.0, 0.0], angular_velocity: [0.0, 10.0, 0.0]}
stages:
  - run: {time: 0.16}
output:
  directory: ../../runs/rolling-on-plane
  observables_every: 200
