"""Bed generation: a polydisperse population placed without overlap in a tall column, ready to fall.

The sizes follow the scene's discrete size distribution (the study's Table I: diameters and
their counts, used as weights) with the scene's seed. The grains sit on a cubic lattice of
pitch ``LATTICE_PITCH`` × the largest diameter inside the container, each jittered inside its
lattice cell, so no two overlap and no grain touches a wall; the column is as tall as the count
needs. Small random velocities break the lattice's symmetry as the bed falls.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ConfigError
from ..grainset import GrainSet

#: lattice pitch over the largest diameter (the slack is the jitter room)
LATTICE_PITCH = 1.05
#: random initial speed [m/s] that breaks the lattice symmetry
INITIAL_SPEED = 0.01


def draw_diameters(count: int, diameters, weights, rng) -> np.ndarray:
    """``count`` diameters [m] in the proportions of ``weights`` (largest remainders), shuffled."""
    w = np.asarray(weights, dtype=float)
    share = count * w / w.sum()
    n = np.floor(share).astype(int)
    rest = count - n.sum()
    n[np.argsort(share - n)[::-1][:rest]] += 1
    d = np.repeat(np.asarray(diameters, dtype=float), n)
    rng.shuffle(d)
    return d


def lattice_sites(container, pitch, count, floor_gap):
    """Centres of a cubic lattice inside the container, layer by layer upwards from the floor, (count, 3)."""
    if container.shape == "cylinder":
        r_max = 0.5 * container.diameter - 0.5 * pitch
        layer = _disc_sites(r_max, pitch, count)
    elif container.shape == "box":
        lx, ly = container.size
        nx, ny = int(math.floor(lx / pitch)), int(math.floor(ly / pitch))
        xs = (np.arange(nx) - (nx - 1) / 2) * pitch
        rows = min(ny, -(-count // max(nx, 1))) if nx else 0  # (a layer wider than the bed: only its first rows)
        ys = (np.arange(rows) - (ny - 1) / 2) * pitch
        layer = np.column_stack([np.tile(xs, rows), np.repeat(ys, nx)]) if rows else np.zeros((0, 2))
    else:
        raise ConfigError([("container.shape", f"bed generation needs a cylinder or a box, not {container.shape}")])
    if len(layer) == 0:
        raise ConfigError([("container", f"the container is narrower than one grain lattice cell ({pitch:.3g} m)")])
    layers = int(math.ceil(count / len(layer)))
    z = floor_gap + 0.5 * pitch + pitch * np.arange(layers)
    sites = np.concatenate([np.column_stack([layer, np.full(len(layer), zk)]) for zk in z])
    return sites[:count]


#: the least gap [share of the radius] between a generated grain and a cylinder's wall
WALL_GAP = 0.01


def _inside_cylinder(xy, radius, wall_radius):
    """(x, y) [m] of grains of ``radius`` moved radially inward where they would reach the cylinder's wall."""
    rho = np.hypot(xy[:, 0], xy[:, 1])
    limit = wall_radius - (1.0 + WALL_GAP) * radius
    out = rho > limit
    xy = xy.copy()
    xy[out] *= (limit[out] / rho[out])[:, None]
    return xy


def _disc_sites(r_max, pitch, count):
    """The lattice sites (x, y) [m] within ``r_max`` of the axis, row by row (y, then x, ascending), stopping after
    the row that makes ``count`` (a container far wider than its bed needs only its first rows)."""
    k = int(math.floor(r_max / pitch)) if r_max >= 0 else -1
    rows, total = [], 0
    for j in range(-k, k + 1):
        y = j * pitch
        i = np.arange(-k, k + 1)
        keep = np.hypot(i * pitch, y) <= r_max
        if keep.any():
            rows.append(np.column_stack([i[keep] * pitch, np.full(int(keep.sum()), y)]).astype(float))
            total += int(keep.sum())
            if total >= count:
                break
    return np.concatenate(rows) if rows else np.zeros((0, 2))  # (empty when not even one cell fits)


def generate_bed(count, diameters, weights, material_index, container, seed) -> GrainSet:
    """A loose, overlap-free column of ``count`` grains in ``container`` (see the module docstring)."""
    rng = np.random.default_rng(seed)
    d = draw_diameters(count, diameters, weights, rng)
    pitch = LATTICE_PITCH * float(np.max(diameters))
    x = lattice_sites(container, pitch, count, floor_gap=0.0)
    slack = 0.5 * (pitch - d)[:, None]
    x = x + rng.uniform(-1.0, 1.0, (count, 3)) * slack * 0.9
    if container.shape == "cylinder":
        # a site near the wall on a diagonal has its lattice cell's corner outside the cylinder, and a jitter
        # towards that corner would put the grain into the wall: such grains move in, radially, to a gap of
        # WALL_GAP of their radius (the lattice's room between sites keeps them clear of their neighbours)
        x[:, :2] = _inside_cylinder(x[:, :2], 0.5 * d, 0.5 * container.diameter)
    v = rng.normal(0.0, INITIAL_SPEED / math.sqrt(3), (count, 3))
    return GrainSet(position=x, radius=0.5 * d, material=np.full(count, material_index, dtype=np.int32),
                    velocity=v, angular_velocity=np.zeros((count, 3)))
