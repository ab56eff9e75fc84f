"""The projectile: its contacts against brute force, momentum with the reactions, and the impact measures."""

import math
from pathlib import Path

import numpy as np
import pytest

from demwarp import analysis
from demwarp.core.projectile import Projectiles

ROOT = Path(__file__).resolve().parents[1]


def _with_projectile(sim, x, v, w, radius=0.004, density=7865.0):
    pj = Projectiles([x], [v], [w], [radius], [1], [density], len(sim.model.walls),
                     sim.state.scalar, sim.device)
    sim.solver.add_projectiles(pj, sample_every=1)
    return pj


def test_projectile_contacts_equal_brute_force(bed_simulation, random_bed, device, tmp_path):
    """The grains in contact with the projectile are exactly those a brute-force distance test finds."""
    g = random_bed(512, d_min=1.0e-3, d_max=1.4e-3, spacing=1.0, speed=0.0)
    sim = bed_simulation(tmp_path, g, device, gravity=0.0, container="{shape: none}",
                         extra=["solver.max_overlap_ratio=1.0"])
    top = np.percentile(g.position[:, 2] + g.radius, 90)
    pj = _with_projectile(sim, [0.0, 0.0, top + 0.01 - 0.2e-3], [0.0, 0.0, -0.5], [0.0, 0.0, 0.0], radius=0.01)
    sim.solver.advance(1)
    h = sim.state.to_host(("x", "radius"))
    gap = np.linalg.norm(h["x"] - pj.x.numpy()[0], axis=1) - (h["radius"] + 0.01)
    expected = set(np.nonzero(gap < 0)[0].tolist())
    spring = sim.contacts.history_rows(sim.state)["projectile_spring_t"][:, 0]  # (stable-id order)
    found = set(np.nonzero(np.linalg.norm(spring, axis=1) > 0)[0].tolist())
    assert len(expected) > 5
    assert found == expected


def test_momentum_conserved_with_projectile(bed_simulation, random_bed, device, tmp_path):
    """A spinning projectile ploughs through free grains (no gravity, no walls): linear and angular
    momentum of grains + projectile are conserved (the reactions on the projectile are right)."""
    g = random_bed(216, d_min=1.2e-3, spacing=1.0, speed=0.0)
    sim = bed_simulation(tmp_path, g, device, gravity=0.0, container="{shape: none}")
    top = g.position[:, 2].max()
    pj = _with_projectile(sim, [0.0, 0.0, top + 0.0045], [0.2, 0.0, -1.0], [30.0, -20.0, 50.0])

    def momenta():
        h = sim.state.to_host(("x", "v", "w", "mass", "radius"))
        m = h["mass"][:, None]
        mp = float(pj.mass.numpy()[0])
        xp, vp, wp_ = (a.numpy()[0].astype(float) for a in (pj.x, pj.v, pj.w))
        p = (m * h["v"]).sum(axis=0) + mp * vp
        ang = (np.cross(h["x"], m * h["v"]) + 0.4 * m * h["radius"][:, None] ** 2 * h["w"]).sum(axis=0)
        ang += np.cross(xp, mp * vp) + 0.4 * mp * 0.004**2 * wp_
        return p, ang, mp * np.linalg.norm(vp)

    p0, l0, scale = momenta()
    sim.solver.advance(1500)
    p1, l1, _ = momenta()
    assert sim.solver.observables().kinetic_energy > 1e-9  # the grains (at rest before) were hit
    np.testing.assert_allclose(p1, p0, rtol=0, atol=1e-11 * scale)
    np.testing.assert_allclose(l1, l0, rtol=0, atol=1e-9 * scale * 0.01)


def test_projectile_metrics_on_a_synthetic_trajectory():
    """δ, final depth, rebound, first stop, t_c and the peak deceleration of a known trajectory."""
    g, m, r, z_s = 9.81, 0.01, 0.005, 0.1
    t = np.arange(0, 0.2, 1e-4)
    v0, a = 2.0, 100.0  # constant deceleration from contact at t = 0.02 s until stop, then rest
    tc, t_stop = 0.02, 0.02 + v0 / a
    z = np.where(t < tc, z_s + r + v0 * (tc - t), z_s + r - (v0 * (t - tc) - 0.5 * a * (t - tc) ** 2))
    z = np.where(t > t_stop, z_s + r - v0**2 / (2 * a), z)
    vz = np.where(t < tc, -v0, np.where(t < t_stop, -v0 + a * (t - tc), 0.0))
    fz = np.where((t >= tc) & (t <= t_stop), m * (a + g), np.where(t > t_stop, m * g, 0.0))
    pos = np.column_stack([0 * t, 0 * t, z])
    vel = np.column_stack([0 * t, 0 * t, vz])
    force = np.column_stack([0 * t, 0 * t, fz])
    out = analysis.projectile_metrics(t, pos, vel, force, surface_height=z_s, radius=r, mass=m, gravity=g,
                                      rest_speed=1e-3)
    assert out["t_contact"] == pytest.approx(tc, abs=1e-4)
    assert out["penetration_depth"] == pytest.approx(v0**2 / (2 * a), rel=1e-3)
    assert out["final_depth"] == pytest.approx(v0**2 / (2 * a), rel=1e-3)
    assert out["rebound"] == pytest.approx(0.0, abs=1e-12)
    assert out["first_stop_time"] == pytest.approx(v0 / a, abs=2e-4)
    assert out["stopping_time"] == pytest.approx(v0 / a, abs=2e-4)
    assert out["final_stop_time"] == pytest.approx(v0 / a, abs=2e-4)
    assert out["peak_deceleration"] == pytest.approx(a, rel=1e-6)


def test_final_stop_time_ignores_jitter_at_rest():
    """The study's t_c on a trajectory that decelerates, rebounds, comes to rest at t_end and then jitters at
    ±2 mm/s for ever (a float32 projectile that cannot rest): ``final_stop_time`` is the last zero of V_z before
    the speed stays below 1 % of V_p; ``stopping_time`` (below 1 mm/s for good) is NaN, as the projectile never
    goes below the rest speed. Without the jitter both are found; a projectile still fast at the end has none."""
    from demwarp.analysis import final_stop_time

    dt = 1e-5
    t = np.arange(0.0, 0.1, dt)
    v_p, t_down, t_end = 1.4, 0.02, 0.03
    # down at V_p to 0 at t_down, up to +0.05 m/s and back to 0 at t_end (the rebound), then rest
    vz = np.where(t < t_down, -v_p * (1 - t / t_down),
                  np.where(t < t_end, 0.05 * np.sin(np.pi * (t - t_down) / (t_end - t_down)), 0.0))
    jitter = np.where(t > t_end, 2e-3 * np.sign(np.sin(2 * np.pi * t / 7e-4)), 0.0)
    vel = np.column_stack([0 * t, 0 * t, vz + jitter])
    z = 0.1 + np.cumsum(vel[:, 2]) * dt
    pos = np.column_stack([0 * t, 0 * t, z])
    force = np.column_stack([0 * t, 0 * t, np.full_like(t, 0.1)])
    out = analysis.projectile_metrics(t, pos, vel, force, surface_height=0.1, radius=0.005, mass=0.01, gravity=9.81,
                                      rest_speed=1e-3)
    assert out["final_stop_time"] == pytest.approx(t_end, abs=2 * dt)
    assert out["first_stop_time"] == pytest.approx(t_down, abs=2 * dt)
    assert np.isnan(out["stopping_time"])
    calm = np.column_stack([0 * t, 0 * t, vz])
    assert final_stop_time(t, calm) == pytest.approx(t_end, abs=2 * dt)
    still_going = np.column_stack([0 * t, 0 * t, -v_p * np.exp(-t / 0.5)])
    assert np.isnan(final_stop_time(t, still_going))


@pytest.mark.parametrize("rim", [0.0220, 0.0223, 0.0226, 0.0229])
def test_crater_diameter_of_a_synthetic_surface(rim):
    """A surface of grains with a bowl and a rim at radius ``rim`` (between ring centres, rings 1 mm wide) gives
    D_c = 2 rim within a fifth of a ring: the rim is located between rings, not on the highest ring's centre."""
    from demwarp.config import Container

    rng = np.random.default_rng(1)
    n = 40000
    rho = 0.05 * np.sqrt(rng.uniform(0, 1, n))
    phi = rng.uniform(0, 2 * math.pi, n)
    bowl = rim - 0.002
    h = np.where(rho < bowl, 0.05 - 0.01 * (1 - (rho / bowl) ** 2),
                 0.05 + 0.004 * np.exp(-((rho - rim) / 0.003) ** 2))
    r = np.full(n, 0.0005)
    x = np.column_stack([rho * np.cos(phi), rho * np.sin(phi), h - r])
    prof_r, prof_h = analysis.crater_profile(x, r, Container("cylinder", diameter=0.1, material="w"), cell=0.001,
                                             margin=0.001, bin_width=0.001)
    assert analysis.crater_diameter(prof_r, prof_h) == pytest.approx(2 * rim, abs=0.0004)
    # the bowl meets the undisturbed surface (0.05 m) at its edge, 2 mm inside the rim; read within a ring (1 mm)
    # of radius: a column's top is its highest grain, so the ring across the edge stands above the bowl's mean
    assert analysis.crater_level_diameter(prof_r, prof_h, 0.05) == pytest.approx(2 * bowl, abs=0.002)


def test_the_level_diameter_needs_a_depression_that_closes():
    """No ring below the surface, or a profile that never comes back up to it: the level diameter is NaN; a
    linear rise from 0.04 to 0.06 m over 20 rings of 1 mm crosses 0.05 m at 10.5 mm (D 21 mm)."""
    r = 0.0005 + 0.001 * np.arange(21)
    rise = 0.04 + 0.001 * np.arange(21)
    assert analysis.crater_level_diameter(r, rise, 0.05) == pytest.approx(0.021)
    assert math.isnan(analysis.crater_level_diameter(r, rise, 0.03))
    assert math.isnan(analysis.crater_level_diameter(r, rise, 0.07))


def test_a_bump_of_the_crater_floor_is_not_the_rim():
    """The profile of a frictionless reduced-scale impact (run-7fc38d19f9, 1.4 mm rings [mm]): the ring next to
    the axis, of a few columns, stands above the floor just outside it; the rim is the crest at 13 mm, D_c about
    26.6 mm, not 4.4 mm."""
    r = 0.7e-3 + 1.4e-3 * np.arange(15)
    h = 1e-3 * np.array([21.05, 22.62, 21.42, 21.74, 21.96, 22.34, 22.51, 22.69, 22.76, 22.83, 22.67, 22.66, 22.67,
                         22.54, 22.53])
    assert analysis.crater_diameter(r, h) == pytest.approx(0.0266, abs=0.0014)


def test_a_level_blanket_keeps_its_first_crest_as_the_rim():
    """The profile of a spun reduced-scale impact (run-a7b33362a0, 1.4 mm rings [mm]): the crest at 9.1 mm is
    topped by 0.04 mm three rings out, within the blanket's noise; the rim stays there (D_c about 19 mm, as the
    same case's other points), not at a crest by the wall (33 mm)."""
    r = 0.7e-3 + 1.4e-3 * np.arange(15)
    h = 1e-3 * np.array([21.29, 21.52, 24.64, 23.91, 25.1, 25.89, 26.92, 26.75, 26.3, 26.96, 26.04, 27.02, 26.68,
                         26.67, 25.74])
    assert analysis.crater_diameter(r, h) == pytest.approx(0.0192, abs=0.0014)


def test_the_rim_is_the_ejectas_crest_not_a_pile_at_the_wall():
    """A profile with its rim at 30 mm, a dip, then a higher pile of ejecta against the wall at 58 mm (the study's
    h = 1 m impact): D_c is the rim's, 60 mm, not the wall's."""
    r = np.arange(0.0005, 0.06, 0.001)
    h = 0.05 - 0.01 * np.exp(-(r / 0.015) ** 2) + 0.003 * np.exp(-((r - 0.030) / 0.004) ** 2) \
        + 0.008 * np.exp(-((r - 0.058) / 0.003) ** 2)
    assert analysis.crater_diameter(r, h) == pytest.approx(0.060, abs=0.0006)


def test_flat_surface_has_no_crater():
    """A flat surface has no rim: D_c is NaN."""
    assert math.isnan(analysis.crater_diameter(np.arange(10.0), np.zeros(10)))


@pytest.mark.parametrize("override,key", [
    ("stages.impact.projectile.material=glass", "stages[3].impact.projectile.material"),
    ("stages.impact.projectile.diameter=-0.01", "stages[3].impact.projectile.diameter"),
    ("stages.impact.projectile.spin={ratio: -1}", "stages[3].impact.projectile.spin.ratio"),
    ("stages.impact.projectile.drop_heigth=0.1", "stages[3].impact.projectile.drop_heigth"),
    ("stages.impact.duration=0", "stages[3].impact.duration"),
    ("interactions.1.between=[sand, sand]", "interactions"),
])
def test_bad_impact_parameters(override, key, tmp_path, capsys):
    """Bad projectile or impact parameters stop with one line naming the key."""
    from demwarp.scenario import main

    assert main([str(ROOT / "scenarios" / "impact.yaml"), "--quiet", "--out", str(tmp_path), "--set", override]) == 2
    err = [x for x in capsys.readouterr().err.splitlines() if x.startswith("error:")]
    assert len(err) == 1 and key in err[0], err
