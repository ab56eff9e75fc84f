"""The analysis meets runs that are not craters (issue 34): a heap on a floor, a run without a projectile. Each
function either works (the surface of a bed without side walls is mapped as far as its grains reach) or says in
one clear line why it cannot (a packing fraction needs side walls; a trajectory needs a projectile); and
``/results`` carries its units, the results table the restitution and the materials' properties."""

import numpy as np
import pytest

import demwarp
from demwarp import analysis, results
from demwarp.config.scene import Container
from demwarp.io import schema

HEAP = """
name: heap
precision: float64
time_step: {rayleigh_fraction: 0.1}
materials:
  sand: {youngs_modulus: 1.0e7, poisson_ratio: 0.3, density: 2600}
  wall: {youngs_modulus: 2.0e11, poisson_ratio: 0.3, density: 7865}
interactions:
  - {between: [sand, sand], restitution: 0.6, friction: 0.5, rolling_friction: 0.1}
  - {between: [sand, wall], restitution: 0.6, friction: 0.5, rolling_friction: 0.1}
container: {shape: floor, material: wall}
grains:
  material: sand
  inline:
    - {position: [0.0, 0.0, 0.001], radius: 0.001}
    - {position: [0.0021, 0.0, 0.001], radius: 0.001}
    - {position: [0.001, 0.0, 0.0028], radius: 0.001}
stages:
  - run: {steps: 50}
output: {observables_every: 10, snapshot_every: 0, vtk: false}
"""


def _heap():
    x = np.array([[0.0, 0.0, 0.001], [0.0021, 0.0, 0.001], [0.001, 0.0, 0.0028]])
    return x, np.full(3, 0.001)


@pytest.mark.parametrize("shape", ["floor", "none"])
def test_surface_and_profile_of_a_bed_without_side_walls(shape):
    x, r = _heap()
    container = Container(shape=shape, material="wall")
    _xs, _ys, h = analysis.surface_height_map(x, r, container, cell=0.001)
    assert np.nanmax(h) == pytest.approx(0.0038)
    rad, prof = analysis.crater_profile(x, r, container, cell=0.001, margin=0.0, bin_width=0.001)
    assert np.isfinite(prof).any() and len(rad) == len(prof)


def test_a_packing_fraction_without_side_walls_says_why():
    x, r = _heap()
    with pytest.raises(ValueError, match="no side walls"):
        analysis.bulk_packing_fraction(r, Container(shape="floor", material="wall"), 0.004)
    with pytest.raises(ValueError, match="no side walls"):
        analysis.core_packing_fraction(x, r, Container(shape="floor", material="wall"), 0.004, 0.001)


def test_a_run_without_a_projectile_says_so(tmp_path):
    (tmp_path / "heap.yaml").write_text(HEAP)
    with demwarp.run(tmp_path / "heap.yaml", out=tmp_path / "run") as r:
        assert not r.has_projectile
        for call in (r.trajectory, r.projectile_series):
            with pytest.raises(ValueError, match="has no projectile"):
                call()
        row = results.run_row(r)
    assert row["restitution_sand_sand"] == 0.6 and row["density_sand"] == 2600
    assert row["youngs_modulus_grains"] == 1.0e7 and row["restitution_wall"] == 0.6


def test_results_carry_their_units(pipeline_run):
    with results.open_result(pipeline_run) as r:
        values, units = r.results, r.result_units
    assert values and set(units) == set(values)
    assert all(units[k] == schema.RESULT_UNITS[k] for k in values)
    assert units["penetration_depth"] == "m" and units["peak_deceleration"] == "m s-2"


@pytest.mark.parametrize("alpha", [25.0, 33.0])
def test_the_angle_of_repose_of_a_synthetic_cone(alpha):
    """Grains 1 mm wide whose tops trace a cone of angle ``alpha`` on a floor: the flank fit and H/R give it."""
    r = 0.5e-3
    g = np.arange(-0.02, 0.0201, 2 * r)
    gx, gy = np.meshgrid(g, g)
    rho = np.hypot(gx, gy).ravel()
    top = 0.01 - rho * np.tan(np.radians(alpha))
    keep = top > r
    x = np.column_stack([gx.ravel()[keep], gy.ravel()[keep], top[keep] - r])
    got = analysis.angle_of_repose(x, np.full(len(x), r), Container(shape="floor", material="wall"), cell=2 * r)
    assert got["angle_of_repose"] == pytest.approx(alpha, abs=1.0)
    assert got["angle_of_repose_sd"] < 1.5
    assert got["angle_height_ratio"] == pytest.approx(alpha, abs=2.5)
    assert got["heap_height"] == pytest.approx(0.01, abs=2 * r)


def test_a_flat_bed_has_no_angle_of_repose():
    x = np.array([[0.0, 0.0, 0.0005], [0.001, 0.0, 0.0005]])
    with pytest.raises(ValueError, match="too few columns"):
        analysis.angle_of_repose(x, np.full(2, 0.0005), Container(shape="floor", material="wall"), cell=0.001)
