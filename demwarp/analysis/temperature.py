"""Granular temperature θ (the study's Eq. 14): per grain, as a coarse-grained field, and on a vertical
slice."""

from __future__ import annotations

import math

import numpy as np


def _cell_fluctuations(position, velocity, cell, origin):
    """Group grains by cell (side ``cell`` [m], grid corner ``origin``; any dimension) and return (cell indices
    (M, dim), each grain's cell (N,), grains per cell (M,), |u − ū_cell|² per grain (N,))."""
    key = np.floor((np.asarray(position, dtype=float) - origin) / cell).astype(np.int64)
    if len(key) == 0:
        return key, np.zeros(0, np.int64), np.zeros(0, np.int64), np.zeros(0)
    # one integer per cell, in the C order of the cell indices (the rows' lexicographic order, as np.unique(axis=0)
    # gives): counted on the dense grid where it is small (10^6 grains in 0.1 s instead of 3.8 s), else sorted
    low = key.min(axis=0)
    shape = tuple((key.max(axis=0) - low + 1).tolist())
    flat = np.ravel_multi_index(tuple((key - low).T), shape)
    if math.prod(shape) <= 4 * len(flat) + 1_000_000:
        dense = np.bincount(flat, minlength=math.prod(shape))
        unique = np.flatnonzero(dense)
        counts = dense[unique]
        inverse = (np.cumsum(dense > 0) - 1)[flat]
    else:
        unique, inverse, counts = np.unique(flat, return_inverse=True, return_counts=True)
        inverse = inverse.reshape(-1)
    cells = np.stack(np.unravel_index(unique, shape), axis=1) + low
    u = np.asarray(velocity, dtype=float)
    mean = np.stack([np.bincount(inverse, weights=u[:, k]) / counts for k in range(3)], axis=1)
    fluct = u - mean[inverse]
    return cells, inverse, counts, np.einsum("ij,ij->i", fluct, fluct)


def granular_temperature(position, velocity, cell) -> np.ndarray:
    """θ = (1/3)|u − ū|² per grain [m²/s²] (the study's Eq. 14), with ū the mean velocity of the grains in the
    same cubic cell of side ``cell`` [m] (cells aligned on the origin; a local ensemble, docs/physics.md §12.3)."""
    _, _, _, fluct_sq = _cell_fluctuations(position, velocity, cell, 0.0)
    return fluct_sq / 3.0


def temperature_field(position, velocity, cell, origin=None):
    """The granular temperature θ (the study's Eq. 14) coarse-grained on cubic cells of side ``cell`` [m]:
    in each cell, θ = (1/3) <|u − ū|²> over its grains, ū their mean velocity.

    Returns (cell index (M, 3) int, cell centres (M, 3) [m], θ (M,) [m²/s²], grains per cell (M,)) for the
    M occupied cells; ``origin`` [m] sets the grid's corner (default: the lowest corner of the grains).
    """
    x = np.asarray(position, dtype=float)
    o = x.min(axis=0) if origin is None else np.asarray(origin, dtype=float)
    cells, inverse, counts, fluct_sq = _cell_fluctuations(x, velocity, cell, o)
    theta = np.bincount(inverse, weights=fluct_sq) / counts / 3.0
    return cells, o + (cells + 0.5) * cell, theta, counts


def temperature_slice(position, velocity, cell, *, axis=1, at=0.0, thickness=None, extent=None):
    """θ on a vertical slice: the grains within ``thickness``/2 (default: one cell) of the plane
    ``position[:, axis] = at`` [m], coarse-grained on square cells of side ``cell`` [m] in the slice's other
    horizontal axis and z (the study's Fig. 6 panels).

    Returns (horizontal centres (nh,), z centres (nz,), θ (nz, nh) [m²/s²], NaN in empty cells). ``extent``
    ((h_min, h_max), (z_min, z_max)) fixes the grid, e.g. to compare snapshots; default: the grains' range.
    """
    x = np.asarray(position, dtype=float)
    u = np.asarray(velocity, dtype=float)
    half = 0.5 * (cell if thickness is None else thickness)
    h_axis = 0 if axis == 1 else 1
    slab = np.abs(x[:, axis] - at) <= half
    plane, us = x[slab][:, [h_axis, 2]], u[slab]
    if extent is None:
        if not len(plane):
            raise ValueError("no grain in the slice")
        extent = ((plane[:, 0].min(), plane[:, 0].max() + 1e-12), (plane[:, 1].min(), plane[:, 1].max() + 1e-12))
    (h0, h1), (z0, z1) = extent
    nh = max(1, int(math.ceil((h1 - h0) / cell)))
    nz = max(1, int(math.ceil((z1 - z0) / cell)))
    theta = np.full(nz * nh, np.nan)
    inside = (plane[:, 0] >= h0) & (plane[:, 0] < h0 + nh * cell) & (plane[:, 1] >= z0) & (plane[:, 1] < z0 + nz * cell)
    if inside.any():
        cells, inverse, counts, fluct_sq = _cell_fluctuations(plane[inside], us[inside], cell, np.array([h0, z0]))
        theta[cells[:, 1] * nh + cells[:, 0]] = np.bincount(inverse, weights=fluct_sq) / counts / 3.0
    return h0 + (np.arange(nh) + 0.5) * cell, z0 + (np.arange(nz) + 0.5) * cell, theta.reshape(nz, nh)
