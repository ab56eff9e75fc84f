"""Every notebook in notebooks/ runs without error (jupytext + nbclient) under DEMWARP_SMOKE=1 on the small CPU
sweep (scenarios/sweep_small.yaml on a local Dask cluster): one settled bed, impacts from it at three drop
heights, a frictionless case, and spins about the vertical and a horizontal axis (the study's figure families)."""

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]

NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9]*.py"))
jupytext = pytest.importorskip("jupytext")
nbclient = pytest.importorskip("nbclient")


@pytest.fixture(scope="module")
def smoke_runs(tmp_path_factory):
    """The runs of the small sweep (~1500 grains, a 6 mm projectile; about a minute on 2 cores)."""
    from demwarp.sweep import load_sweep, run_sweep

    out = tmp_path_factory.mktemp("smoke")
    rows = run_sweep(load_sweep(ROOT / "scenarios" / "sweep_small.yaml", out=out), workers=2, quiet=True)
    assert all(r["status"] == "ok" for r in rows), rows
    return out / "runs"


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
