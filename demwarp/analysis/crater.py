"""The crater: the surface height map (the study's Fig. 9), the azimuthal profile, its depth and diameter
(docs/physics.md §12)."""

from __future__ import annotations

import math

import numpy as np

from .bed import column_tops, half_width, inside_walls


def surface_height_map(position, radius, container, cell, margin=0.0):
    """The bed's surface as a height map: the top of the highest grain (z + R) [m] in each square column of
    side ``cell`` [m] (NaN outside the container, within ``margin`` of its walls, or where a column is empty; a
    container without side walls is covered as far as its grains reach).

    Returns (x centres (n,), y centres (n,), heights (n, n) indexed [iy, ix]) [m] — the study's Fig. 9 top view.
    """
    half = half_width(container, position, cell)
    n = max(1, int(math.ceil(2 * half / cell)))
    mids = -half + cell * (np.arange(n) + 0.5)
    ix = np.clip(np.floor((position[:, 0] + half) / cell).astype(int), 0, n - 1)
    iy = np.clip(np.floor((position[:, 1] + half) / cell).astype(int), 0, n - 1)
    tops = np.full(n * n, np.nan)
    np.fmax.at(tops, iy * n + ix, position[:, 2] + radius)
    gx, gy = np.meshgrid(mids, mids)
    inside = inside_walls(np.column_stack([gx.ravel(), gy.ravel()]), container, margin + 0.5 * cell)
    tops[~inside] = np.nan
    return mids, mids.copy(), tops.reshape(n, n)


def crater_depth(profile_r, profile_h, surface_height) -> float:
    """Depth of the crater [m]: the undisturbed surface height minus the lowest point of the azimuthally
    averaged profile (NaN for an empty profile)."""
    h = np.asarray(profile_h, dtype=float)
    return float(surface_height - np.nanmin(h)) if np.isfinite(h).any() else float("nan")


def crater_profile(position, radius, container, *, cell, margin, bin_width, centre=(0.0, 0.0)):
    """Azimuthally averaged surface profile about the impact axis: the mean column top (see
    :func:`column_tops`) in annuli of ``bin_width`` [m]. Returns (annulus mid-radii, heights) [m]."""
    centres, tops = column_tops(position, radius, container, cell, margin)
    ok = np.isfinite(tops)
    rho = np.hypot(centres[ok, 0] - centre[0], centres[ok, 1] - centre[1])
    nbins = max(1, int(np.ceil(rho.max() / bin_width))) if rho.size else 0
    idx = np.minimum((rho / bin_width).astype(int), nbins - 1)
    heights = np.full(nbins, np.nan)
    for b in range(nbins):
        sel = idx == b
        if sel.any():
            heights[b] = tops[ok][sel].mean()
    return (np.arange(nbins) + 0.5) * bin_width, heights


def bed_crater_profile(position, radius, container, *, centre, d_max):
    """The profile the impact stage measures a crater on: :func:`crater_profile` about ``centre`` (x, y) [m] with
    columns, wall margin and rings all of the largest grain diameter ``d_max`` [m]. Returns (radii, heights) [m]."""
    return crater_profile(position, radius, container, cell=d_max, margin=d_max, bin_width=d_max, centre=centre)


def bed_crater_diameter(position, radius, container, *, centre, d_max) -> float:
    """D_c [m] of a bed as the impact stage measures it: :func:`crater_diameter` of :func:`bed_crater_profile`."""
    return crater_diameter(*bed_crater_profile(position, radius, container, centre=centre, d_max=d_max))


def crater_level_diameter(profile_r, profile_h, surface_height) -> float:
    """The crater's diameter at the undisturbed surface [m]: twice the radius at which the azimuthally averaged
    profile, going outward from the crater's lowest point, first comes back up to ``surface_height`` [m]
    (linear between rings). Where the rim is low and wide (a loose bed that compacts more than it heaves) it does
    not depend on where the ejecta's crest lies, as :func:`crater_diameter` does. NaN where the profile has no
    depression below the surface or never comes back up to it."""
    h = np.asarray(profile_h, dtype=float)
    r = np.asarray(profile_r, dtype=float)
    ok = np.isfinite(h)
    r, h = r[ok], h[ok]
    if h.size < 2:
        return float("nan")
    k_min = int(np.argmin(h[: max(1, len(h) // 2)]))
    if h[k_min] >= surface_height:
        return float("nan")
    up = np.nonzero(h[k_min:] >= surface_height)[0]
    if not up.size:
        return float("nan")
    k = k_min + int(up[0])
    f = (surface_height - h[k - 1]) / (h[k] - h[k - 1])
    return float(2 * (r[k - 1] + f * (r[k] - r[k - 1])))


#: rings outward that a rim must stand above (a bump of the crater's slope is passed within them)
RIM_RINGS = 3
#: a ring of those no higher than the rim by this many ring widths does not count as higher: a flat ejecta
#: blanket (a crater half as wide as its container) is level within its rings' noise, and a crest of it that a
#: farther ring tops by a few 10 µm is still the rim
RIM_TOLERANCE = 0.1


def crater_diameter(profile_r, profile_h) -> float:
    """Rim-to-rim crater diameter D_c [m]: twice the radius of the rim of the azimuthally averaged profile, the first
    ring outside the crater's lowest point that stands above the next ring and, within :data:`RIM_TOLERANCE`,
    the next :data:`RIM_RINGS` rings outward while they stay above the crater's mid-height (halfway between the lowest point and the rim: the crest of the ejecta, not
    a pile the ejecta made farther out, at a wall, nor a bump of the crater's floor), or the highest ring outside the
    lowest point where there is no such crest (NaN when the profile has no depression).

    The rim's radius is the vertex of the parabola through the rim's ring and its two neighbours (kept within
    them), so D_c does not move in steps of the rings' width."""
    h = np.asarray(profile_h, dtype=float)
    r = np.asarray(profile_r, dtype=float)
    ok = np.isfinite(h)
    if ok.sum() < 3:
        return float("nan")
    r, h = r[ok], h[ok]
    k_min = int(np.argmin(h[: max(1, len(h) // 2)]))
    tol = RIM_TOLERANCE * (r[1] - r[0])
    # (outside a rim lies the ejecta blanket, above the crater's mid-height: a bump of a noisy bottom, a ring of a
    # few columns near the axis, has the crater's floor again just outside it)
    crests = [k for k in range(k_min + 1, len(h) - RIM_RINGS) if h[k] > h[k - 1] and h[k] >= h[k + 1]
              and h[k] >= h[k + 1: k + 1 + RIM_RINGS].max() - tol
              and h[k + 1: k + 1 + RIM_RINGS].min() > 0.5 * (h[k] + h[k_min])]
    k_rim = crests[0] if crests else k_min + int(np.argmax(h[k_min:]))
    if k_rim == k_min or h[k_rim] <= h[k_min]:
        return float("nan")
    return float(2 * _peak_position(r, h, k_rim))


def _peak_position(x, y, k) -> float:
    """The abscissa of the vertex of the parabola through (x, y) at k − 1, k, k + 1, clipped to [x_{k−1}, x_{k+1}];
    x[k] where k is at an end or the three points do not bend downwards."""
    if k == 0 or k == len(x) - 1:
        return float(x[k])
    (x1, x2, x3), (y1, y2, y3) = x[k - 1: k + 2], y[k - 1: k + 2]
    den = (x2 - x1) * (y2 - y3) - (x2 - x3) * (y2 - y1)
    curvature = (y3 - y2) / (x3 - x2) - (y2 - y1) / (x2 - x1)
    if den == 0 or curvature >= 0:
        return float(x2)
    vertex = x2 - 0.5 * ((x2 - x1) ** 2 * (y2 - y3) - (x2 - x3) ** 2 * (y2 - y1)) / den
    return float(min(max(vertex, x1), x3))
