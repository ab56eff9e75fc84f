"""Normal contact: mixing rules, elastic Hertz impacts and damped restitution (docs/physics.md §1-2, §9.1-9.2)."""

import math

import numpy as np
import pytest

from demwarp.core.model import damping_beta, effective_modulus, effective_shear_modulus, hertz_time, rayleigh_time


def test_mixing_matches_study_table():
    """E*, G*, β, E*/G* and the grain masses of docs/physics.md §1.4 to 1e-4."""
    sand, steel, wall = (1e8, 0.3), (2e10, 0.3), (2e11, 0.3)
    expect = {(sand, sand): (5.4945e7, 1.1312e7), (sand, steel): (1.0934e8, 2.2512e7),
              (sand, wall): (1.0984e8, 2.2613e7), (steel, wall): (1.9980e10, 4.1135e9)}
    for (a, b), (e_star, g_star) in expect.items():
        assert effective_modulus(*a, *b) == pytest.approx(e_star, rel=1e-4)
        assert effective_shear_modulus(*a, *b) == pytest.approx(g_star, rel=1e-4)
        assert effective_modulus(*a, *b) / effective_shear_modulus(*a, *b) == pytest.approx(4.857, rel=1e-4)
    assert damping_beta(0.6) == pytest.approx(-0.160493, rel=1e-5)
    assert 2 * math.sqrt(5 / 6) * abs(damping_beta(0.6)) == pytest.approx(0.29302, rel=1e-4)
    for d, m in ((0.6e-3, 2.9405e-7), (1.0e-3, 1.3614e-6), (1.4e-3, 3.7356e-6)):
        assert 2600 * math.pi / 6 * d**3 == pytest.approx(m, rel=1e-4)


def test_time_step_numbers_match_study():
    """Rayleigh times and Hertz contact times of docs/physics.md §8.3 to 1e-3."""
    assert rayleigh_time(0.3e-3, 2600, 1e8, 0.3) == pytest.approx(8.37e-6, rel=1e-3)
    assert rayleigh_time(0.7e-3, 2600, 1e8, 0.3) == pytest.approx(1.954e-5, rel=1e-3)
    assert rayleigh_time(7.5e-3, 7865, 2e10, 0.3) == pytest.approx(2.574e-5, rel=1e-3)
    m_g = 2600 * math.pi / 6 * (0.6e-3) ** 3
    assert hertz_time(m_g, 0.2885e-3, 1.0934e8, 4.4) == pytest.approx(1.62e-5, rel=3e-3)


def _elastic(m_eff, r_eff, e_eff, v):
    d = (15 * m_eff * v * v / (16 * e_eff * math.sqrt(r_eff))) ** 0.4
    return d, 4 / 3 * e_eff * math.sqrt(r_eff) * d**1.5, 2.868 * (m_eff**2 / (r_eff * e_eff**2 * v)) ** 0.2


@pytest.mark.parametrize("material", ["glass", "limestone"])
def test_chung1_elastic_spheres(build, collide, scene, device, material):
    """Chung test 1: δ_max, F_max (0.5 %) and t_c (1 %) of two identical spheres at v_rel = 20 m/s."""
    props = {"glass": (4.8e10, 0.20, 2800, (274.1e-6, 10.70e3, 40.3e-6)),
             "limestone": (2.0e10, 0.25, 2500, (368.3e-6, 7.11e3, 54.2e-6))}
    e, nu, rho, expect = props[material]
    sc = scene("chung_test1_glass.yaml", f"materials.glass.youngs_modulus={e}", f"materials.glass.poisson_ratio={nu}",
               f"materials.glass.density={rho}")
    c = collide(build(sc, device), (1, 0, 0))
    assert c.max_overlap == pytest.approx(expect[0], rel=5e-3)
    assert c.max_force == pytest.approx(expect[1], rel=5e-3)
    assert c.duration == pytest.approx(expect[2], rel=1e-2)
    m = rho * 4 / 3 * math.pi * 0.01**3
    d, f, t = _elastic(m / 2, 0.005, e / (2 * (1 - nu * nu)), 20.0)
    assert c.max_overlap == pytest.approx(d, rel=5e-3) and c.max_force == pytest.approx(f, rel=5e-3)
    assert c.duration == pytest.approx(t, rel=1e-2)
    assert np.linalg.norm(c.v_after) == pytest.approx(10.0, rel=1e-4)  # elastic: no energy lost


@pytest.mark.parametrize("material,props,expect", [
    ("al", (7.0e10, 0.30, 2699), (49.72e-6, 11.37e3, 732e-6)),
    ("mg", (4.0e10, 0.35, 1800), (52.12e-6, 7.23e3, 767e-6)),
])
def test_chung2_sphere_on_rigid_plane(build, collide, scene, device, material, props, expect):
    """Chung test 2: δ_max, F_max (0.5 %), t_c (1 %) of a sphere on a rigid plane at 0.2 m/s."""
    e, nu, rho = props
    sc = scene("chung_test2_al.yaml", f"materials.al_alloy.youngs_modulus={e}",
               f"materials.al_alloy.poisson_ratio={nu}", f"materials.al_alloy.density={rho}")
    c = collide(build(sc, device), (0, 0, 1), wall=True)
    assert c.max_overlap == pytest.approx(expect[0], rel=5e-3)
    assert c.max_force == pytest.approx(expect[1], rel=5e-3)
    assert c.duration == pytest.approx(expect[2], rel=1e-2)
    assert c.v_after[2] == pytest.approx(0.2, rel=1e-4)  # elastic rebound


LIMIT_FORCE_ON = {0.1: 0.253, 0.2: 0.325, 0.3: 0.397, 0.4: 0.472, 0.5: 0.550, 0.6: 0.632, 0.7: 0.718, 0.8: 0.808,
                  0.9: 0.902, 1.0: 1.0}


@pytest.mark.parametrize("limit_force", [False, True])
@pytest.mark.parametrize("e_in", [0.1, 0.2, 0.4, 0.6, 0.8, 0.9, 1.0])
def test_chung3_restitution(build, collide, scene, device, e_in, limit_force):
    """Chung test 3: v_out/v_in = e_in ± 2e-3 with limit_force off; the docs/physics.md §2.4 table ± 0.005 with it
    on."""
    sc = scene("chung_test3_restitution.yaml", f"interactions.0.restitution={e_in}",
               f"contact.limit_force={'true' if limit_force else 'false'}")
    c = collide(build(sc, device), (0, 0, 1), wall=True)
    e_out = -c.v_after[2] / c.v_before[2]
    if limit_force:
        assert e_out == pytest.approx(LIMIT_FORCE_ON[e_in], abs=5e-3)
    else:
        assert e_out == pytest.approx(e_in, abs=2e-3)


def test_chung3_cast_iron_and_elastic_scale(build, collide, scene, device):
    """Chung test 3, cast iron: e_out = 0.6 and, elastic, δ_max = 17.19 µm, F_max = 507 N, t_c = 12.98 µs."""
    iron = ["materials.al_oxide.youngs_modulus=1.0e11", "materials.al_oxide.poisson_ratio=0.25",
            "materials.al_oxide.density=7000", "materials.rigid.youngs_modulus=1.0e18"]
    c = collide(build(scene("chung_test3_restitution.yaml", *iron), device), (0, 0, 1), wall=True)
    assert -c.v_after[2] / c.v_before[2] == pytest.approx(0.6, abs=2e-3)
    c = collide(build(scene("chung_test3_restitution.yaml", *iron, "interactions.0.restitution=1.0"), device),
                (0, 0, 1), wall=True)
    assert c.max_overlap == pytest.approx(17.19e-6, rel=5e-3)
    assert c.max_force == pytest.approx(507, rel=5e-3)
    assert c.duration == pytest.approx(12.98e-6, rel=1e-2)


def test_study_restitution_grain_projectile(build, collide, scene, device):
    """At Δt = 8e-7 s a 0.6 mm grain on the projectile at 4.4 m/s rebounds with e = 0.6009 ± 0.001 (§9.1)."""
    c = collide(build(scene("study_restitution.yaml"), device), (0, 0, 1))
    assert -c.v_after[2] / c.v_before[2] == pytest.approx(0.6009, abs=1e-3)


def test_study_restitution_grain_pair(build, collide, scene, device):
    """At Δt = 8e-7 s two 0.6 mm grains at 1 m/s rebound with e = 0.6025 ± 0.001 (§9.1)."""
    sc = scene("study_restitution.yaml", "grains.inline.0.position=[0.0, 0.0, 0.0006]",
               "grains.inline.0.velocity=[0.0, 0.0, -0.5]", "grains.inline.1.radius=0.0003",
               "grains.inline.1.material=sand", "grains.inline.1.velocity=[0.0, 0.0, 0.5]")
    c = collide(build(sc, device), (0, 0, 1))
    assert (c.v_after[2] - c.v_partner_after[2]) / -1.0 == pytest.approx(-0.6025, abs=1e-3)


def test_tensile_phase_without_limit_force(build, scene, device):
    """With limit_force off F_n turns attractive near the end of a damped contact (§2.4); with it on, never."""
    for limit, expect_negative in (("false", True), ("true", False)):
        sim = build(scene("study_restitution.yaml", f"contact.limit_force={limit}"), device)
        s = sim.solver
        s.setup()
        fz = []
        for _ in range(60):
            s.advance(1)
            fz.append(float(sim.state.f.numpy()[sim.state.order()[0]][2]))
        assert (min(fz) < 0) == expect_negative
