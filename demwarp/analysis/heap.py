"""Heap measures: the angle of repose of a pile on a floor from its free surface (docs/physics.md §9.6).

The free surface is the top of the highest grain in each square column (:func:`demwarp.analysis.bed.column_tops`
without side walls). Two estimates, as a granular lab gives them:

- **the flank fit**: in each of ``sectors`` azimuthal sectors about the heap's axis, a straight line through the
  column tops whose height lies between ``low`` and ``high`` of the heap's height; the angle is atan of its slope,
  and its uncertainty the standard deviation over the sectors (the heap's own roughness and asymmetry);
- **H/R**: atan((H − h_f)/R) with H the heap's height above the floor and R the radius at which the surface comes
  down to h_f = 1.5 d, d the largest grain diameter (the foot: a layer of grains, a glued base's included, reaches d
  at most, so a foot at d itself would be decided by rounding), the median over the sectors.

Arrays in SI: positions (N, 3) [m], radii (N,) [m]; angles in degrees.
"""

from __future__ import annotations

import math

import numpy as np

from .bed import column_tops

#: the foot's height h_f in largest grain diameters (above one layer of grains)
FOOT_DIAMETERS = 1.5


def heap_surface(position, radius, container, cell, centre=None):
    """The heap's free surface: (ρ (M,) [m] distance of each column centre from the axis, θ (M,) [rad] its azimuth,
    top (M,) [m]), the columns that hold a grain; ``centre`` (x, y) [m] of the axis (default: the column of the
    highest top)."""
    centres, tops = column_tops(position, radius, container, cell, 0.0)
    ok = np.isfinite(tops)
    centres, tops = centres[ok], tops[ok]
    if tops.size == 0:
        raise ValueError("no grain on the floor: there is no heap to measure")
    if centre is None:
        centre = centres[int(np.argmax(tops))]
    d = centres - np.asarray(centre, dtype=float)
    return np.hypot(d[:, 0], d[:, 1]), np.arctan2(d[:, 1], d[:, 0]), tops


def angle_of_repose(position, radius, container, *, cell, centre=None, sectors=8, low=0.2, high=0.8) -> dict:
    """The angle of repose of a heap on a floor [degree] (the module's docstring).

    Returns a dict: ``angle_of_repose`` (the flank fit, mean over the sectors), ``angle_of_repose_sd`` (their
    standard deviation), ``angle_height_ratio`` (atan((H − h_f)/R)), ``heap_height`` H [m] and ``heap_radius`` R [m];
    ValueError where the surface holds too few columns for a fit (a heap narrower than a few ``cell``)."""
    rho, theta, top = heap_surface(position, radius, container, cell, centre)
    d_max = 2.0 * float(np.max(radius))
    height = float(top.max())
    edge = np.arange(sectors + 1) * (2 * math.pi / sectors) - math.pi
    angles, radii = [], []
    for k in range(sectors):
        sel = (theta >= edge[k]) & (theta < edge[k + 1])
        r, h = rho[sel], top[sel]
        flank = (h >= low * height) & (h <= high * height)
        if np.count_nonzero(flank) >= 3 and np.ptp(r[flank]) > 0:
            slope = np.polyfit(r[flank], h[flank], 1)[0]
            angles.append(math.degrees(math.atan(abs(slope))))
        foot = r[h > FOOT_DIAMETERS * d_max]
        if foot.size:
            radii.append(float(foot.max()))
    if len(angles) < max(2, sectors // 2):
        raise ValueError(f"the heap's flank holds too few columns of {cell:g} m for a fit in {sectors} sectors "
                         f"({len(angles)} fitted): use a smaller cell or a larger heap")
    r_heap = float(np.median(radii))
    return {"angle_of_repose": float(np.mean(angles)), "angle_of_repose_sd": float(np.std(angles, ddof=1)),
            "angle_height_ratio": math.degrees(math.atan2(height - FOOT_DIAMETERS * d_max, r_heap)),
            "heap_height": height,
            "heap_radius": r_heap}
