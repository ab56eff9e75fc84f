"""Checks of a scene and its grains before anything is allocated or written: the memory a run would need against
what the device has, and grains that no run could start from (outside the container, not finite, too fast, of
an absurd size). Each failure is bad input: one ConfigError line naming the key and the cause.
"""

from __future__ import annotations

import logging
import math
import os

import numpy as np

from ..errors import ConfigError

log = logging.getLogger(__name__)

#: the smallest and largest grain radius a scene may hold [m]
RADIUS_RANGE = (1e-7, 10.0)
#: the share of a device's free memory a run may plan to take
MEMORY_SHARE = 0.9
#: device bytes per grain besides its neighbour slots (state, walls' springs, flags, the cell grid), by precision
FIXED_BYTES = {"float32": 700.0, "mixed": 725.0, "float64": 1240.0}
#: device bytes per neighbour slot (the row, its springs, their restore copy and the rebuild's scratch)
SLOT_BYTES = {"float32": 46.0, "mixed": 46.0, "float64": 88.0}
#: a random packing's solid fraction, for the neighbours a grain lists
PACKING = 0.64


def slots_per_grain(diameter_mean: float, diameter_max: float, skin: float) -> float:
    """The neighbour slots a grain's row takes, about: 2.8 times the mean listed (a half list's rows, the longest
    row sets them all), the partners within d_max + skin of a random packing of mean diameter d."""
    listed = 0.5 * PACKING * 8.0 * ((diameter_max + skin) / diameter_mean) ** 3
    return max(8.0, 2.8 * listed)


def run_bytes(precision: str, grain_count: int, diameter_mean: float, diameter_max: float, skin: float) -> float:
    """The device bytes a run of ``grain_count`` grains takes, about [B] (the census of benchmarks/NOTES.md §3)."""
    per_grain = FIXED_BYTES[precision] + SLOT_BYTES[precision] * slots_per_grain(diameter_mean, diameter_max, skin)
    return float(grain_count) * per_grain


def memory_limit(device: str) -> tuple:
    """(bytes a run may plan to take on ``device``, where the figure comes from)."""
    import resource

    import warp as wp

    d = wp.get_device(device)
    if d.is_cuda:
        return MEMORY_SHARE * float(d.free_memory), f"{d.name}'s free memory"
    physical = float(os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES"))
    soft, _ = resource.getrlimit(resource.RLIMIT_AS)
    limit = physical if soft == resource.RLIM_INFINITY else min(physical, float(soft))
    return MEMORY_SHARE * limit, "this machine's memory"


def check_resources(scene, device: str, grain_count: int, diameter_mean: float, diameter_max: float):
    """Refuse a scene whose run would need more memory than ``device`` has (before anything is generated)."""
    skin = scene.solver.skin if scene.solver.skin is not None else 0.25 * diameter_max
    if skin > diameter_max:
        log.warning("solver.skin %.3g m is larger than the largest grain diameter %.3g m: every grain lists "
                    "%.0f neighbour slots", skin, diameter_max, slots_per_grain(diameter_mean, diameter_max, skin))
    need = run_bytes(scene.precision, grain_count, diameter_mean, diameter_max, skin)
    limit, source = memory_limit(device)
    if need > limit:
        where = scene.line_of("grains.count" if scene.grains.count is not None else "grains")
        raise ConfigError([(where, f"{grain_count:.3g} grains would take about {need / 1e9:.3g} GB, more than "
                                   f"{source} ({limit / 1e9:.3g} GB usable); use fewer grains" +
                                   (" or a smaller solver.skin" if skin > diameter_max else ""))])


def check_generated_bed(scene, device: str):
    """The resources of a generated bed, from its count and sizes, before it is generated."""
    g = scene.grains
    if g.count is None:
        return
    d = np.asarray(g.diameters, dtype=float)
    w = np.asarray(g.weights, dtype=float)
    check_resources(scene, device, g.count, float(np.sum(d * w) / np.sum(w)), float(d.max()))


def check_grains(scene, grains, max_speed: float):
    """Grains no run could start from: a non-finite value, a radius outside :data:`RADIUS_RANGE`, a speed above
    ``max_speed`` [m/s], or a grain outside the container (more than a tenth of its radius)."""
    where = scene.line_of("grains")
    x, r, v, w = grains.position, grains.radius, grains.velocity, grains.angular_velocity
    for label, a in (("position", x), ("radius", r), ("velocity", v), ("angular velocity", w)):
        bad = ~np.isfinite(a).reshape(len(r), -1).all(axis=1)
        if bad.any():
            raise ConfigError([(where, f"grain {int(np.nonzero(bad)[0][0])} has a {label} that is not finite")])
    lo, hi = RADIUS_RANGE
    if r.min() < lo or r.max() > hi:
        k = int(np.argmin(r)) if r.min() < lo else int(np.argmax(r))
        raise ConfigError([(where, f"grain {k} has a radius of {r[k]:.3g} m, outside [{lo:g}, {hi:g}] m")])
    big = np.maximum(np.max(np.abs(v), axis=1), 1e-300)
    speed = big * np.sqrt(np.sum((v / big[:, None]) ** 2, axis=1))  # (scaled: 1e200 m/s does not overflow)
    if speed.max() > max_speed:
        k = int(np.argmax(speed))
        raise ConfigError([(where, (f"grain {k} starts at {speed[k]:.3g} m/s, above solver.max_speed = "
                                   f"{max_speed:g} m/s"))])
    outside = _outside(scene.container, x, r)
    if outside is not None and outside.any():
        k = int(np.nonzero(outside)[0][0])
        raise ConfigError([(where, (f"{int(outside.sum())} grain(s) lie outside the container (grain {k} at "
                                   f"({x[k, 0]:.4g}, {x[k, 1]:.4g}, {x[k, 2]:.4g}) m, radius {r[k]:.3g} m)"))])


def _outside(container, x, r):
    """Grains reaching more than a tenth of their radius through the container's walls (None: no container; a finite
    cylinder is a wall with grains on either side: those that overlap it)."""
    slack = 0.1 * r
    if container.shape == "none":
        return None
    below = x[:, 2] - r < -slack
    if container.shape == "floor":
        return below
    if container.shape == "cylinder" and container.height is not None:  # a finite cylinder: a wall, either side
        from .model import Wall, WallKind

        wall = Wall(WallKind.CYLINDER, (0.0, 0.0, 0.0), (0.0, 0.0, 1.0), 0.5 * container.diameter, 0, "cylinder",
                    (container.bottom, container.bottom + container.height))
        return below | (wall.distance(x) < r - slack)
    if container.shape == "cylinder":
        return below | (np.hypot(x[:, 0], x[:, 1]) + r > 0.5 * container.diameter + slack)
    half = 0.5 * np.asarray(container.size)
    return below | np.any(np.abs(x[:, :2]) + r[:, None] > half + slack[:, None], axis=1)


def pair_overlaps(x, r) -> tuple:
    """The pairs of spheres at ``x`` ((N, 3) [m]) with radii ``r`` [m] within reach of each other (a k-d tree) and
    their overlap over the smaller radius, δ/min(R_i, R_j) (negative apart): (pairs (P, 2), ratio (P,))."""
    from scipy.spatial import cKDTree

    if len(r) < 2:
        return np.zeros((0, 2), dtype=int), np.zeros(0)
    pairs = cKDTree(x).query_pairs(2 * float(np.max(r)), output_type="ndarray")
    i, j = pairs[:, 0], pairs[:, 1]
    return pairs, (r[i] + r[j] - np.linalg.norm(x[i] - x[j], axis=1)) / np.minimum(r[i], r[j])


def wall_overlap(container, x, r) -> float:
    """The largest overlap of a grain with the container's walls, over its radius (0 without walls)."""
    if container.shape == "none" or not len(r):
        return 0.0
    reach = [r - x[:, 2]]  # the floor
    if container.shape == "cylinder":
        reach.append(np.hypot(x[:, 0], x[:, 1]) + r - 0.5 * container.diameter)
    elif container.shape == "box":
        reach += [np.abs(x[:, k]) + r - 0.5 * container.size[k] for k in (0, 1)]
    worst = np.max(np.max(np.stack(reach), axis=0) / r)
    return float(max(worst, 0.0)) if math.isfinite(worst) else 0.0
