"""Slow motion: a body that moves at 0.5 mm/s at z = 5 cm must move by ∫v dt.

In plain float32 a drift of Δt·v below half an ulp of the coordinate is lost (at z = 0.05 m the ulp is 3.7e-9 m,
so at Δt = 8e-7 s nothing slower than about 2.3 mm/s moves at all). The ``mixed`` precision keeps each
position's rounding residual (compensated drift); float64 has ulps 2^29 times finer. Plain float32 is expected to
fail here: it is marked so (strict), not skipped, so that the day it passes is noticed too.
"""

import numpy as np
import pytest

from demwarp.config import load_scene_text
from demwarp.core.grains import GrainSet
from demwarp.core.projectile import Projectiles
from demwarp.core.simulation import Simulation

DT = 8.0e-7  # s
STEPS = 10_000
G = 0.01  # m/s², small: the speed changes (0.5 -> 0.42 mm/s over the run) and stays slow
V0 = np.array([0.3e-3, -0.2e-3, -0.5e-3])  # m/s
X0 = np.array([0.02, -0.03, 0.05])  # m

SCENE = """
name: slow-motion
precision: {precision}
gravity: [0.0, 0.0, -{g}]
time_step: {dt}
materials:
  sand:  {{youngs_modulus: 1.0e8,  poisson_ratio: 0.3, density: 2600}}
  steel: {{youngs_modulus: 2.0e11, poisson_ratio: 0.3, density: 7865}}
interactions:
  - {{between: [sand, sand],  restitution: 0.6, friction: 0.5, rolling_friction: 0.3}}
  - {{between: [sand, steel], restitution: 0.6, friction: 0.5, rolling_friction: 0.05}}
container: {{shape: none}}
grains: {{file: grains.csv, material: sand}}
stages:
  - run: {{steps: {steps}}}
"""

PRECISIONS = [
    "mixed",
    "float64",
    pytest.param("float32", marks=pytest.mark.xfail(strict=True, reason="float32 drops drifts below half an ulp")),
]


def _simulation(tmp_path, device, precision):
    from demwarp.core.grains import write_grain_csv

    # two grains far apart (no contact): one as X0, one mirrored through the axis
    x = np.array([X0, X0 * [-1.0, -1.0, 1.0]])
    write_grain_csv(tmp_path / "grains.csv", GrainSet(position=x, radius=np.full(2, 5e-4), material=np.zeros(2, int),
                                                      velocity=np.array([V0, V0]), angular_velocity=np.zeros((2, 3))),
                    ("sand", "steel"))
    text = SCENE.format(precision=precision, g=G, dt=DT, steps=STEPS)
    scene = load_scene_text(text, source=str(tmp_path / "scene.yaml"), base_dir=str(tmp_path))
    sim = Simulation.from_scene(scene, device=device)
    pj = Projectiles([X0 + [0.0, 0.05, 0.0]], [V0], [[0.0, 0.0, 0.0]], [0.0075], [1], [7865.0],
                     0, sim.state.scalar, sim.device, compensated=sim.state.compensated)
    sim.solver.add_projectiles(pj, sample_every=10)
    return sim


@pytest.mark.parametrize("precision", PRECISIONS)
def test_slow_drift_moves_by_the_integral_of_velocity(device, tmp_path, precision):
    """Grains and a projectile at 0.5 mm/s for 10^4 steps: displacement = ∫v dt to 1 % in every coordinate (the
    grains against the closed form v0 t + g t²/2, the projectile's recorded samples against the trapezoid sum of
    its recorded velocities)."""
    sim = _simulation(tmp_path, device, precision)
    x_start = sim.state.to_host(("x",))["x"]
    sim.solver.advance(STEPS)
    t = STEPS * DT
    expected = V0 * t + 0.5 * np.array([0.0, 0.0, -G]) * t * t
    moved = sim.state.to_host(("x",))["x"] - x_start
    np.testing.assert_allclose(moved, [expected, expected], rtol=1e-2)
    steps, x, v = zip(*[(step, sample[0, 0], sample[0, 1]) for step, _, sample in sim.solver.samples], strict=True)
    x, v = np.array(x), np.array(v)
    integral = np.sum(0.5 * (v[1:] + v[:-1]), axis=0) * (steps[1] - steps[0]) * DT
    np.testing.assert_allclose(x[-1] - x[0], integral, rtol=1e-2)
    assert abs(np.linalg.norm(integral) - np.linalg.norm(expected)) < 0.05 * np.linalg.norm(expected)
