"""ParaView output: VTK point clouds and the .pvd index read back intact; the XDMF sidecar read by VTK."""

import xml.etree.ElementTree as ET
from pathlib import Path

import h5py
import numpy as np
import pytest

from demwarp.analysis import granular_temperature
from demwarp.scenario import main

ROOT = Path(__file__).resolve().parents[1]

pv = pytest.importorskip("pyvista")


@pytest.fixture(scope="module")
def run_dir(tmp_path_factory):
    out = tmp_path_factory.mktemp("pv")
    args = [str(ROOT / "scenarios" / "bed_small.yaml"), "--quiet", "--device", "cpu", "--out", str(out)]
    for s in ("grains.count=300", "stages.settle.max_time=0.03", "stages.relax.time=0.002",
              "output.snapshot_every=0.01"):
        args += ["--set", s]
    assert main(args) == 0
    return out


def test_vtk_frames_read_back(run_dir):
    """Each grains_NNNNN.vtp holds the frame's points and arrays; series.pvd lists them with their times."""
    pvd = ET.parse(run_dir / "vtk" / "series.pvd").getroot()
    entries = [d.attrib for d in pvd.iter("DataSet") if d.attrib["file"].startswith("grains_")]
    with h5py.File(run_dir / "result.h5") as f:
        g = f["particles/grains"]
        x, v, t = g["position/value"][-1], g["velocity/value"][-1], g["position/time"][-1]
        r = g["radius"][...]
    last = pv.read(run_dir / "vtk" / entries[-1]["file"])
    assert float(entries[-1]["timestep"]) == pytest.approx(t)
    np.testing.assert_allclose(last.points, x)
    np.testing.assert_allclose(last.point_data["velocity"], v)
    np.testing.assert_allclose(last.point_data["radius"], r)
    for name in ("angular_velocity", "species", "id", "granular_temperature"):
        assert name in last.point_data
    assert np.all(last.point_data["granular_temperature"] >= 0)
    assert (run_dir / "vtk" / "container.vtp").exists() and pv.read(run_dir / "vtk" / "container.vtp").n_cells > 0
    times = [float(e["timestep"]) for e in entries]
    assert times == sorted(times) and len(times) >= 4


def test_xdmf_sidecar_opens_in_vtk(run_dir):
    """VTK's XDMF reader opens result.xdmf as a time series whose points are the H5MD positions."""
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy

    reader = vtk.vtkXdmfReader()
    reader.SetFileName(str(run_dir / "result.xdmf"))
    reader.UpdateInformation()
    info = reader.GetOutputInformation(0)
    steps = info.Get(vtk.vtkStreamingDemandDrivenPipeline.TIME_STEPS())
    with h5py.File(run_dir / "result.h5") as f:
        times = f["particles/grains/position/time"][...]
        x_last = f["particles/grains/position/value"][-1]
    assert len(steps) == len(times)
    reader.UpdateTimeStep(steps[-1])
    out = reader.GetOutputDataObject(0)
    if out.IsA("vtkMultiBlockDataSet"):
        out = out.GetBlock(0)
    np.testing.assert_allclose(vtk_to_numpy(out.GetPoints().GetData()), x_last)


def test_granular_temperature_of_a_known_field():
    """θ = (1/3)|u − ū_cell|²: zero for a uniform flow, (1/3)·σ² per component-sum for ± fluctuations."""
    x = np.random.default_rng(0).uniform(0, 1, (1000, 3))
    u = np.tile([1.0, 2.0, 3.0], (1000, 1))
    assert np.allclose(granular_temperature(x, u, 0.5), 0)
    du = np.where(np.arange(1000)[:, None] % 2 == 0, 0.1, -0.1) * np.array([[1.0, 0.0, 0.0]])
    theta = granular_temperature(np.zeros((1000, 3)), u + du, 10.0)  # one cell: mean exactly u
    assert np.allclose(theta, 0.01 / 3)
