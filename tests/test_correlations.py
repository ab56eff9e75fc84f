"""The study's literature correlations against the worked values of docs/physics.md §12.4 (relative 1e-3)."""

import math

import numpy as np
import pytest

from demwarp import analysis as a

D_P, RHO_P, RHO, G = 0.015, 7865.0, 2600.0, 9.81
M_P = RHO_P * math.pi / 6 * D_P**3


@pytest.mark.parametrize("mu,d1,kappa", [(0.52, 0.02181, 32.61), (0.60, 0.01891, 37.63)])
def test_katsuragi_durian_constants(mu, d1, kappa):
    """d_1 and κ of Eq. (10)."""
    got = a.katsuragi_durian_constants(RHO_P, RHO, mu, D_P, M_P, G)
    assert got[0] == pytest.approx(d1, rel=1e-3) and got[1] == pytest.approx(kappa, rel=1e-3)


@pytest.mark.parametrize("mu,h,delta", [(0.52, 0.1, 0.01912), (0.52, 1.0, 0.03298), (0.60, 0.1, 0.01718),
                                        (0.60, 1.0, 0.02947)])
def test_katsuragi_durian_depth(mu, h, delta):
    """Eq. (9) with the Lambert W, and the same depth by integrating Eq. (2) directly."""
    d1, kappa = a.katsuragi_durian_constants(RHO_P, RHO, mu, D_P, M_P, G)
    v = math.sqrt(2 * G * h)
    got = a.katsuragi_durian_depth(v, M_P, d1, kappa, G)
    assert got == pytest.approx(delta, rel=1e-3)
    # integrate m y'' = m g − m y'²/d_1 − κ y (y down) until y' = 0
    y, u, dt = 0.0, v, 1e-6
    while u > 0:
        acc = G - u * u / d1 - kappa * y / M_P
        u += acc * dt
        y += u * dt
    assert y == pytest.approx(got, rel=2e-3)


@pytest.mark.parametrize("mu,h,dc,delta", [(0.52, 0.1, 0.0397, 0.0132), (0.52, 1.0, 0.0705, 0.0285),
                                           (0.60, 0.1, 0.0369, 0.0115), (0.60, 1.0, 0.0657, 0.0247)])
def test_uehara(mu, h, dc, delta):
    """Eqs. (7) and (8), to the printed digits (half a unit of the fourth decimal)."""
    assert a.uehara_crater_diameter(RHO_P, RHO, mu, D_P, h) == pytest.approx(dc, abs=5e-5)
    assert a.uehara_depth(RHO_P, RHO, mu, D_P, h) == pytest.approx(delta, abs=5e-5)


def test_seguin_goldman_froude_and_spin():
    """Eq. (11) central and lower constants, t_o, Fr⁻¹ and the spin needed for K_ω/K_v (§12.1, §12.4)."""
    assert a.seguin_depth(RHO_P, RHO, D_P, 0.1) == pytest.approx(0.0233, abs=5e-5)
    assert a.seguin_depth(RHO_P, RHO, D_P, 1.0) == pytest.approx(0.0585, abs=5e-5)
    assert a.seguin_depth(RHO_P, RHO, D_P, 0.1, 0.36, 0.59, 0.36) == pytest.approx(0.0205, abs=5e-5)
    assert a.seguin_depth(RHO_P, RHO, D_P, 1.0, 0.36, 0.59, 0.36) == pytest.approx(0.0471, abs=5e-5)
    assert a.goldman_time(RHO_P, RHO, D_P, G) == pytest.approx(0.03647, rel=1e-3)
    assert a.froude_inverse(D_P, 0.1) == pytest.approx(0.075) and a.froude_inverse(D_P, 1.0) == pytest.approx(0.0075)
    v = math.sqrt(2 * G * 0.1)
    for ratio, w in ((0.1, 93.4), (1.0, 295.3), (2.0, 417.6)):
        assert a.spin_for_ratio(ratio, v, D_P) == pytest.approx(w, rel=1e-3)
        assert a.spin_ratio([0.0, 0.0, w], v, D_P) == pytest.approx(ratio, rel=2e-3)


def test_revolution_angle():
    """α of a constant spin of 2π rad/s about z for 0.5 s is 180°; about another axis it is 0."""
    t = np.linspace(0, 0.5, 101)
    w = np.tile([0.0, 0.0, 2 * math.pi], (101, 1))
    assert a.revolution_angle(t, w, [0, 0, 1]) == pytest.approx(180.0)
    assert a.revolution_angle(t, w, [1, 0, 0]) == pytest.approx(0.0)


def test_inertial_deceleration_of_the_drag_model():
    """For a trajectory of the drag model (Eq. 2), a_y,inertial (Eq. 13) equals V²/d_1 at every instant."""
    d1, kappa = a.katsuragi_durian_constants(RHO_P, RHO, 0.6, D_P, M_P, G)
    y, u, dt = 0.0, math.sqrt(2 * G * 0.1), 1e-5
    ys, us, forces = [], [], []
    while u > 0:
        drag = M_P * u * u / d1 + kappa * y  # upward drag = contact force F_c,z
        ys.append(y), us.append(u), forces.append(drag)
        u += (G - drag / M_P) * dt
        y += u * dt
    a_y = a.vertical_deceleration(np.array(forces), M_P, G)
    np.testing.assert_allclose(a.inertial_deceleration(a_y, np.array(ys), kappa, M_P, G), np.array(us) ** 2 / d1,
                               rtol=1e-9, atol=1e-9)
