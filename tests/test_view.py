"""python -m demwarp.view (the ParaView scene of a run) and the run's files in ParaView's own readers (Xdmf3ReaderS,
Xdmf3ReaderT, PVDReader): run where ParaView's pvbatch is installed; the command's one-line errors everywhere."""

import json
import os
import shutil
import subprocess
import sys
import textwrap

import h5py
import pytest

from demwarp import view

HAS_PARAVIEW = shutil.which("pvbatch") is not None and (os.environ.get("DISPLAY") or shutil.which("Xvfb"))
paraview = pytest.mark.skipif(not HAS_PARAVIEW, reason="ParaView's pvbatch (and Xvfb) not installed")


def test_view_names_what_is_missing(tmp_path, monkeypatch, pipeline_run, capsys):
    """No pvbatch, no series.pvd, no display without Xvfb: exit 2 with one line naming the cause."""
    monkeypatch.setattr(shutil, "which", lambda name: None)
    assert view.main([str(pipeline_run)]) == 2
    assert "pvbatch is not on PATH" in capsys.readouterr().err
    with pytest.raises(ValueError, match="no such file"):
        view.command(tmp_path, pvbatch="/usr/bin/pvbatch")
    monkeypatch.delenv("DISPLAY", raising=False)
    with pytest.raises(ValueError, match="no display and no Xvfb"):
        view.command(pipeline_run, pvbatch="/usr/bin/pvbatch")
    monkeypatch.setenv("DISPLAY", ":0")
    args = view.command(pipeline_run, pvbatch="/usr/bin/pvbatch", png="a.png", time=0.05)
    assert args[:2] == ["/usr/bin/pvbatch", str(view.SCRIPT)] and args[-4:] == ["--png", "a.png", "--time", "0.05"]


@paraview
def test_view_writes_a_state_and_a_picture(pipeline_run, tmp_path):
    png, state = tmp_path / "view.png", tmp_path / "view.pvsm"
    done = subprocess.run([sys.executable, "-m", "demwarp.view", str(pipeline_run), "--png", str(png), "--state",
                           str(state), "--size", "400", "300"], capture_output=True, text=True, timeout=300, check=False)
    assert done.returncode == 0, done.stderr
    assert png.stat().st_size > 10_000 and png.read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    text = state.read_text()
    assert "series.pvd" in text and "Point Gaussian" in text


PROBE = textwrap.dedent("""
    import json, sys
    import paraview.simple as ps
    from paraview import servermanager as sm
    run, out = sys.argv[1], {}
    for name in ("Xdmf3ReaderS", "Xdmf3ReaderT"):
        r = getattr(ps, name)(FileName=[run + "/result.xdmf"])
        r.UpdatePipelineInformation()
        rows = []
        for t in r.TimestepValues:
            r.UpdatePipeline(t)
            d = sm.Fetch(r)
            while d.IsA("vtkMultiBlockDataSet"):
                d = d.GetBlock(0)
            pd = d.GetPointData()
            rows.append([t, d.GetNumberOfPoints(), sorted(pd.GetArrayName(i) for i in range(pd.GetNumberOfArrays()))])
        out[name] = rows
    r = ps.PVDReader(FileName=run + "/vtk/series.pvd")
    r.UpdatePipelineInformation()
    rows = []
    for t in r.TimestepValues:
        r.UpdatePipeline(t)
        d = sm.Fetch(r)
        rows.append([t, [[d.GetMetaData(i).Get(d.NAME()), d.GetBlock(i).GetNumberOfPoints()]
                         for i in range(d.GetNumberOfBlocks())]])
    out["PVDReader"] = rows
    print("JSON" + json.dumps(out))
""")


@paraview
def test_paraview_readers_read_the_whole_series(pipeline_run, tmp_path):
    """ParaView's Xdmf3 readers give, at every frame of both beds, the H5MD grain count with velocity,
    angular_velocity, radius, species, id and granular_temperature; its PVD reader three blocks named grains,
    projectile and container at every time."""
    (tmp_path / "probe.py").write_text(PROBE)
    done = view.run_pvbatch(["pvbatch", str(tmp_path / "probe.py"), str(pipeline_run)], timeout=300)
    line = [x for x in done.stdout.splitlines() if x.startswith("JSON")]
    assert line, done.stderr[-2000:]
    got = json.loads(line[0][4:])
    counts = {}
    with h5py.File(pipeline_run / "result.h5") as f:
        for group in ("settled", "grains"):
            for t in f[f"particles/{group}/position/time"][...]:
                counts[round(float(t), 9)] = f[f"particles/{group}/radius"].shape[0]
    arrays = sorted(["velocity", "angular_velocity", "radius", "species", "id", "granular_temperature"])
    for name in ("Xdmf3ReaderS", "Xdmf3ReaderT"):
        assert [round(t, 9) for t, _, _ in got[name]] == sorted(counts)
        assert all(n == counts[round(t, 9)] and a == arrays for t, n, a in got[name]), name
    assert len(got["PVDReader"]) == len(counts)
    assert all([b for b, _ in blocks] == ["grains", "projectile", "container"] for _, blocks in got["PVDReader"])


@pytest.mark.skipif(shutil.which("Xvfb") is None, reason="Xvfb not installed")
def test_virtual_displays_are_private_and_go_away(monkeypatch):
    """Without a display each view gets an Xvfb server of its own, up before the block runs and gone after it;
    one that cannot start says so in one line."""
    monkeypatch.delenv("DISPLAY", raising=False)
    with view.virtual_display() as a, view.virtual_display() as b:
        sockets = [f"/tmp/.X11-unix/X{env['DISPLAY'][1:]}" for env in (a, b)]
        assert a["DISPLAY"] != b["DISPLAY"] and all(os.path.exists(x) for x in sockets)
    assert not any(os.path.exists(x) for x in sockets)
    with pytest.raises(RuntimeError, match="Xvfb did not start"), view.virtual_display(xvfb="/bin/false"):
        pass
