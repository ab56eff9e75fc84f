"""Numerical stability (issue 6): an elastic, frictionless bed conserves energy; fast impacts stay stable at the
recommended time step; the solver refuses a time step beyond its stability limit."""

from pathlib import Path

import numpy as np
import pytest

from demwarp import analysis
from demwarp.core.projectile import Projectiles

ROOT = Path(__file__).resolve().parents[1]

ELASTIC = ["interactions.0.restitution=1.0", "interactions.1.restitution=1.0"]


def _total_energy(sim):
    o = sim.solver.observables()
    h = sim.state.to_host(("x", "radius"))
    sand = sim.scene.materials["sand"]
    steel = sim.scene.materials["steel"]
    e_ss = analysis.effective_modulus(sand.youngs_modulus, sand.poisson_ratio, sand.youngs_modulus,
                                      sand.poisson_ratio)
    e_sw = analysis.effective_modulus(sand.youngs_modulus, sand.poisson_ratio, steel.youngs_modulus,
                                      steel.poisson_ratio)
    return o.kinetic_energy + analysis.hertz_energy(h["x"], h["radius"], e_ss, floor_e_star=e_sw)


@pytest.mark.parametrize("precision,tolerance", [("float64", 2e-5), ("float32", 2e-3)])
def test_elastic_frictionless_bed_conserves_energy(bed_simulation, random_bed, device, tmp_path, precision, tolerance):
    """216 grains colliding on a floor without gravity, e = 1, μ = μ_r = 0: kinetic + Hertz elastic energy drifts
    less than ``tolerance`` (relative) over 20,000 steps (benchmarks/stability.py measures 10^5 steps)."""
    g = random_bed(216, d_min=1.0e-3, d_max=1.4e-3, spacing=1.0, speed=0.5)
    sim = bed_simulation(tmp_path, g, device, precision=precision, gravity=0.0, mu=0.0, mu_r=0.0,
                         container="{shape: floor, material: steel}", extra=ELASTIC)
    sim.solver.setup()
    e0 = _total_energy(sim)
    energies = []
    for _ in range(10):
        sim.solver.advance(2000)
        energies.append(_total_energy(sim))
    assert sim.solver.observables().contacts > 0 or sim.contacts.rebuilds > 1
    drift = np.max(np.abs(np.array(energies) - e0)) / e0
    assert drift < tolerance, drift


@pytest.mark.parametrize("speed", [10.0, 20.0])
def test_fast_impact_stays_stable(bed_simulation, random_bed, device, tmp_path, speed):
    """A steel sphere at 10 and 20 m/s into a bed of quartz-stiff grains (E = 70 GPa; the study's softened sand,
    E = 0.1 GPa, would overlap by a whole radius at these speeds, whatever the step) at the recommended step
    0.1 T_R: no instability, the largest overlap stays below 0.3 of a grain radius, the projectile slows down."""
    g = random_bed(512, d_min=1.0e-3, d_max=1.4e-3, spacing=1.0, speed=0.0)
    sim = bed_simulation(tmp_path, g, device, precision="float32", gravity=-9.81,
                         container="{shape: box, size: [0.03, 0.03], material: steel}",
                         extra=["time_step={rayleigh_fraction: 0.1}", "materials.sand.youngs_modulus=7.0e10"])
    top = float((g.position[:, 2] + g.radius).max())
    pj = Projectiles([[0.0, 0.0, top + 0.003]], [[0.0, 0.0, -speed]], [[0.0, 0.0, 0.0]], [0.003], [1], [7865.0],
                     len(sim.model.walls), sim.state.scalar, sim.device)
    sim.solver.add_projectiles(pj, sample_every=10)
    dt = sim.model.time_step
    steps = int(0.004 / speed / dt)  # 4 mm of travel
    worst = 0.0
    for _ in range(8):
        sim.solver.advance(steps // 8)
        worst = max(worst, sim.solver.observables().max_overlap_ratio)
    assert worst < 0.3, worst
    assert abs(pj.v.numpy()[0, 2]) < 0.95 * speed


def test_time_step_beyond_the_stability_limit_is_refused(tmp_path, capsys):
    from demwarp.scenario import main

    code = main([str(ROOT / "scenarios" / "validation" / "chung_test2_al.yaml"), "--quiet", "--out", str(tmp_path),
                 "--set", "time_step={rayleigh_fraction: 0.6}"])
    err = capsys.readouterr().err
    assert code == 2 and "time_step" in err and "stability limit" in err
