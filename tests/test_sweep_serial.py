"""Sweeps without Dask (``--scheduler serial``): in slots of fixed length (``--max-time``), and from the table of
an earlier sweep whose output is gone (``--skip-done``) — how the study's GPU campaign goes on across sessions."""

import csv
import sys
import time
from pathlib import Path

import numpy as np
import pytest
import yaml

ROOT = Path(__file__).resolve().parents[1]



def _sweep(tmp_path, heights, **sets):
    s = yaml.safe_load((ROOT / "scenarios" / "sweep_small.yaml").read_text())
    s["base"] = str(ROOT / "scenarios" / "sweep_small_base.yaml")
    s["grid"] = {"stages.impact.projectile.drop_height": heights}
    s.setdefault("set", {}).update(sets)
    s.pop("runs")
    path = tmp_path / "sweep.yaml"
    path.write_text(yaml.safe_dump(s))
    return path


def _table(out):
    with open(out / "table.csv") as fh:
        return list(csv.DictReader(fh))


def test_serial_sweep_in_slots_and_from_an_earlier_table(tmp_path, capsys):
    from demwarp.sweep import main

    path = _sweep(tmp_path, [0.02, 0.05])
    out = tmp_path / "out"
    # a slot of no time starts nothing: every run pending, exit 4 (call again)
    assert main([str(path), "--out", str(out), "--scheduler", "serial", "--max-time", "0"]) == 4
    assert [r["status"] for r in _table(out)] == ["pending", "pending"]
    # a slot long enough: the bed and both impacts, one after another
    assert main([str(path), "--out", str(out), "--scheduler", "serial", "--max-time", "900"]) == 0
    rows = _table(out)
    assert [r["status"] for r in rows] == ["ok", "ok"]
    assert all(float(r["penetration_depth"]) > 0 and r["device_name"] == "CPU" and r["date"] for r in rows)
    assert all(int(r["grain_count"]) > 0 and r["precision"] for r in rows)  # (what each row stands on)
    assert "one at a time" in capsys.readouterr().out
    # the campaign's pack (on the GPU machine) and ingest (here): rows and trajectories into a study folder
    sys.path.insert(0, str(ROOT / "tools"))
    import study_campaign

    study_campaign.pack(out, tmp_path / "packed")
    study_campaign.ingest(tmp_path / "packed", tmp_path / "study")
    runs, traj = study_campaign.load_runs(tmp_path / "study")
    assert sorted(r["drop_height"] for r in runs) == [0.02, 0.05] and set(traj) == {r["run"] for r in runs}
    assert all(t.time[0] == 0 and t.velocity_y[0] < 0 for t in traj.values())
    # each run's final crater profile comes with its trajectory, and reads the row's D_c again
    from demwarp import analysis

    for r in runs:
        d = np.load(tmp_path / "study" / "traj" / f"{r['run']}.npz")
        assert analysis.crater_diameter(d["crater_r"], d["crater_h"]) == pytest.approx(r["crater_diameter"],
                                                                                       rel=1e-6, nan_ok=True)
        assert np.isfinite(r["crater_diameter_level"]) or np.isnan(r["crater_diameter"])
    # the output directory gone, a third height added: only the new run (and its bed) are computed
    table = tmp_path / "campaign.csv"
    (out / "table.csv").rename(table)
    path = _sweep(tmp_path, [0.02, 0.05, 0.1])
    fresh = tmp_path / "fresh"
    assert main([str(path), "--out", str(fresh), "--scheduler", "serial", "--skip-done", str(table)]) == 0
    rows = _table(fresh)
    assert len(rows) == 1 and rows[0]["set:stages.impact.projectile.drop_height"] == "0.1"
    assert len(list((fresh / "beds").iterdir())) == 1


def test_a_run_stopped_at_the_slot_end_resumes(tmp_path):
    """run_job with a timeout sends SIGTERM: the outcome is interrupted, and the next call finishes the run (from
    its checkpoint when the scene had started stepping)."""
    from demwarp.sweep import load_sweep, plan, run_job

    # (the settle runs its whole 0.3 s: about 12 s on a CPU core of 2026-12-24, where the default bed's 4 s had
    # ended before a 6 s limit; 4 s stops it whatever the machine, started or not)
    path = _sweep(tmp_path, [0.05], **{"stages.settle.kinetic_energy_per_grain": 1e-15})
    beds, impacts = plan(load_sweep(path, out=tmp_path / "out"))
    bed = next(iter(beds.values()))
    first = run_job(bed, "cpu", timeout=4.0)
    assert first["status"] == "interrupted" and "resumable" in first["error"]
    t = time.perf_counter()
    again = run_job(bed, "cpu")
    assert again["status"] == "ok"
    assert again["wall_s"] == pytest.approx(first["wall_s"] + time.perf_counter() - t, abs=0.5)  # (both parts)
    assert run_job(impacts[0], "cpu", again)["status"] == "ok"


def test_dask_missing_is_one_line(tmp_path, capsys, monkeypatch):
    """Without distributed, a Dask sweep says what to do instead (one line, exit 2)."""
    import builtins

    from demwarp.sweep import main

    real = builtins.__import__

    def no_distributed(name, *a, **k):
        if name == "distributed" or name.startswith("distributed."):
            raise ImportError(name)
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", no_distributed)
    assert main([str(_sweep(tmp_path, [0.05])), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "--scheduler serial" in err[0]


def test_a_result_this_code_cannot_read_keeps_the_run_done(tmp_path):
    """A finished run whose result.h5 this code cannot read (written by newer code, or damaged) stays done in the
    table, with the cause in its error column; the file is left as it was."""
    import h5py

    from demwarp.sweep import load_sweep, plan, with_measures, write_table

    sweep = load_sweep(_sweep(tmp_path, [0.05]), out=tmp_path / "out")
    _, impacts = plan(sweep)
    job = impacts[0]
    Path(job["dir"]).mkdir(parents=True)
    with h5py.File(Path(job["dir"]) / "result.h5", "w") as f:
        f.attrs["written_by"] = "a later demwarp"
    outcome = with_measures({"id": job["id"], "status": "ok", "error": "", "wall_s": 1.0}, job)
    assert outcome["status"] == "ok" and "result.h5 could not be read" in outcome["error"]
    write_table(sweep, impacts, {job["id"]: outcome})
    (row,) = _table(sweep.out)
    assert row["status"] == "ok" and "KeyError" in row["error"]
    with h5py.File(Path(job["dir"]) / "result.h5") as f:
        assert f.attrs["written_by"] == "a later demwarp"
