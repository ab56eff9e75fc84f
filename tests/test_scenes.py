"""End to end: every scene of scenarios/ (not paper/) runs from the command line and writes valid H5MD."""


from pathlib import Path

import h5py
import numpy as np
import pytest

from demwarp.config import load_scene
from demwarp.errors import InstabilityError
from demwarp.scenario import main

ROOT = Path(__file__).resolve().parents[1]
VALIDATION = ROOT / "scenarios" / "validation"

#: the campaigns' scenes (paper/: the full-scale study, for a GPU; reduced/: the reduced campaign, hours on a CPU and
#: its impacts from the bed's file) are validated below, not run
CAMPAIGNS = ("paper", "reduced")
#: the full-size variants (``*_full.yaml``, for a GPU; their grains are written first) are validated, not run
SCENES = sorted(p for p in (ROOT / "scenarios").rglob("*.yaml")
                if not set(CAMPAIGNS) & set(p.parts) and not p.stem.startswith("sweep_") and not p.stem.endswith("_full")
                or p.stem == "sweep_small_base")


@pytest.mark.parametrize("path", SCENES, ids=[p.stem for p in SCENES])
def test_scene_runs_and_writes_h5md(path, tmp_path, device, capsys):
    """The scene runs (shortened where long), exits 0, and result.h5 is H5MD with finite grain series."""
    shorten = {"rolling_on_plane": ["stages.0.time=0.02"],
               "bed_small": ["stages.settle.max_time=0.02", "grains.count=300", "stages.relax.time=0.002"],
               "impact": ["grains.count=600", "container.diameter=0.03", "stages.settle.max_time=0.06",
                          "stages.relax.time=0.002", "stages.impact.duration=0.01"],
               "sweep_small_base": ["grains.count=600", "stages.settle.max_time=0.06", "stages.impact.duration=0.005"],
               "angle_of_repose": ["stages.1.settle.max_time=0.01", "stages.2.move_wall.time=0.002",
                                   "stages.3.settle.max_time=0.002"]}
    shorten = shorten.get(path.stem, [])
    code = main([str(path), "--quiet", "--device", device, "--out", str(tmp_path), *[a for s in shorten
                                                                                     for a in ("--set", s)]])
    assert code == 0, capsys.readouterr().err
    assert "steps" in capsys.readouterr().out
    with h5py.File(tmp_path / "result.h5") as f:
        assert list(f["h5md"].attrs["version"]) == [1, 1]
        assert f["h5md/creator"].attrs["name"] == "demwarp"
        g = f["particles/grains"]
        assert g["box"].attrs["dimension"] == 3
        pos = g["position/value"][...]
        assert pos.ndim == 3 and pos.shape[1:] == (len(g["radius"]), 3) and pos.shape[0] >= 2
        assert g["position/value"].attrs["unit"] == b"m" and g["velocity/value"].attrs["unit"] == b"m s-1"
        assert len(g["position/time"]) == pos.shape[0] == len(g["position/step"])
        for name in ("position", "velocity", "angular_velocity"):
            assert np.isfinite(g[f"{name}/value"][...]).all()
        ke = f["observables/kinetic_energy"]
        assert np.isfinite(ke["value"][...]).all() and ke["value"].shape == ke["time"].shape
        assert "scene_yaml" in f["parameters"].attrs
        assert all(f["stages"][k].attrs["t_end"] >= f["stages"][k].attrs["t_start"] for k in f["stages"])
        assert len(f["stages"]) == len(load_scene(path).stages)
    assert (tmp_path / "scene.yaml").is_file()


def test_impact_scene_writes_projectile_and_results(tmp_path, capsys):
    """The default crater scene, shortened: projectile series every step and the /results of docs/design.md §7."""
    args = [str(ROOT / "scenarios" / "impact.yaml"), "--quiet", "--device", "cpu", "--out", str(tmp_path)]
    for s in ("grains.count=600", "container.diameter=0.03", "stages.settle.max_time=0.06", "stages.relax.time=0.002",
              "stages.impact.duration=0.01"):
        args += ["--set", s]
    assert main(args) == 0, capsys.readouterr().err
    with h5py.File(tmp_path / "result.h5") as f:
        p = f["observables/projectile"]
        steps = p["position/step"][...]
        assert np.all(np.diff(steps) == 1) and p["force/value"].attrs["unit"] == b"N"
        assert np.abs(p["force/value"][...]).max() > 0  # it hit the bed
        r = dict(f["results"].attrs)
        for key in ("surface_height", "packing_fraction", "penetration_depth", "final_depth", "stopping_time",
                    "peak_deceleration", "rebound", "crater_diameter"):
            assert key in r, key
        assert r["penetration_depth"] > 0 and r["peak_deceleration"] > 0
        assert "/particles/settled" in f and len(f["particles/grains/radius"]) < 600


@pytest.mark.parametrize("path", sorted((ROOT / "scenarios" / "paper").glob("impact*.yaml")), ids=lambda p: p.stem)
def test_paper_scenes_validate(path):
    """The full-scale scenes of scenarios/paper/ (GPU, not run here) are valid scene files of the study's sizes."""
    sc = load_scene(path)
    assert sc.container.diameter == 0.125 and sc.time_step.seconds == 8e-7
    assert 9.4e5 < sc.grains.count < 9.5e5 and sc.stages[-1].projectile.diameter == 0.015


def test_resolved_scene_runs_again(tmp_path, capsys):
    """The written scene.yaml is complete: it validates and runs to the same result."""
    assert main([str(VALIDATION / "chung_test1_glass.yaml"), "--quiet", "--out", str(tmp_path / "a")]) == 0
    resolved = load_scene(tmp_path / "a" / "scene.yaml").solver  # the choices `auto` made on the device
    assert resolved.pair_list in ("full", "half") and resolved.slot_layout in ("row", "column")
    assert main([str(tmp_path / "a" / "scene.yaml"), "--quiet", "--out", str(tmp_path / "b")]) == 0
    with h5py.File(tmp_path / "a" / "result.h5") as fa, h5py.File(tmp_path / "b" / "result.h5") as fb:
        assert np.array_equal(fa["particles/grains/position/value"][...], fb["particles/grains/position/value"][...])


def test_overlapping_initial_grains_are_reported(device, capsys, tmp_path):
    """Grains that start overlapping (beyond a tenth of a radius) are bad input: exit status 2, the pair named."""
    code = main([str(VALIDATION / "chung_test1_glass.yaml"), "--quiet", "--device", device, "--out", str(tmp_path),
                 "--set", "grains.inline.0.position=[-0.004, 0.0, 0.0]"])
    assert code == 2
    err = capsys.readouterr().err
    assert "overlap" in err and "grains 0 and 1" in err


def test_explosion_stops_with_last_good_state(build, scene, device):
    """A violent impact (1200 m/s between glass spheres) overlaps beyond the limit: InstabilityError, state of the block start kept."""
    sim = build(scene("chung_test1_glass.yaml", "grains.inline.0.velocity=[600.0, 0.0, 0.0]",
                      "grains.inline.1.velocity=[-600.0, 0.0, 0.0]", "time_step=2.0e-6",
                      "solver.block_steps=3", "solver.max_speed=1000"), device)
    with pytest.raises(InstabilityError, match="max_overlap_ratio"):
        sim.solver.advance(60)
    assert sim.solver.step_count % 3 == 0
    x = sim.state.to_host(("x",))["x"]
    assert np.isfinite(x).all()
    assert 0.02 - (x[1, 0] - x[0, 0]) < 0.5 * 0.01  # the kept state is a good one


def test_reduced_campaign_scenes_validate():
    """The reduced campaign (scenarios/reduced/): the bed scene is valid with the study's sizes, and its sweep plans
    every impact (each scene validated at planning) in both contact bookkeepings, one bed file for all."""
    from demwarp.sweep import load_sweep, plan

    bed = load_scene(ROOT / "scenarios" / "reduced" / "bed.yaml")
    assert bed.container.diameter == 0.04 and bed.time_step.seconds == 8e-7 and bed.grains.count == 32000
    beds, impacts = plan(load_sweep(ROOT / "scenarios" / "reduced" / "study_reduced.yaml"))
    assert not beds and len(impacts) == 53 and not [j for j in impacts if j.get("status") == "invalid"]
    assert sum("contact.pair_history" in j["overrides"] for j in impacts) == 16



def test_the_full_size_variants_validate():
    """The GPU variants (``*_full.yaml``): valid scenes, the same protocol as their CPU scene, larger."""
    for path in sorted((ROOT / "scenarios").rglob("*_full.yaml")):
        full, small = load_scene(path), load_scene(path.with_name(path.stem[:-len("_full")] + ".yaml"))
        assert [s.kind for s in full.stages] == [s.kind for s in small.stages]
        assert full.container.diameter > small.container.diameter and full.time_step == small.time_step
