"""Conservation laws and precision: momentum and angular momentum in a many-grain collision, f32 vs f64."""

import numpy as np
import pytest


def _momenta(sim):
    h = sim.state.to_host(("x", "v", "w", "mass", "radius"))
    m = h["mass"][:, None]
    p = (m * h["v"]).sum(axis=0)
    spin = (0.4 * m * h["radius"][:, None] ** 2 * h["w"]).sum(axis=0)
    orbital = np.cross(h["x"], m * h["v"]).sum(axis=0)
    return p, orbital + spin, (m * np.abs(h["v"])).sum()


@pytest.mark.parametrize("pair_list", ["full", "half"])
def test_momentum_conserved_in_many_grain_collision(bed_simulation, random_bed, device, tmp_path, pair_list):
    """Two clusters of 64 grains collide (no gravity, no walls, friction and EPSD2): momentum to 1e-12,
    angular momentum (orbital + spin) to 1e-9 of its scale, with either pair list (the half list's reaction
    torque is derived, not computed from the partner's view)."""
    a = random_bed(64, d_min=1.2e-3, spacing=1.0, speed=0.05, seed=1, origin=(-0.004, 0.0, 0.0))
    b = random_bed(64, d_min=1.2e-3, spacing=1.0, speed=0.05, seed=2, origin=(0.004, 0.0, 0.0005))
    from demwarp.core.grains import GrainSet

    g = GrainSet(np.vstack([a.position, b.position]), np.concatenate([a.radius, b.radius]),
                 np.zeros(128, dtype=np.int32), np.vstack([a.velocity + [1, 0, 0], b.velocity - [1, 0, 0]]),
                 np.vstack([a.angular_velocity, b.angular_velocity]))
    sim = bed_simulation(tmp_path, g, device, gravity=0.0, container="{shape: none}",
                         extra=[f"solver.pair_list={pair_list}"])
    p0, l0, scale = _momenta(sim)
    sim.solver.setup()
    e0 = sim.solver.observables().kinetic_energy
    sim.solver.advance(2000)
    assert sim.solver.observables().kinetic_energy < 0.8 * e0  # the clusters really collided
    p1, l1, _ = _momenta(sim)
    np.testing.assert_allclose(p1, p0, rtol=0, atol=1e-12 * scale)
    l_scale = scale * 0.01
    np.testing.assert_allclose(l1, l0, rtol=0, atol=1e-9 * l_scale)


def test_float32_and_float64_agree(bed_simulation, random_bed, device, tmp_path):
    """The same bed in float32 and float64: positions within 1 µm (0.1 % of a grain) after 500 colliding steps."""
    g = random_bed(125, d_min=1.2e-3, spacing=1.0, speed=0.2, seed=3)
    runs = {}
    for precision in ("float32", "float64"):
        sim = bed_simulation(tmp_path, g, device, precision=precision)
        sim.solver.advance(500)
        runs[precision] = sim.state.to_host(("x",))["x"]
    err = np.abs(runs["float32"] - runs["float64"]).max()
    assert err < 1e-6


def test_float32_restitution(build, collide, scene, device):
    """Chung test 3 in float32: e_out = e_in ± 2e-3 as in float64."""
    c = collide(build(scene("chung_test3_restitution.yaml", "precision=float32"), device), (0, 0, 1), wall=True)
    assert -c.v_after[2] / c.v_before[2] == pytest.approx(0.6, abs=2e-3)


def test_elastic_frictionless_collision_keeps_energy(build, collide, scene, device):
    """e = 1, μ = 0: kinetic energy after the head-on collision equals that before, to 1e-5."""
    sim = build(scene("chung_test1_glass.yaml", "interactions.0.friction=0.0"), device)
    c = collide(sim, (1, 0, 0))
    assert not sim.model.friction
    e0 = np.dot(c.v_before, c.v_before) * 2
    e1 = np.dot(c.v_after, c.v_after) + np.dot(c.v_partner_after, c.v_partner_after)
    assert e1 == pytest.approx(e0, rel=1e-5)


def test_kernel_variant_follows_the_scene(bed_simulation, random_bed, device, tmp_path):
    """Frictionless pairs compile no tangential code; μ_r = 0 everywhere compiles no rolling code
    (docs/design.md §4)."""
    from demwarp.core.model import RollingModel

    g = random_bed(8)
    sim = bed_simulation(tmp_path, g, device, mu=0.0, mu_r=0.0)
    assert not sim.model.friction and sim.model.rolling_model == RollingModel.NONE
    sim = bed_simulation(tmp_path, g, device, mu=0.5, mu_r=0.1, extra=["contact.rolling_model=cdt"])
    assert sim.model.friction and sim.model.rolling_model == RollingModel.CDT
    assert sim.solver.force_kernels != bed_simulation(tmp_path, g, device, mu=0.0, mu_r=0.0).solver.force_kernels
