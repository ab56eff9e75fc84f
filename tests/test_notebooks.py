"""Every notebook in notebooks/ runs without error (jupytext + nbclient) under DEMWARP_SMOKE=1 on a small set
of runs made here: one settled bed, impacts from it at two drop heights, a frictionless and a partly
frictionless case, and spins about a horizontal and the vertical axis (the study's figure families)."""

import copy

import pytest
import yaml
from conftest import ROOT

from demwarp.config import load_scene
from demwarp.scenario import run_scene

NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9]*.py"))
jupytext = pytest.importorskip("jupytext")
nbclient = pytest.importorskip("nbclient")


def _scene(base, name, out, **changes):
    s = copy.deepcopy(base)
    s["name"] = name
    s["output"] = {"directory": str(out / name), "observables_every": 200, "snapshot_every": 0.004,
                   "projectile_every": 2, "vtk": False}
    for key, value in changes.items():
        s[key] = value
    path = out / f"{name}.yaml"
    path.write_text(yaml.safe_dump(s, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def smoke_runs(tmp_path_factory):
    """A tiny study: ~1500 grains (the default scene's, scaled down), a 6 mm projectile; ~1 min on one core."""
    out = tmp_path_factory.mktemp("smoke")
    base = yaml.safe_load((ROOT / "scenarios" / "impact.yaml").read_text())
    base["container"]["diameter"] = 0.03
    base["grains"]["count"] = 1500
    bed = _scene(base, "bed", out, stages=[{"settle": {"friction": 0.1, "rolling_friction": 0.05, "max_time": 0.3,
                                                       "kinetic_energy_per_grain": 1.0e-8}}, {"trim": {}}])
    run_scene(load_scene(str(bed)), quiet=True, device="cpu")
    seeded = copy.deepcopy(base)
    seeded["grains"] = {"file": str(out / "bed" / "checkpoint.h5")}
    runs = out / "runs"
    runs.mkdir()

    def impact(name, h=0.1, spin=None, inter=None):
        projectile = {"material": "steel", "diameter": 0.006, "drop_height": h}
        projectile.update(spin or {"spin": [0.0, 0.0, 0.0]})
        s = copy.deepcopy(seeded)
        if inter:
            s["interactions"] = inter
        path = _scene(s, name, runs, stages=[{"relax": {"time": 0.002}},
                                             {"impact": {"projectile": projectile, "duration": 0.012}}])
        run_scene(load_scene(str(path)), quiet=True, device="cpu")

    frictionless = [dict(i, friction=0.0, rolling_friction=0.0) for i in base["interactions"]]
    partly = [dict(i, friction=0.0, rolling_friction=0.0) if "steel" in i["between"] else i
              for i in base["interactions"]]
    impact("h0.05", h=0.05)
    impact("h0.2", h=0.2)
    impact("frictionless", h=0.2, inter=frictionless)
    impact("partly", h=0.2, inter=partly)
    impact("spin_horizontal", h=0.2, spin={"spin": {"ratio": 1.0, "axis": [0.0, 1.0, 0.0]}})
    impact("spin_vertical", h=0.2, spin={"spin": {"ratio": 1.0, "axis": [0.0, 0.0, 1.0]}})
    return runs


def test_there_are_notebooks():
    assert len(NOTEBOOKS) >= 5


@pytest.mark.parametrize("path", NOTEBOOKS, ids=[p.stem for p in NOTEBOOKS])
def test_notebook_runs(path, smoke_runs, tmp_path, monkeypatch):
    monkeypatch.setenv("DEMWARP_SMOKE", "1")
    monkeypatch.setenv("DEMWARP_RESULTS", str(smoke_runs))
    monkeypatch.setenv("DEMWARP_FIGURES", str(tmp_path))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    nb = jupytext.read(path)
    client = nbclient.NotebookClient(nb, timeout=600, kernel_name="python3",
                                     resources={"metadata": {"path": str(path.parent)}})
    client.execute()
    assert list(tmp_path.glob("*.png")), "the notebook saved no figure"
