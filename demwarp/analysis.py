"""Bed and crater measures computed from grain arrays (physics.md §12; DESIGN §8). No plotting here.

Every function takes plain arrays in SI units (positions (N, 3) [m], radii (N,) [m]) and the
scene's container, so it works on a live state, a result file or synthetic data alike.
"""

from __future__ import annotations

import math

import numpy as np


def container_area(container) -> float:
    """Cross-section of the container [m²] (cylinder π D²/4, box l_x l_y)."""
    if container.shape == "cylinder":
        return math.pi * container.diameter**2 / 4
    if container.shape == "box":
        return float(container.size[0] * container.size[1])
    raise ValueError(f"no cross-section for a container of shape {container.shape}")


def _inside(xy, container, margin):
    """Mask of points farther than ``margin`` from the container's side walls."""
    if container.shape == "cylinder":
        return np.hypot(xy[:, 0], xy[:, 1]) <= 0.5 * container.diameter - margin
    lx, ly = container.size
    return (np.abs(xy[:, 0]) <= 0.5 * lx - margin) & (np.abs(xy[:, 1]) <= 0.5 * ly - margin)


def column_tops(position, radius, container, cell, margin):
    """Top of the highest grain (z + R) in each column of a square grid of ``cell`` [m] over the
    container, for the columns whose centre lies farther than ``margin`` + ``cell``/2 from the side walls.

    Returns (column centres (M, 2) [m], tops (M,) [m]; NaN for an empty column).
    """
    half = 0.5 * (container.diameter if container.shape == "cylinder" else max(container.size))
    n = max(1, int(math.ceil(2 * half / cell)))
    edges = -half + cell * np.arange(n + 1)
    centres = np.array([(0.5 * (edges[i] + edges[i + 1]), 0.5 * (edges[j] + edges[j + 1]))
                        for j in range(n) for i in range(n)])
    keep = _inside(centres, container, margin + 0.5 * cell)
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
    """Bulk φ = V_grains / (A h_bed) (physics.md §12.3: the study's labels are this value)."""
    return float(np.sum(4.0 / 3.0 * math.pi * radius**3) / (container_area(container) * height))


def core_packing_fraction(position, radius, container, height, margin) -> float:
    """φ in a core region: farther than ``margin`` from the side walls, the floor and the surface at
    ``height``. Grains count by the volume of their sphere when their centre is in the core (an
    estimate, unbiased for a core many grains wide)."""
    if container.shape == "cylinder":
        r = 0.5 * container.diameter - margin
        area = math.pi * r * r
    else:
        area = (container.size[0] - 2 * margin) * (container.size[1] - 2 * margin)
    z_lo, z_hi = margin, height - margin
    if area <= 0 or z_hi <= z_lo:
        raise ValueError("the core region is empty: the bed is too small for the margin")
    inside = _inside(position[:, :2], container, margin) & (position[:, 2] >= z_lo) & (position[:, 2] <= z_hi)
    return float(np.sum(4.0 / 3.0 * math.pi * radius[inside] ** 3) / (area * (z_hi - z_lo)))


#: the share of the impact speed below which a projectile counts as stopped for :func:`final_stop_time`
STOP_FRACTION = 0.01


def final_stop_time(time, velocity, fraction=STOP_FRACTION) -> float:
    """The instant [s] the projectile's vertical velocity reaches zero for good (the study's end of the impact).

    ``time`` (S,) and ``velocity`` (S, 3) start at the first contact, with the impact speed V_p = |v| there. The
    projectile is stopping once its speed stays below ``fraction`` V_p to the end; the instant is the first zero
    of V_z from the last sample at or above ``fraction`` V_p on (the sign change, linearly interpolated between
    samples), or, when V_z does not change sign after it, the first sample of the stop. Jitter at rest, below
    ``fraction`` V_p, can at most bring the instant forward to its own first zero. NaN when the speed does not
    stay below ``fraction`` V_p (the projectile did not stop).
    """
    time = np.asarray(time, dtype=float)
    v = np.asarray(velocity, dtype=float)
    if time.size == 0:
        return float("nan")
    speed = np.linalg.norm(v, axis=1)
    fast = np.nonzero(speed >= fraction * speed[0])[0]
    if fast.size == 0:
        return float(time[0])
    last = int(fast[-1])  # the last sample at or above fraction V_p
    if last + 1 >= time.size:
        return float("nan")
    vz = v[last:, 2]
    change = np.nonzero(np.sign(vz[1:]) != np.sign(vz[:-1]))[0]
    if change.size == 0:
        return float(time[last + 1])
    j = last + int(change[0])
    a, b = v[j, 2], v[j + 1, 2]
    w = a / (a - b) if a != b else 0.0
    return float(time[j] + w * (time[j + 1] - time[j]))


def projectile_metrics(time, position, velocity, contact_force, *, surface_height, radius, mass, gravity,
                       rest_speed) -> dict:
    """The projectile's impact measures of physics.md §12.1 from its sampled trajectory.

    Args:
        time: [s], (S,); position, velocity, contact_force: (S, 3) [m], [m/s], [N] (grains' force on it,
            gravity excluded); surface_height z_s [m]; radius [m]; mass [kg]; gravity g > 0 [m/s²];
            rest_speed [m/s]: below it the projectile counts as at rest.

    Returns a dict (SI): ``t_contact`` (t = 0 of the study: the first sample with a grain force),
    ``penetration_depth`` δ = max y with y = z_s − (z_c − R) (positive downward), ``final_depth`` (y at
    the end), ``rebound`` = z_c(end) − min z_c ≥ 0, ``first_stop_time`` (first V_z ≥ 0 after contact,
    when δ is reached), ``final_stop_time`` (the study's t_c, the instant V_z reaches zero for good: see
    :func:`final_stop_time`; NaN if the projectile does not stop), ``stopping_time`` (from contact until the speed
    stays below ``rest_speed``; NaN if it never does), ``peak_deceleration`` max a_y with a_y = F_c,z/m − g
    (positive upward). The times are from the first contact.
    """
    time = np.asarray(time, dtype=float)
    z = np.asarray(position, dtype=float)[:, 2]
    v = np.asarray(velocity, dtype=float)
    fz = np.asarray(contact_force, dtype=float)[:, 2]
    touching = np.nonzero(np.linalg.norm(np.asarray(contact_force, dtype=float), axis=1) > 0)[0]
    nan = float("nan")
    if touching.size == 0:
        return {"t_contact": nan, "penetration_depth": nan, "final_depth": nan, "rebound": nan,
                "first_stop_time": nan, "final_stop_time": nan, "stopping_time": nan, "peak_deceleration": nan}
    k0 = int(touching[0])
    t0 = time[k0]
    y = surface_height - (z - radius)
    after = slice(k0, None)
    up = np.nonzero(v[k0:, 2] >= 0)[0]
    speed = np.linalg.norm(v, axis=1)
    moving = np.nonzero(speed[k0:] >= rest_speed)[0]
    if moving.size == 0:
        t_rest = t0
    elif k0 + moving[-1] + 1 < len(time):
        t_rest = time[k0 + moving[-1] + 1]
    else:
        t_rest = nan
    return {
        "t_contact": float(t0),
        "final_stop_time": final_stop_time(time[k0:], v[k0:]) - float(t0),
        "penetration_depth": float(np.max(y[after])),
        "final_depth": float(y[-1]),
        "rebound": float(z[-1] - np.min(z[after])),
        "first_stop_time": float(time[k0 + up[0]] - t0) if up.size else nan,
        "stopping_time": float(t_rest - t0),
        "peak_deceleration": float(np.max(fz[after] / mass - gravity)),
    }


def surface_height_map(position, radius, container, cell, margin=0.0):
    """The bed's surface as a height map: the top of the highest grain (z + R) [m] in each square column of
    side ``cell`` [m] (NaN outside the container, within ``margin`` of its walls, or where a column is empty).

    Returns (x centres (n,), y centres (n,), heights (n, n) indexed [iy, ix]) [m] — the study's Fig. 9 top view.
    """
    half = 0.5 * (container.diameter if container.shape == "cylinder" else max(container.size))
    n = max(1, int(math.ceil(2 * half / cell)))
    mids = -half + cell * (np.arange(n) + 0.5)
    ix = np.clip(np.floor((position[:, 0] + half) / cell).astype(int), 0, n - 1)
    iy = np.clip(np.floor((position[:, 1] + half) / cell).astype(int), 0, n - 1)
    tops = np.full(n * n, np.nan)
    np.fmax.at(tops, iy * n + ix, position[:, 2] + radius)
    gx, gy = np.meshgrid(mids, mids)
    inside = _inside(np.column_stack([gx.ravel(), gy.ravel()]), container, margin + 0.5 * cell)
    tops[~inside] = np.nan
    return mids, mids.copy(), tops.reshape(n, n)


def crater_depth(profile_r, profile_h, surface_height) -> float:
    """Depth of the crater [m]: the undisturbed surface height minus the lowest point of the azimuthally
    averaged profile (NaN for an empty profile)."""
    h = np.asarray(profile_h, dtype=float)
    return float(surface_height - np.nanmin(h)) if np.isfinite(h).any() else float("nan")


def _cell_fluctuations(position, velocity, cell, origin):
    """Group grains by cell (side ``cell`` [m], grid corner ``origin``; any dimension) and return (cell indices
    (M, dim), each grain's cell (N,), grains per cell (M,), |u − ū_cell|² per grain (N,))."""
    key = np.floor((np.asarray(position, dtype=float) - origin) / cell).astype(np.int64)
    cells, inverse, counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
    inverse = inverse.reshape(-1)
    u = np.asarray(velocity, dtype=float)
    mean = np.stack([np.bincount(inverse, weights=u[:, k]) / counts for k in range(3)], axis=1)
    fluct = u - mean[inverse]
    return cells, inverse, counts, np.einsum("ij,ij->i", fluct, fluct)


def granular_temperature(position, velocity, cell) -> np.ndarray:
    """θ = (1/3)|u − ū|² per grain [m²/s²] (the study's Eq. 14), with ū the mean velocity of the grains in the
    same cubic cell of side ``cell`` [m] (cells aligned on the origin; a local ensemble, physics.md §12.3)."""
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


def crater_diameter(profile_r, profile_h) -> float:
    """Rim-to-rim crater diameter D_c [m]: twice the radius of the highest point of the azimuthally
    averaged profile outside the crater's lowest point (NaN when the profile has no depression).

    The rim's radius is the vertex of the parabola through the highest ring and its two neighbours (kept
    within them), so D_c does not move in steps of the rings' width."""
    h = np.asarray(profile_h, dtype=float)
    r = np.asarray(profile_r, dtype=float)
    ok = np.isfinite(h)
    if ok.sum() < 3:
        return float("nan")
    r, h = r[ok], h[ok]
    k_min = int(np.argmin(h[: max(1, len(h) // 2)]))
    k_rim = k_min + int(np.argmax(h[k_min:]))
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


# ------------------------------------------------------------------------------------------------
# Literature correlations as printed in the study (physics.md §12.2); ρ is the grain material density.


def froude_inverse(d_p, h, g=9.81) -> float:
    """Fr⁻¹ = D_p g / V_p² = D_p / (2h) (Eq. 1)."""
    return d_p * g / (2 * g * h)


def uehara_crater_diameter(rho_p, rho, mu_rep, d_p, big_h) -> float:
    """D_c = 0.90 (ρ_p/(ρ μ_rep²))^{1/4} D_p^{3/4} H^{1/4} [m] (Eq. 7)."""
    return 0.90 * (rho_p / (rho * mu_rep**2)) ** 0.25 * d_p**0.75 * big_h**0.25


def uehara_depth(rho_p, rho, mu_rep, d_p, big_h) -> float:
    """δ = 0.14 (ρ_p/(ρ μ_rep²))^{1/2} D_p^{2/3} H^{1/3} [m] (Eq. 8)."""
    return 0.14 * (rho_p / (rho * mu_rep**2)) ** 0.5 * d_p ** (2 / 3) * big_h ** (1 / 3)


def katsuragi_durian_constants(rho_p, rho, mu_rep, d_p, m_p, g=9.81):
    """(d_1 [m], κ [N/m]) of Eq. (10): d_1/D_p = (0.25/μ_rep)(ρ_p/ρ), κ D_p/(m_p g) = 12 μ_rep (ρ/ρ_p)^{1/2}."""
    d1 = d_p * 0.25 / mu_rep * rho_p / rho
    kappa = 12 * mu_rep * math.sqrt(rho / rho_p) * m_p * g / d_p
    return d1, kappa


def katsuragi_durian_depth(v_p, m_p, d1, kappa, g=9.81) -> float:
    """Stopping depth of F = −m g + m V²/d_1 + κ y for V(0) = V_p (Eq. 9), with the principal Lambert W:
    2δ/d_1 = 1 + 2 m g/(κ d_1) + W[(2 m V_p² − 2 m g d_1 − κ d_1²)/(κ d_1² e^{1 + 2 m g/(κ d_1)})]."""
    from scipy.special import lambertw

    a = 2 * m_p * g / (kappa * d1)
    arg = (2 * m_p * v_p**2 - 2 * m_p * g * d1 - kappa * d1**2) / (kappa * d1**2 * math.exp(1 + a))
    return 0.5 * d1 * (1 + a + float(np.real(lambertw(arg, 0))))


def seguin_depth(rho_p, rho, d_p, big_h, a=0.37, beta=0.61, lam=0.40) -> float:
    """δ = A D_p (ρ_p/ρ)^β (H/D_p)^λ [m] (Eq. 11; the study's Fig. 2(b) uses A, β, λ = 0.36, 0.59, 0.36)."""
    return a * d_p * (rho_p / rho) ** beta * (big_h / d_p) ** lam


def goldman_time(rho_p, rho, d_p, g=9.81) -> float:
    """t_o = (ρ_p/ρ)^{1/4} [D_p/(2g)]^{1/2} [s] (Goldman & Umbanhowar; the reading of physics.md §12.3)."""
    return (rho_p / rho) ** 0.25 * math.sqrt(d_p / (2 * g))


def spin_for_ratio(ratio, v_p, d_p) -> float:
    """|ω| [rad/s] giving K_ω/K_v = ``ratio`` for a solid sphere: |ω| = (V_p/D_p)·sqrt(10 ratio) (§12.1)."""
    return v_p / d_p * math.sqrt(10 * ratio)


def spin_ratio(omega, v_p, d_p) -> float:
    """K_ω/K_v = D_p²|ω|²/(10 V_p²) of a solid sphere (§12.1)."""
    return d_p**2 * float(np.dot(omega, omega)) / (10 * v_p**2)


def revolution_angle(time, angular_velocity, axis) -> float:
    """α = ∫ ω·ŝ dt in degrees (trapezoidal), ŝ the unit spin axis (§12.1; the study's α_y is about our z)."""
    s = np.asarray(axis, dtype=float)
    s = s / np.linalg.norm(s)
    w = np.asarray(angular_velocity, dtype=float) @ s
    t = np.asarray(time, dtype=float)
    return float(np.degrees(np.sum(0.5 * (w[1:] + w[:-1]) * np.diff(t))))


def vertical_deceleration(contact_force_z, mass, gravity) -> np.ndarray:
    """a_y(t) = F_c,z/m_p − g [m/s²], positive upward (physics.md §12.1; the study's Eq. 2 with F_p/m_p)."""
    return np.asarray(contact_force_z, dtype=float) / mass - gravity


def inertial_deceleration(a_y, penetration, kappa, mass, gravity) -> np.ndarray:
    """a_y,inertial = a_y + g − (κ/m_p) y (the study's Eq. 13): the part of the drag left after the
    depth-proportional friction κ y; the Katsuragi–Durian model makes it V²/d_1."""
    return np.asarray(a_y, dtype=float) + gravity - kappa / mass * np.asarray(penetration, dtype=float)


def effective_modulus(e1, nu1, e2, nu2) -> float:
    """E* = [(1 − ν₁²)/E₁ + (1 − ν₂²)/E₂]⁻¹ [Pa] (physics.md §1.2)."""
    return 1.0 / ((1 - nu1**2) / e1 + (1 - nu2**2) / e2)


def hertz_energy(position, radius, e_star, *, floor_e_star=None) -> float:
    """Elastic energy [J] stored in the Hertz contacts of one grain material: Σ (8/15) E* sqrt(R*) δ^{5/2} over the
    overlapping pairs (R* = R_i R_j/(R_i + R_j)), plus the contacts with the plane z = 0 (R* = R_i, modulus
    ``floor_e_star``) when given. Pairs are found with a k-d tree (scipy)."""
    from scipy.spatial import cKDTree

    x = np.asarray(position, dtype=float)
    r = np.asarray(radius, dtype=float)
    pairs = cKDTree(x).query_pairs(2 * float(r.max()), output_type="ndarray")
    energy = 0.0
    if len(pairs):
        i, j = pairs[:, 0], pairs[:, 1]
        delta = r[i] + r[j] - np.linalg.norm(x[i] - x[j], axis=1)
        touch = delta > 0
        r_star = r[i] * r[j] / (r[i] + r[j])
        energy += float(np.sum(8.0 / 15.0 * e_star * np.sqrt(r_star[touch]) * delta[touch] ** 2.5))
    if floor_e_star is not None:
        delta = r - x[:, 2]
        touch = delta > 0
        energy += float(np.sum(8.0 / 15.0 * floor_e_star * np.sqrt(r[touch]) * delta[touch] ** 2.5))
    return energy
