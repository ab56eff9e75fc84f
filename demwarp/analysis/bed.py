"""Bed measures: the container's area, the columns' tops, the flat-surface height, bulk and core packing
fractions (docs/physics.md §12). Arrays in SI: positions (N, 3) [m], radii (N,) [m]."""

from __future__ import annotations

import math

import numpy as np

#: the container shapes with side walls (a ``floor`` or ``none`` container has none: a heap, a free cloud)
WALLED = ("cylinder", "box")


def container_area(container) -> float:
    """Cross-section of the container [m²] (cylinder π D²/4, box l_x l_y); ValueError, naming the shape, for a
    container without side walls (its grains fill no fixed area: a packing fraction needs one)."""
    if container.shape == "cylinder":
        return math.pi * container.diameter**2 / 4
    if container.shape == "box":
        return float(container.size[0] * container.size[1])
    raise ValueError(f"a container of shape {container.shape!r} has no side walls, so no cross-section: a bulk "
                     f"packing fraction needs a cylinder or a box")


def half_width(container, position, cell) -> float:
    """Half the side [m] of the square that covers the bed: the container's (cylinder D/2, box max(l)/2) or, for a
    container without side walls, the grains' footprint about the axis plus one ``cell``."""
    if container.shape == "cylinder":
        return 0.5 * container.diameter
    if container.shape == "box":
        return 0.5 * max(container.size)
    xy = np.abs(np.asarray(position, dtype=float)[:, :2])
    return (float(xy.max()) if xy.size else 0.0) + cell


def inside_walls(xy, container, margin):
    """Mask of points farther than ``margin`` from the container's side walls (every point, without side walls)."""
    if container.shape == "cylinder":
        return np.hypot(xy[:, 0], xy[:, 1]) <= 0.5 * container.diameter - margin
    if container.shape == "box":
        lx, ly = container.size
        return (np.abs(xy[:, 0]) <= 0.5 * lx - margin) & (np.abs(xy[:, 1]) <= 0.5 * ly - margin)
    return np.ones(len(xy), dtype=bool)


def column_tops(position, radius, container, cell, margin):
    """Top of the highest grain (z + R) in each column of a square grid of ``cell`` [m] over the
    container, for the columns whose centre lies farther than ``margin`` + ``cell``/2 from the side walls.

    Returns (column centres (M, 2) [m], tops (M,) [m]; NaN for an empty column).
    """
    half = half_width(container, position, cell)
    n = max(1, int(math.ceil(2 * half / cell)))
    edges = -half + cell * np.arange(n + 1)
    centres = np.array([(0.5 * (edges[i] + edges[i + 1]), 0.5 * (edges[j] + edges[j + 1]))
                        for j in range(n) for i in range(n)])
    keep = inside_walls(centres, container, margin + 0.5 * cell)
    ix = np.clip(np.floor((position[:, 0] + half) / cell).astype(int), 0, n - 1)
    iy = np.clip(np.floor((position[:, 1] + half) / cell).astype(int), 0, n - 1)
    tops = np.full(n * n, np.nan)
    np.fmax.at(tops, iy * n + ix, position[:, 2] + radius)
    return centres[keep], tops[keep]


def flat_surface_height(position, radius, container, cell, margin) -> float:
    """The lowest height that gives a flat surface [m]: the minimum over the columns of
    :func:`column_tops` of the top of the highest grain (the study's "minimum height necessary
    for having a horizontal surface"). Empty columns are ignored."""
    _, tops = column_tops(position, radius, container, cell, margin)
    tops = tops[np.isfinite(tops)]
    if tops.size == 0:
        raise ValueError("no grain inside the surface region")
    return float(tops.min())


def bulk_packing_fraction(radius, container, height) -> float:
    """Bulk φ = V_grains / (A h_bed) (docs/physics.md §12.3: the study's labels are this value)."""
    return float(np.sum(4.0 / 3.0 * math.pi * radius**3) / (container_area(container) * height))


def core_packing_fraction(position, radius, container, height, margin) -> float:
    """φ in a core region: farther than ``margin`` from the side walls, the floor and the surface at
    ``height``. Grains count by the volume of their sphere when their centre is in the core (an
    estimate, unbiased for a core many grains wide). NaN where the core is less than two of the largest grains
    thick or wide (the estimate there counts whole spheres for a slab thinner than they are); ValueError for a
    container without side walls (no core to bound)."""
    if container.shape not in WALLED:
        container_area(container)  # (raises, naming the shape)
    if container.shape == "cylinder":
        r = 0.5 * container.diameter - margin
        area = math.pi * r * r
        width = 2 * r
    else:
        width = min(container.size[0], container.size[1]) - 2 * margin
        area = (container.size[0] - 2 * margin) * (container.size[1] - 2 * margin)
    z_lo, z_hi = margin, height - margin
    smallest = 4.0 * float(np.max(radius)) if len(radius) else math.inf
    if min(width, z_hi - z_lo) < smallest:
        return float("nan")
    inside = inside_walls(position[:, :2], container, margin) & (position[:, 2] >= z_lo) & (position[:, 2] <= z_hi)
    return float(np.sum(4.0 / 3.0 * math.pi * radius[inside] ** 3) / (area * (z_hi - z_lo)))
