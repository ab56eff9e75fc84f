"""Elastic energy: the effective modulus and the Hertz energy stored in a packing."""

from __future__ import annotations

import numpy as np


def effective_modulus(e1, nu1, e2, nu2) -> float:
    """E* = [(1 − ν₁²)/E₁ + (1 − ν₂²)/E₂]⁻¹ [Pa] (docs/physics.md §1.2)."""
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
