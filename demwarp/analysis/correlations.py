"""Literature correlations as printed in the study (docs/physics.md §12.2); ρ is the grain material
density."""

from __future__ import annotations

import math

import numpy as np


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
    """t_o = (ρ_p/ρ)^{1/4} [D_p/(2g)]^{1/2} [s] (Goldman & Umbanhowar; the reading of docs/physics.md §12.3)."""
    return (rho_p / rho) ** 0.25 * math.sqrt(d_p / (2 * g))
