"""A projectile that reaches the container's floor is named (issue 32): within one grain diameter of the floor it
warns and flags ``/results`` (``reached_floor``, ``floor_gap``); an overlap it causes by pressing grains against the
floor says the bed is too thin, not that the time step is too long."""

from __future__ import annotations

import logging

import numpy as np
import pytest

import demwarp
from demwarp.core.model import Wall, WallKind, floor_gap
from demwarp.errors import InstabilityError
from demwarp.results import open_result

SCENE = """
name: thin-bed
precision: float64
time_step: {{rayleigh_fraction: 0.1}}
materials:
  sand:  {{youngs_modulus: 1.0e7,  poisson_ratio: 0.3, density: 2600}}
  steel: {{youngs_modulus: 2.0e10, poisson_ratio: 0.3, density: 7865}}
  wall:  {{youngs_modulus: 2.0e11, poisson_ratio: 0.3, density: 7865}}
interactions:
  - {{between: [sand, sand],  restitution: 0.6, friction: 0.5, rolling_friction: 0.1}}
  - {{between: [sand, steel], restitution: 0.6, friction: 0.5, rolling_friction: 0.1}}
  - {{between: [sand, wall],  restitution: 0.6, friction: 0.5, rolling_friction: 0.1}}
  - {{between: [steel, wall], restitution: 0.6, friction: 0.5, rolling_friction: 0.1}}
container: {{shape: cylinder, diameter: 0.03, material: wall}}
grains: {{file: grains.csv, material: sand}}
stages:
  - impact:
      projectile: {{material: steel, diameter: 0.01, drop_height: {h}}}
      duration: {duration}
output: {{observables_every: 200, snapshot_every: 0, projectile_every: 5, vtk: false}}
"""


def _monolayer(path, r=1.0e-3):
    """Seven grains of radius ``r`` [m] on the floor, a hexagon round the axis: a bed one grain deep."""
    xy = [(0.0, 0.0)] + [(2.02 * r * np.cos(a), 2.02 * r * np.sin(a)) for a in np.arange(6) * np.pi / 3]
    lines = ["x,y,z,radius"] + [f"{float(x)!r},{float(y)!r},{r!r},{r!r}" for x, y in xy]
    path.write_text("\n".join(lines) + "\n")


def test_floor_gap_of_a_plane_floor():
    floor = Wall(WallKind.PLANE, (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.0, 0, "floor")
    gaps = floor_gap((floor,), [[0.0, 0.0, 0.01], [0.1, 0.2, 0.004]], 0.005)
    np.testing.assert_allclose(gaps, [0.005, -0.001])
    assert np.isinf(floor_gap((), [[0.0, 0.0, 1.0]], 0.1)).all()  # (no floor: nothing to reach)


def test_a_projectile_on_a_bed_one_grain_deep_is_flagged(tmp_path, caplog):
    _monolayer(tmp_path / "grains.csv")
    (tmp_path / "scene.yaml").write_text(SCENE.format(h=0.005, duration=0.01))
    with caplog.at_level(logging.WARNING, logger="demwarp"):
        demwarp.run(tmp_path / "scene.yaml", out=tmp_path / "run")
    with open_result(tmp_path / "run") as r:
        res = r.results
    assert res["reached_floor"] == 1.0
    assert 0.0 < res["floor_gap"] < 2.0e-3  # (resting on a grain of 2 mm)
    assert any("too thin for this impact" in m for m in caplog.messages), caplog.messages


def test_an_overlap_against_the_floor_says_the_bed_is_too_thin(tmp_path):
    _monolayer(tmp_path / "grains.csv")
    (tmp_path / "scene.yaml").write_text(SCENE.format(h=2.0, duration=0.01))
    with pytest.raises(InstabilityError) as info:
        demwarp.run(tmp_path / "scene.yaml", out=tmp_path / "run")
    message = str(info.value)
    assert "the bed is too thin for this impact" in message, message
    assert "reduce time_step" not in message
