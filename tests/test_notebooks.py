"""The README's notebook command, copied as written, runs every notebook in notebooks/ on the small CPU sweep
(scenarios/sweep_small.yaml on a local Dask cluster: one settled bed, impacts from it at three drop heights, a
frictionless case, spins about the vertical and a horizontal axis), from a folder laid out as the repository
(notebooks/ and runs/sweep-small/) with a path relative to it; the figures land beside the runs. And the
workspace's resolution of DEMWARP_RESULTS: relative to where Jupyter was started, a clear line when missing."""

import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest

from demwarp import workspace

ROOT = Path(__file__).resolve().parents[1]

NOTEBOOKS = sorted((ROOT / "notebooks").glob("[0-9]*.py"))


def _readme_command(pattern):
    """The README's one command line matching ``pattern`` (the test runs what the user copies)."""
    lines = [x.split("#")[0].strip() for x in (ROOT / "README.md").read_text().splitlines() if re.search(pattern, x)]
    assert len(lines) == 1, lines
    return lines[0]


@pytest.fixture(scope="module")
def started_in(tmp_path_factory):
    """A folder laid out as the repository after the README's sweep command: notebooks/ and runs/sweep-small."""
    pytest.importorskip("jupytext")
    pytest.importorskip("nbclient")
    from demwarp.sweep import load_sweep, run_sweep

    root = tmp_path_factory.mktemp("repo")
    shutil.copytree(ROOT / "notebooks", root / "notebooks")
    sweep = load_sweep(ROOT / "scenarios" / "sweep_small.yaml", out=root / "runs" / "sweep-small")
    rows = run_sweep(sweep, workers=2, quiet=True)
    assert all(r["status"] == "ok" for r in rows), rows
    return root


def test_there_are_notebooks():
    assert len(NOTEBOOKS) >= 5


def test_readme_notebook_command_runs_every_notebook(started_in):
    """``DEMWARP_RESULTS=runs/sweep-small jupytext --execute ...`` from the repository's root: every notebook runs
    (in its own folder, as Jupyter runs it), and each saves its figures under runs/sweep-small/figures."""
    command = _readme_command(r"^DEMWARP_RESULTS=\S+ jupytext --execute")
    env = {k: v for k, v in os.environ.items() if not k.startswith("DEMWARP_")}
    env.update(MPLBACKEND="Agg", PWD=str(started_in))
    done = subprocess.run(["bash", "-c", command], cwd=started_in, env=env, capture_output=True, text=True, check=False,
                          timeout=1500)
    assert done.returncode == 0, done.stderr[-3000:]
    executed = sorted(p.stem for p in (started_in / "notebooks").glob("*.ipynb"))
    assert executed == [p.stem for p in NOTEBOOKS]
    figures = sorted(p.name for p in (started_in / "runs" / "sweep-small" / "figures").glob("*.png"))
    assert len(figures) >= len(NOTEBOOKS), figures


def test_results_dir_resolves_from_where_jupyter_started(tmp_path, monkeypatch):
    """A relative DEMWARP_RESULTS is taken from $PWD (the launch folder Jupyter's kernels inherit), not from the
    notebook's folder; absolute paths as given; figures beside the runs unless DEMWARP_FIGURES."""
    (tmp_path / "runs" / "a" / "r1").mkdir(parents=True)
    (tmp_path / "runs" / "a" / "r1" / "result.h5").write_bytes(b"")
    (tmp_path / "notebooks").mkdir()
    monkeypatch.chdir(tmp_path / "notebooks")
    monkeypatch.setenv("PWD", str(tmp_path))
    monkeypatch.setenv("DEMWARP_RESULTS", "runs/a")
    monkeypatch.delenv("DEMWARP_FIGURES", raising=False)
    assert workspace.results_dir() == tmp_path / "runs" / "a"
    assert workspace.figures_dir(workspace.results_dir()) == tmp_path / "runs" / "a" / "figures"
    monkeypatch.setenv("DEMWARP_RESULTS", str(tmp_path / "runs" / "a"))
    assert workspace.results_dir() == tmp_path / "runs" / "a"
    monkeypatch.setenv("DEMWARP_FIGURES", "figs")
    assert workspace.figures_dir(tmp_path) == tmp_path / "figs" and (tmp_path / "figs").is_dir()


def test_results_dir_says_what_is_missing(tmp_path, monkeypatch):
    from demwarp import results

    monkeypatch.setenv("PWD", str(tmp_path))
    monkeypatch.setenv("DEMWARP_RESULTS", "runs/nothing")
    with pytest.raises(FileNotFoundError, match=r"runs/nothing: no such folder, from DEMWARP_RESULTS='runs/nothing'"):
        workspace.results_dir()
    (tmp_path / "runs" / "nothing").mkdir(parents=True)
    with pytest.raises(FileNotFoundError, match="no run in it"):
        workspace.results_dir()
    with pytest.raises(FileNotFoundError, match="no such folder of runs"):
        results.table(tmp_path / "elsewhere")
