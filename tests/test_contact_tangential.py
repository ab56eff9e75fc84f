"""Tangential contact: oblique and spinning impacts, Chung & Ooi tests 4-8 and the study's regime (§9.3-9.4).

Sign convention of the tables (docs/physics.md §9.3): ω' > 0 is back-spin, so a sphere moving along +x
on a floor (n = +z) with forward spin ω_y > 0 has ω' = −ω_y; the contact point moves with
V_ct = v_x − R ω_y.
"""

import math

import numpy as np
import pytest

# (ri) values for LIGGGHTS semantics, Al oxide, Δt = 2e-8 (docs/physics.md §9.3, test 4)
TEST4 = {5: (0.950, -16.9, 4.2), 10: (0.701, -202, -0.5), 20: (0.622, -504, -6.8), 30: (0.685, -615, -3.5),
         35: (0.740, -581, 3.7), 45: (0.818, -502, 20.3), 60: (0.895, -355, 48.2), 85: (0.984, -62, 84.8)}


@pytest.mark.parametrize("theta", sorted(TEST4))
def test_chung4_oblique_impact(build, collide, scene, device, theta):
    """Chung test 4: e_t ± 0.01, ω' ± 2 %, rebound angle φ' ± 0.5° against LIGGGHTS semantics (ri)."""
    v, r = 3.9, 0.0025
    vx, vz = v * math.sin(math.radians(theta)), v * math.cos(math.radians(theta))
    c = collide(build(scene("chung_test4_oblique.yaml", f"grains.inline.0.velocity=[{vx!r}, 0.0, {-vz!r}]"), device),
                (0, 0, 1), wall=True)
    e_t = c.v_after[0] / vx
    omega = -c.w_after[1]
    phi = math.degrees(math.atan2(c.v_after[0] - r * c.w_after[1], c.v_after[2]))
    et_ri, w_ri, phi_ri = TEST4[theta]
    assert e_t == pytest.approx(et_ri, abs=0.01)
    assert omega == pytest.approx(w_ri, rel=0.02, abs=0.5)
    assert phi == pytest.approx(phi_ri, abs=0.5)
    if theta > 32.5:  # gross sliding: the rigid-body closed form, 1 %
        mu, e = 0.092, 0.98
        assert e_t == pytest.approx(1 - mu * (1 + e) / math.tan(math.radians(theta)), rel=0.01)
        assert omega == pytest.approx(-2.5 * mu * (1 + e) * vz / r, rel=0.01)


TEST5_STEEL = {1: (0.65, -0.25), 2: (-0.30, -1.64), 3: (-1.02, -2.87), 4: (-1.41, -3.86), 5: (-1.44, -4.60),
               6: (-0.97, -4.98), 7: (0.01, -4.99), 10: (3.01, -4.99)}


@pytest.mark.parametrize("psi1", sorted(TEST5_STEEL))
def test_chung5_tangential_speed(build, collide, scene, device, psi1):
    """Chung test 5 (steel): Ψ₂ ± 0.05 and the spin Rω'/(μv_n) ± 1 % (or 0.01) against LIGGGHTS semantics (ri)."""
    mu, vn, r = 0.3, 5.0, 1e-5
    sc = scene("chung_test5_tangential.yaml", f"grains.inline.0.velocity=[{psi1 * mu * vn!r}, 0.0, -5.0]")
    c = collide(build(sc, device), (0, 0, 1), wall=True)
    psi2 = (c.v_after[0] - r * c.w_after[1]) / (mu * c.v_after[2])
    spin = -r * c.w_after[1] / (mu * vn)
    psi2_ri, spin_ri = TEST5_STEEL[psi1]
    assert psi2 == pytest.approx(psi2_ri, abs=0.05)
    assert spin == pytest.approx(spin_ri, rel=0.01, abs=0.01)
    if psi1 >= 7:  # gross sliding, any material
        assert psi2 == pytest.approx(psi1 - 7, abs=0.05)


def _spin_impact(c, r, w0):
    """β_t = −V'_ct/V_ct and V'_ct/v'_n of a sphere spinning about y onto a plane or a sphere below it."""
    v_ct0 = -r * w0
    v_ct = c.v_after[0] - r * c.w_after[1]
    return -v_ct / v_ct0, (v_ct / v_ct0) * r * w0 / c.v_after[2]


@pytest.mark.parametrize("w0,beta_ri,ratio_ri", [(21.0, -0.766, 16.09), (10.0, -0.508, None)])
def test_chung6_spinning_sphere(build, collide, scene, device, w0, beta_ri, ratio_ri):
    """Chung test 6 (Al alloy): β_t ± 0.01 against LIGGGHTS semantics; the capped dashpot is nearer the rigid line."""
    sc = scene("chung_test6_spin.yaml", f"grains.inline.0.angular_velocity=[0.0, {w0}, 0.0]")
    beta, ratio = _spin_impact(collide(build(sc, device), (0, 0, 1), wall=True), 0.1, w0)
    assert beta == pytest.approx(beta_ri, abs=0.01)
    if ratio_ri is not None:
        assert ratio == pytest.approx(ratio_ri, rel=0.01)
    rigid = 3.5 * 0.4 * 1.5 * 0.2 / (0.1 * w0) - 1
    capped = scene("chung_test6_spin.yaml", f"grains.inline.0.angular_velocity=[0.0, {w0}, 0.0]",
                   "contact.friction_cap=total")
    beta_cap, _ = _spin_impact(collide(build(capped, device), (0, 0, 1), wall=True), 0.1, w0)
    assert abs(beta_cap - rigid) < abs(beta - rigid)


@pytest.mark.parametrize("material", [(7.0e10, 0.33, 2700), (1.2e11, 0.35, 8900)])
def test_chung7_opposite_spins(build, collide, scene, device, material):
    """Chung test 7 (Al alloy, copper): opposite spins give no slip: ω' = ω₀ ± 1e-3, |v_t'| ≤ 1e-3 Rω₀."""
    e, nu, rho = material
    sc = scene("chung_test7_opposite_spins.yaml", f"materials.al_alloy.youngs_modulus={e}",
               f"materials.al_alloy.poisson_ratio={nu}", f"materials.al_alloy.density={rho}")
    c = collide(build(sc, device), (1, 0, 0))
    assert c.w_after[1] / 10.0 == pytest.approx(1.0, abs=1e-3)
    assert c.w_partner_after[1] / -10.0 == pytest.approx(1.0, abs=1e-3)
    assert np.hypot(c.v_after[1], c.v_after[2]) <= 1e-3 * 0.1 * 10.0
    assert -c.v_after[0] / 0.2 == pytest.approx(0.5, abs=5e-3)  # normal restitution e = 0.5


@pytest.mark.parametrize("w0", [10.0, 21.0])
def test_chung8_unequal_spheres(build, collide, scene, device, w0):
    """Chung test 8 (case B): β_t is the test-6 value (same law, sphere target) ± 0.01; the capped dashpot lies
    nearer the rigid-body line 3.5μ(1+e)v_n/(R₁ω₀) − 1, within 3 % of it well inside gross sliding."""
    beta_default = {10.0: -0.508, 21.0: -0.766}[w0]
    sc = scene("chung_test8_unequal.yaml", f"grains.inline.0.angular_velocity=[0.0, {w0}, 0.0]")
    beta, _ = _spin_impact(collide(build(sc, device), (0, 0, 1)), 0.1, w0)
    assert beta == pytest.approx(beta_default, abs=0.01)
    sc = scene("chung_test8_unequal.yaml", f"grains.inline.0.angular_velocity=[0.0, {w0}, 0.0]",
               "contact.friction_cap=total")
    beta_cap, _ = _spin_impact(collide(build(sc, device), (0, 0, 1)), 0.1, w0)
    rigid = 3.5 * 0.4 * 1.5 * 0.2 / (0.1 * w0) - 1
    assert abs(beta_cap - rigid) < abs(beta - rigid)
    if w0 >= 5 * 4.2:  # well inside gross sliding
        assert beta_cap == pytest.approx(rigid, rel=0.03)


STUDY = {30: (0.751, 0.750), 45: (0.714, 0.690), 60: (0.680, 0.660), 75: (0.777, 0.777)}


@pytest.mark.parametrize("theta", sorted(STUDY))
def test_study_regime_oblique(build, collide, scene, device, theta):
    """Study regime (§9.4): e_t ± 0.005 for the uncapped (default) and capped dashpot, averaged over the
    phase of the contact start within a step (about 20 steps per contact)."""
    v, dt = 4.4, 8e-7
    vx, vz = v * math.sin(math.radians(theta)), v * math.cos(math.radians(theta))
    for cap, expect in zip(("spring", "total"), STUDY[theta]):
        e_t, e_n = [], []
        for k in range(4):
            z = 0.0003 + 1e-9 + vz * dt * k / 4
            sc = scene("study_oblique.yaml", f"grains.inline.0.velocity=[{vx!r}, 0.0, {-vz!r}]",
                       f"grains.inline.0.position=[0.0, 0.0, {z!r}]", f"contact.friction_cap={cap}")
            c = collide(build(sc, device), (0, 0, 1), wall=True)
            e_t.append(c.v_after[0] / vx)
            e_n.append(c.v_after[2] / vz)
        assert np.mean(e_t) == pytest.approx(expect, abs=5e-3)
        assert np.mean(e_n) == pytest.approx(0.60, abs=0.01)
