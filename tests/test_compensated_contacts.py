"""Contact distances in the mixed precision take the positions' residuals in (``solver.contact_positions``).

Two sand grains rest 0.5 m from the origin (a float32 ulp of 6e-8 m there) and overlap by δ = 1e-8 m, less than
the gap their rounded float32 positions show: from x alone they are apart. With the residuals in
(``compensated``, the default) the force is the float64 force of the same overlap; from the rounded positions
(``rounded``) there is none. The compensated pair loop gathers a partner's residual only for pairs within a
slack of touching, so this case (apart by x, touching by x + x_lo) is the one that slack must not miss.
"""

import numpy as np
import pytest

from demwarp.config import load_scene_text
from demwarp.core.grains import GrainSet, write_grain_csv
from demwarp.core.simulation import Simulation

RADIUS = 5.0e-4  # m
OVERLAP = 1.0e-8  # m
SCENE = """
name: compensated-contacts
precision: {precision}
gravity: [0.0, 0.0, 0.0]
time_step: 8.0e-7
materials:
  sand: {{youngs_modulus: 1.0e8, poisson_ratio: 0.3, density: 2600}}
interactions:
  - {{between: [sand, sand], restitution: 0.6, friction: 0.5, rolling_friction: 0.3}}
container: {{shape: none}}
grains: {{file: grains.csv, material: sand}}
solver: {{contact_positions: {positions}}}
stages:
  - run: {{steps: 1}}
"""


def _pair_apart_in_float32():
    """Centres (2, 3) [m] in float64 overlapping by OVERLAP whose float32 roundings are farther apart than the
    float32 sum of the radii."""
    ulp = float(np.spacing(np.float32(0.5)))
    reach32 = np.float32(RADIUS) + np.float32(RADIUS)
    for a in np.linspace(0.0, 1.0, 401) * ulp:
        xi = 0.5 + a
        xj = xi + 2.0 * RADIUS - OVERLAP
        if np.float32(xj) - np.float32(xi) > reach32:
            return np.array([[xi, 0.0, 0.0], [xj, 0.0, 0.0]])
    raise AssertionError("no pair found whose float32 positions are apart")


def _force_on_first(tmp_path, device, precision, positions="compensated"):
    tmp_path.mkdir(parents=True, exist_ok=True)
    x = _pair_apart_in_float32()
    write_grain_csv(tmp_path / "grains.csv", GrainSet(position=x, radius=np.full(2, RADIUS), material=np.zeros(2, int),
                                                      velocity=np.zeros((2, 3)), angular_velocity=np.zeros((2, 3))),
                    ("sand",))
    text = SCENE.format(precision=precision, positions=positions)
    scene = load_scene_text(text, source=str(tmp_path / "scene.yaml"), base_dir=str(tmp_path))
    sim = Simulation.from_scene(scene, device=device)
    sim.solver.setup()
    return sim.state.to_host(("f",))["f"][0]


@pytest.mark.parametrize("precision", ["mixed", "float64"])
def test_overlap_below_the_rounding_gap_gives_the_float64_force(device, tmp_path, precision):
    force = _force_on_first(tmp_path, device, precision)
    reference = _force_on_first(tmp_path / "ref", device, "float64") if precision != "float64" else force
    assert reference[0] < 0.0 and abs(reference[0]) > 1e-9  # pushed away from its partner (−x), a real force
    np.testing.assert_allclose(force, reference, rtol=3e-2, atol=1e-14)


def test_rounded_positions_miss_the_overlap(device, tmp_path):
    force = _force_on_first(tmp_path, device, "mixed", positions="rounded")
    np.testing.assert_array_equal(force, 0.0)
