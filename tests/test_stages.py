"""Bed generation and the settle, trim and relax stages on small beds (issue 3's stage tests, CPU)."""

import h5py
import numpy as np
import pytest

from demwarp import analysis
from demwarp.config import Container, load_scene_text
from demwarp.core.bed import draw_diameters, generate_bed
from demwarp.scenario import main

BED = """
name: bed-test
precision: float32
seed: 5
time_step: {rayleigh_fraction: 0.1}
materials:
  sand: {youngs_modulus: 5.0e6, poisson_ratio: 0.3, density: 2600}
  wall: {youngs_modulus: 2.0e11, poisson_ratio: 0.3, density: 7865}
interactions:
  - {between: [sand, sand], restitution: 0.5, friction: 0.52, rolling_friction: 0.3}
  - {between: [sand, wall], restitution: 0.5, friction: 0.5, rolling_friction: 0.05}
container: {shape: cylinder, diameter: 0.02, material: wall}
grains:
  material: sand
  count: 400
  diameters: [0.0012, 0.0016, 0.0020]
  weights: [1, 2, 1]
stages:
  - settle: {friction: 0.2, max_time: 0.4, kinetic_energy_per_grain: 2.0e-9, check_every: 0.01}
  - trim: {}
  - relax: {time: 0.005}
output: {observables_every: 200}
"""


def test_draw_diameters_follows_the_weights():
    """The drawn population has the weights' proportions to within one grain (Table I counts)."""
    rng = np.random.default_rng(0)
    w = [21524, 128125, 643002, 128053, 21421]
    d = draw_diameters(10000, [0.6e-3, 0.8e-3, 1.0e-3, 1.2e-3, 1.4e-3], w, rng)
    counts = np.array([np.sum(np.isclose(d, x)) for x in [0.6e-3, 0.8e-3, 1.0e-3, 1.2e-3, 1.4e-3]])
    assert counts.sum() == 10000
    assert np.all(np.abs(counts - 10000 * np.array(w) / sum(w)) <= 1)


@pytest.mark.parametrize("diameter", [0.12, 0.125])
def test_generated_grains_clear_a_wide_cylinder_wall(diameter):
    """Three layers in a wide cylinder, where some outermost lattice sites lie near the diagonal: jittered towards
    their cell's corner, grains used to reach into the wall (the study's dense scene by 0.24 of a radius)."""
    n = int(3 * np.pi * (diameter / 2) ** 2 / 1.47e-3**2)
    g = generate_bed(n, [0.6e-3, 1.4e-3], [1, 1], 0, Container("cylinder", diameter=diameter, material="w"), seed=3)
    reach = np.hypot(g.position[:, 0], g.position[:, 1]) + g.radius
    assert reach.max() < 0.5 * diameter


@pytest.mark.parametrize("container", [Container("cylinder", diameter=0.03, material="w"),
                                       Container("box", size=(0.02, 0.03), material="w")])
def test_generated_bed_has_no_overlap_and_fits(container):
    """Generated grains overlap neither each other nor the container's walls."""
    g = generate_bed(1500, [0.6e-3, 1.4e-3], [1, 1], 0, container, seed=2)
    x, r = g.position, g.radius
    d = np.linalg.norm(x[:, None] - x[None], axis=-1) - (r[:, None] + r[None])
    np.fill_diagonal(d, 1.0)
    assert d.min() > 0
    assert np.all(x[:, 2] - r > 0)
    if container.shape == "cylinder":
        assert np.all(np.hypot(x[:, 0], x[:, 1]) + r < 0.015)
    else:
        assert np.all(np.abs(x[:, 0]) + r < 0.01) and np.all(np.abs(x[:, 1]) + r < 0.015)


@pytest.fixture(scope="module")
def bed_run(tmp_path_factory):
    """The small bed scene run once through settle, trim and relax on the CPU."""
    out = tmp_path_factory.mktemp("bed")
    scene = out / "scene_in.yaml"
    scene.write_text(BED)
    code = main([str(scene), "--quiet", "--device", "cpu", "--out", str(out / "run")])
    assert code == 0
    return out / "run"


def test_settle_comes_to_rest(bed_run):
    """settle stops once the kinetic energy per grain is below the threshold, well before max_time."""
    with h5py.File(bed_run / "result.h5") as f:
        st = f["stages/00_settle"].attrs
        assert bool(st["settled"]) and st["kinetic_energy_per_grain"] < 2.0e-9
        assert st["t_end"] < 0.4


def test_trim_leaves_a_flat_surface(bed_run):
    """trim removes only grains above the surface height, and the surface left is flat to one grain diameter."""
    sc = load_scene_text(BED)
    with h5py.File(bed_run / "result.h5") as f:
        trim = dict(f["stages/01_trim"].attrs)
        height = trim["surface_height"]
        settled = f["particles/settled/position/value"][-1]
        r_settled = f["particles/settled/radius"][...]
        kept = f["particles/grains/position/value"][0]
        r_kept = f["particles/grains/radius"][...]
    removed = settled[:, 2] > height
    assert trim["removed"] == removed.sum() and len(kept) == len(settled) - removed.sum()
    assert np.allclose(np.sort(kept[:, 2]), np.sort(settled[~removed, 2]))
    assert np.all(kept[:, 2] <= height)
    _, tops = analysis.column_tops(kept, r_kept, sc.container, cell=0.004, margin=0.002)
    tops = tops[np.isfinite(tops)]
    assert tops.max() - tops.min() <= 2 * r_settled.max() + 1e-9
    assert 0.45 < trim["packing_fraction"] < 0.70


def test_trim_keeps_the_grain_ids(bed_run):
    """A grain keeps its id through the trim: the kept grains' ids are a subset of the settled ones, and each id's
    position in the first frame after the trim is that grain's settled position (H5MD ``id``, not renumbered)."""
    with h5py.File(bed_run / "result.h5") as f:
        settled = f["particles/settled/position/value"][-1]
        settled_ids = f["particles/settled/id"][...]
        kept = f["particles/grains/position/value"][0]
        kept_ids = f["particles/grains/id"][...]
    assert len(np.unique(kept_ids)) == len(kept_ids) and np.isin(kept_ids, settled_ids).all()
    assert not np.array_equal(kept_ids, np.arange(len(kept_ids)))  # (a renumbering would give 0 … n-1)
    where = {int(i): k for k, i in enumerate(settled_ids)}
    np.testing.assert_array_equal(kept, settled[[where[int(i)] for i in kept_ids]])


def test_relax_runs_on_the_trimmed_bed(bed_run):
    """relax runs the trimmed bed with the scene's friction; the bed stays put (no grain above the surface + d)."""
    with h5py.File(bed_run / "result.h5") as f:
        relax = f["stages/02_relax"].attrs
        assert relax["steps"] > 0
        x = f["particles/grains/position/value"][-1]
        height = f["stages/01_trim"].attrs["surface_height"]
        assert np.all(x[:, 2] <= height + 0.0021)


def test_remove_grains_keeps_history(bed_simulation, random_bed, tmp_path):
    """Removing grains keeps the springs of every surviving pair (renumbered) and drops the others'."""
    from demwarp.core.simulation import remove_grains

    g = random_bed(125, d_min=1.2e-3, spacing=1.0, speed=0.3)
    sim = bed_simulation(tmp_path, g, "cpu")
    sim.solver.advance(300)

    def springs(s):
        c, st = s.contacts, s.state
        ids, counts = st.grain_id.numpy(), c.nbr_count.numpy()
        partner = c.partner_ids(st)
        sp = c.host_rows(c.spring_t)
        return {(int(ids[i]), int(partner[i, k])): sp[i, k].copy() for i in range(st.grain_count)
                for k in range(counts[i]) if np.any(sp[i, k] != 0)}

    before = springs(sim)
    remove = np.zeros(125, dtype=bool)
    remove[::3] = True
    new_id = np.cumsum(~remove) - 1
    after = springs(remove_grains(sim, remove))
    expect = {(int(new_id[a]), int(new_id[b])): v for (a, b), v in before.items() if not remove[a] and not remove[b]}
    assert len(expect) > 0 and expect.keys() == after.keys()
    for k, v in expect.items():
        assert np.array_equal(after[k], v)


def test_glued_grains_stay_glued_through_a_trim(bed_simulation, random_bed, tmp_path):
    """A trim (remove_grains) keeps the glued survivors glued: zero inverse mass and inertia, at rest."""
    from demwarp.core.simulation import remove_grains

    g = random_bed(64, d_min=1.2e-3, spacing=1.0, speed=0.3)
    sim = bed_simulation(tmp_path, g, "cpu")
    glued = np.zeros(64, dtype=bool)
    glued[::4] = True
    assert sim.solver.glue(glued) == 16
    remove = np.zeros(64, dtype=bool)
    remove[::8] = True  # (half of the glued ones among them)
    new = remove_grains(sim, remove)
    h = new.state.to_host(("inv_mass", "inv_inertia", "v"))
    kept = glued[~remove]
    assert kept.sum() == 8
    assert np.all(h["inv_mass"][kept] == 0) and np.all(h["inv_inertia"][kept] == 0) and np.all(h["v"][kept] == 0)
    assert np.all(h["inv_mass"][~kept] > 0)


def test_settled_bed_seeds_new_scenes(bed_run, tmp_path, capsys):
    """grains.file may be a checkpoint or a result file: the bed of one run seeds another (one bed, many impacts)."""
    for name in ("checkpoint.h5", "result.h5"):
        text = BED.replace("  count: 400\n  diameters: [0.0012, 0.0016, 0.0020]\n  weights: [1, 2, 1]\n",
                           f"  file: {bed_run / name}\n").replace(
            "  - settle: {friction: 0.2, max_time: 0.4, kinetic_energy_per_grain: 2.0e-9, check_every: 0.01}\n"
            "  - trim: {}\n  - relax: {time: 0.005}\n", "  - run: {steps: 50}\n")
        scene = tmp_path / f"from_{name}.yaml"
        scene.write_text(text)
        assert main([str(scene), "--quiet", "--device", "cpu", "--out", str(tmp_path / name)]) == 0
        with h5py.File(bed_run / "result.h5") as a, h5py.File(tmp_path / name / "result.h5") as b:
            last = a["particles/grains/position/value"][-1]
            first = b["particles/grains/position/value"][0]
            np.testing.assert_allclose(first, last, rtol=0, atol=1e-6)


SPINNER = """
name: spinner
precision: float64
time_step: {{rayleigh_fraction: 0.1}}
materials:
  sand: {{youngs_modulus: 1.0e7, poisson_ratio: 0.3, density: 2600}}
  wall: {{youngs_modulus: 2.0e11, poisson_ratio: 0.3, density: 7865}}
interactions:
  - {{between: [sand, wall], restitution: 0.6, friction: 0.5, rolling_friction: 0.1}}
container: {{shape: floor, material: wall}}
grains:
  material: sand
  inline:
    - {{position: [0.0, 0.0, 0.001], radius: 0.001, angular_velocity: [0.0, 0.0, 60.0]}}
stages:
  - settle: {{max_time: 0.02, kinetic_energy_per_grain: 1.0e-12, check_every: 0.002, energy: {energy}}}
output: {{observables_every: 100, snapshot_every: 0, vtk: false}}
"""


@pytest.mark.parametrize("energy,settles", [("translational", True), ("total", False)])
def test_a_grain_spinning_about_the_normal_settles_by_its_translational_energy(tmp_path, energy, settles):
    """Torsion is unresisted (LIGGGHTS' default): a grain on the floor spinning about z keeps its rotational energy,
    so only the translational test ends the settle."""
    (tmp_path / "s.yaml").write_text(SPINNER.format(energy=energy))
    assert main([str(tmp_path / "s.yaml"), "--quiet", "--device", "cpu", "--out", str(tmp_path / "run")]) == 0
    with h5py.File(tmp_path / "run" / "result.h5", "r") as f:
        stage = dict(f["stages/00_settle"].attrs)
    assert bool(stage["settled"]) is settles
    assert stage["kinetic_energy_per_grain"] > 1e-9  # (the spin is still there)
