"""Sweeps on a local Dask cluster (issue 7): the small CPU sweep runs end to end, computes its bed once, reports a
bad run and a failed bed without stopping the others, resumes without redoing finished runs, and feeds the
morphology notebook."""

import csv
import json
from pathlib import Path

import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]


pytest.importorskip("distributed")


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory):
    d = tmp_path_factory.mktemp("sweep")
    s = yaml.safe_load((ROOT / "scenarios" / "sweep_small.yaml").read_text())
    s["base"] = str(ROOT / "scenarios" / "sweep_small_base.yaml")
    s["grid"] = {"stages.impact.projectile.drop_height": [0.02, 0.1]}
    s["runs"] = s["runs"] + [
        {"stages.impact.projectile.drop_height": -1.0},  # invalid: refused at planning, one line
        {"solver.max_speed": 0.05},  # a bed key: a second bed, which explodes (grains fall faster), and its run
    ]
    path = d / "sweep.yaml"
    path.write_text(yaml.safe_dump(s))
    return path, d / "out"


def _table(out):
    with open(out / "table.csv") as fh:
        return list(csv.DictReader(fh))


def test_sweep_runs_and_reports_failures(sweep_file, capsys):
    from demwarp.sweep import main

    path, out = sweep_file
    code = main([str(path), "--out", str(out), "--workers", "2"])
    printed = capsys.readouterr().out
    assert code == 1  # some runs failed
    assert "dashboard" in printed and "done" in printed
    rows = _table(out)
    assert len(rows) == 7
    status = {r["set:stages.impact.projectile.drop_height"] or r.get("set:solver.max_speed"): r for r in rows}
    ok = [r for r in rows if r["status"] == "ok"]
    assert len(ok) == 5
    bad = [r for r in rows if r["status"] == "invalid"]
    assert len(bad) == 1 and "drop_height" in bad[0]["error"]
    failed = [r for r in rows if r["status"] == "failed"]
    assert len(failed) == 1 and "bed" in failed[0]["error"] and "max_speed" in failed[0]["error"]
    assert len(list((out / "beds").iterdir())) == 2  # one shared bed (+ the exploding one)
    for r in ok:  # (a spinning sphere drifts off the axis in this toy bed: its axis-centred profile may have no rim)
        assert float(r["penetration_depth"]) > 0
        assert float(r["crater_diameter"]) > 0 or float(r["spin_ratio"]) > 0
    frictionless = [r for r in ok if float(r["friction_sand_sand"]) == 0.0]
    assert len(frictionless) == 1
    assert status  # (keyed for debugging)


def test_sweep_resumes_without_redoing(sweep_file, capsys):
    from demwarp.sweep import main

    path, out = sweep_file
    stamps = {p: p.stat().st_mtime for p in out.glob("runs/*/result.h5")}
    main([str(path), "--out", str(out), "--workers", "1"])
    printed = capsys.readouterr().out
    assert printed.count("already done") == 5
    assert {p: p.stat().st_mtime for p in out.glob("runs/*/result.h5")} == stamps
    assert json.loads(next(out.glob("runs/*/done.json")).read_text())["status"] == "ok"


def test_morphology_notebook_draws_the_sweep(sweep_file, tmp_path, monkeypatch):
    jupytext = pytest.importorskip("jupytext")
    nbclient = pytest.importorskip("nbclient")
    _, out = sweep_file
    monkeypatch.setenv("DEMWARP_SMOKE", "1")
    monkeypatch.setenv("DEMWARP_RESULTS", str(out / "runs"))
    monkeypatch.setenv("DEMWARP_FIGURES", str(tmp_path))
    monkeypatch.setenv("MPLBACKEND", "Agg")
    path = ROOT / "notebooks" / "01_morphology.py"
    client = nbclient.NotebookClient(jupytext.read(path), timeout=300, kernel_name="python3",
                                     resources={"metadata": {"path": str(path.parent)}})
    client.execute()
    assert (tmp_path / "fig2_morphology.png").exists()


@pytest.mark.parametrize("name,beds,runs", [("study_phi0554", 1, 23), ("study_phi0602", 1, 8),
                                            ("study_phi0629", 1, 8)])
def test_paper_sweeps_plan(name, beds, runs):
    """The study's sweep files validate every run's scene and share the beds as meant."""
    from demwarp.sweep import load_sweep, plan

    b, impacts = plan(load_sweep(ROOT / "scenarios" / "paper" / f"{name}.yaml"))
    assert len(b) == beds and len(impacts) == runs
    assert not [j for j in impacts if j.get("status") == "invalid"]


def test_bad_sweep_file_is_one_line(tmp_path, capsys):
    from demwarp.sweep import main

    p = tmp_path / "s.yaml"
    p.write_text("base: nowhere.yaml\ngrid: {}\n")
    assert main([str(p)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "base" in err[0] and "does not exist" in err[0]
