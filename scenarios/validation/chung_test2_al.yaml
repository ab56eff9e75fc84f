# Chung & Ooi (2011) test 2: elastic normal impact of an aluminium-alloy sphere on a rigid plane
# (docs/physics.md §9.2). Expected (closed form): delta_max = 49.72 um, F_max = 11.37 kN, t_c = 732 us.
# The plane is made rigid by a wall material 10^7 times stiffer (docs/physics.md §9 "Rigid planes").
# Runs in about a second on one CPU core.
name: chung-test2-al
precision: float64
gravity: [0.0, 0.0, 0.0]
time_step: 3.0e-6              # t_c / 240
materials:
  al_alloy: {youngs_modulus: 7.0e10, poisson_ratio: 0.30, density: 2699}
  rigid:    {youngs_modulus: 7.0e17, poisson_ratio: 0.30, density: 2699}
interactions:
  - {between: [al_alloy, rigid], restitution: 1.0, friction: 0.0, rolling_friction: 0.0}
container: {shape: floor, material: rigid}
grains:
  material: al_alloy
  inline:
    - {position: [0.0, 0.0, 0.100001], radius: 0.10, velocity: [0.0, 0.0, -0.2]}
stages:
  - run: {time: 1.0e-3}
output:
  directory: ../../runs/chung-test2-al
  observables_every: 10
