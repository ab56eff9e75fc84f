"""Coarse-grained fields of demwarp.analysis on synthetic inputs with known answers: the surface height map,
the crater depth, the granular temperature field and its vertical slice (docs/physics.md §12.3)."""

import itertools

import numpy as np
import pytest

from demwarp import analysis
from demwarp.config import Container


def _cylinder(d):
    return Container(shape="cylinder", diameter=d, size=(0.0, 0.0), material="wall")


def test_height_map_of_a_flat_layer_with_a_pit():
    r = 0.5e-3
    xs = np.arange(-0.02, 0.02 + 1e-9, 2 * r)
    gx, gy = np.meshgrid(xs, xs)
    z = np.full(gx.size, 0.01)
    pit = np.hypot(gx.ravel(), gy.ravel()) < 0.005
    z[pit] = 0.007  # a 3 mm deep, 10 mm wide pit
    x = np.column_stack([gx.ravel(), gy.ravel(), z])
    mx, my, h = analysis.surface_height_map(x, np.full(len(z), r), _cylinder(0.04), cell=2 * r)
    assert h.shape == (len(mx), len(my))
    centre = h[len(my) // 2, len(mx) // 2]
    assert centre == pytest.approx(0.007 + r)
    ring = np.hypot(*np.meshgrid(mx, my))
    far = (ring > 0.007) & (ring < 0.017)
    assert np.allclose(h[far], 0.01 + r)
    assert np.isnan(h[ring > 0.02]).all()  # outside the cylinder
    assert analysis.crater_depth([0.001, 0.01], [centre, 0.01 + r], 0.01 + r) == pytest.approx(0.003)


def _cell_ensembles(cell, sigma, nx=4, nz=3, seed=0):
    """8 grains per cubic cell, with the 8 sign patterns (±σ, ±σ, ±σ) added to a random mean flow per cell:
    θ = (1/3)<|u − ū|²> = σ² in every cell."""
    rng = np.random.default_rng(seed)
    x, v = [], []
    for i, j, k in itertools.product(range(nx), range(nx), range(nz)):
        flow = rng.normal(0.0, 5.0, 3)
        for m, signs in enumerate(itertools.product((-1, 1), repeat=3)):
            offset = (np.array(signs) * 0.25 + 0.5) * cell
            x.append(np.array([i, j, k]) * cell + offset)
            v.append(flow + sigma * np.array(signs))
    return np.array(x), np.array(v)


def test_temperature_field_of_known_fluctuations():
    cell, sigma = 2e-3, 0.3
    x, v = _cell_ensembles(cell, sigma)
    cells, centres, theta, counts = analysis.temperature_field(x, v, cell, origin=(0.0, 0.0, 0.0))
    assert len(theta) == 4 * 4 * 3
    assert np.all(counts == 8)
    assert np.allclose(theta, sigma**2)  # the mean flow of each cell is removed
    assert np.allclose(centres, (cells + 0.5) * cell)


def test_temperature_slice_of_known_fluctuations():
    cell, sigma = 2e-3, 0.3
    x, v = _cell_ensembles(cell, sigma)
    # the slab y in [2, 4] mm holds whole cells of the second row
    h, z, theta = analysis.temperature_slice(x, v, cell, axis=1, at=3e-3, thickness=cell,
                                             extent=((0.0, 4 * cell), (0.0, 3 * cell)))
    assert theta.shape == (3, 4)
    assert np.allclose(theta, sigma**2)
    assert np.allclose(h, (np.arange(4) + 0.5) * cell) and np.allclose(z, (np.arange(3) + 0.5) * cell)
    _, _, empty = analysis.temperature_slice(x, v, cell, axis=1, at=3e-3, thickness=cell,
                                             extent=((0.0, 6 * cell), (0.0, 3 * cell)))
    assert np.isnan(empty[:, 4:]).all()


def test_core_packing_fraction_of_a_lattice_and_nan_for_a_thin_core():
    """A simple cubic lattice of touching spheres has φ = π/6 in any core many grains wide; a core thinner than two
    of the largest grains (a bed barely thicker than its margins) gives NaN, not a count of whole spheres."""
    r = 0.5e-3
    xs = np.arange(-0.02 + r, 0.02, 2 * r)
    zs = np.arange(r, 0.02, 2 * r)
    x = np.array(list(itertools.product(xs, xs, zs)))
    box = Container(shape="box", size=(0.04, 0.04), diameter=0.0, material="wall")
    radius = np.full(len(x), r)
    phi = analysis.core_packing_fraction(x, radius, box, height=0.02, margin=0.004)
    assert phi == pytest.approx(np.pi / 6, rel=0.02)
    thin = analysis.core_packing_fraction(x, radius, box, height=0.00806, margin=0.004)  # a 0.06 mm slab
    assert np.isnan(thin)
    assert np.isnan(analysis.core_packing_fraction(x, radius, _cylinder(0.01), height=0.02, margin=0.005))
