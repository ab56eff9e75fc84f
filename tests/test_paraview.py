"""ParaView output read back with the real readers, over the whole series of a small settle → trim → relax → impact
run: the .pvd index and its .vtp files (pyvista's PVD reader on VTK's XML reader), the XDMF 2 sidecar (VTK's
vtkXdmfReader), the XDMF 3 sidecar (its hyperslabs resolved as Xdmf3 does; ParaView's Xdmf3 readers where ParaView
is installed, tests/test_view.py)."""

import re
import xml.etree.ElementTree as ET

import h5py
import numpy as np
import pytest

from demwarp.analysis import granular_temperature

pv = pytest.importorskip("pyvista")

ARRAYS = ("velocity", "angular_velocity", "radius", "species", "id", "granular_temperature")


def _h5_series(run):
    """Every frame of the run's beds in time order, as the sidecars list them: (time, group, index, arrays)."""
    out = {}
    with h5py.File(run / "result.h5") as f:
        for group in ("settled", "grains"):
            g = f[f"particles/{group}"]
            for k, t in enumerate(g["position/time"][...]):
                out[float(t)] = (group, k, {
                    "position": g["position/value"][k], "velocity": g["velocity/value"][k],
                    "angular_velocity": g["angular_velocity/value"][k], "radius": g["radius"][...],
                    "species": g["species"][...], "id": g["id"][...],
                    "granular_temperature": g["granular_temperature/value"][k]})
    return [(t, *out[t]) for t in sorted(out)]


def test_series_pvd_has_three_named_blocks_at_every_time(pipeline_run):
    """series.pvd lists grains, projectile and container, in that order and so named, at every time; pyvista's PVD
    reader gives, at each time, the H5MD frame's grains (before and after the trim), no projectile point before
    the impact and one after, and the container's surface throughout."""
    entries = [d.attrib for d in ET.parse(pipeline_run / "vtk" / "series.pvd").getroot().iter("DataSet")]
    by_time = {}
    for e in entries:
        by_time.setdefault(float(e["timestep"]), []).append((int(e["part"]), e["name"], e["file"]))
    assert all([(p, n) for p, n, _ in v] == [(0, "grains"), (1, "projectile"), (2, "container")]
               for v in by_time.values())
    series = _h5_series(pipeline_run)
    assert sorted(by_time) == pytest.approx([s[0] for s in series])
    reader = pv.get_reader(pipeline_run / "vtk" / "series.pvd")
    assert len(reader.time_values) == len(series)
    counts, impact_seen = set(), False
    for t, (time, group, k, h5) in zip(reader.time_values, series, strict=True):
        reader.set_active_time_value(t)
        grains, projectile, container = reader.read()
        np.testing.assert_allclose(grains.points, h5["position"])
        for name in ARRAYS:
            np.testing.assert_allclose(grains.point_data[name], h5[name], rtol=1e-6, atol=1e-12, err_msg=name)
        assert container.n_cells > 0
        assert set(projectile.point_data.keys()) >= {"radius", "velocity", "angular_velocity"}
        impact_seen |= projectile.n_points == 1
        assert projectile.n_points == (1 if impact_seen else 0)
        counts.add((group, grains.n_points))
    assert impact_seen and {g for g, _ in counts} == {"settled", "grains"}
    assert len({n for _, n in counts}) == 2  # (the trim removed grains)


def test_xdmf2_sidecar_reads_the_whole_series_in_vtk(pipeline_run):
    """VTK's vtkXdmfReader opens result.xdmf2 as one time series over both beds: at each time the frame's points
    and every array (id and the granular temperature included) equal the H5MD datasets."""
    import vtk
    from vtk.util.numpy_support import vtk_to_numpy

    reader = vtk.vtkXdmfReader()
    reader.SetFileName(str(pipeline_run / "result.xdmf2"))
    reader.UpdateInformation()
    steps = reader.GetOutputInformation(0).Get(vtk.vtkStreamingDemandDrivenPipeline.TIME_STEPS())
    series = _h5_series(pipeline_run)
    assert list(steps) == pytest.approx([s[0] for s in series])
    for step, (_, _, _, h5) in zip(steps, series, strict=True):
        reader.UpdateTimeStep(step)
        out = reader.GetOutputDataObject(0)
        while out.IsA("vtkMultiBlockDataSet"):
            out = out.GetBlock(0)
        np.testing.assert_allclose(vtk_to_numpy(out.GetPoints().GetData()), h5["position"])
        for name in ARRAYS:
            np.testing.assert_allclose(vtk_to_numpy(out.GetPointData().GetArray(name)), h5[name], rtol=1e-6,
                                       atol=1e-12, err_msg=name)


def test_xdmf3_sidecar_points_at_every_frame(pipeline_run):
    """result.xdmf (XDMF 3, what ParaView's Xdmf3 readers open) lists every frame of both beds, each DataItem a
    heavy-data path ``file:/dataset|start:stride:count:dims`` that selects exactly that frame's array."""
    root = ET.parse(pipeline_run / "result.xdmf").getroot()
    assert root.attrib["Version"] == "3.0"
    grids = root.find("Domain/Grid").findall("Grid")
    series = _h5_series(pipeline_run)
    assert [float(g.find("Time").attrib["Value"]) for g in grids] == pytest.approx([s[0] for s in series])
    with h5py.File(pipeline_run / "result.h5") as f:
        for grid, (_, _, _, h5) in zip(grids, series, strict=True):
            items = {"position": grid.find("Geometry/DataItem")}
            items.update({a.attrib["Name"]: a.find("DataItem") for a in grid.findall("Attribute")})
            assert set(items) == {"position", *ARRAYS}
            for name, item in items.items():
                path, _, slab = item.text.partition("|")
                data = f[path.split(":", 1)[1]]
                if slab:
                    start, stride, count, dims = ([int(x) for x in part.split()] for part in slab.split(":"))
                    assert dims == list(data.shape) and stride == [1] * data.ndim
                    value = data[tuple(slice(s, s + c) for s, c in zip(start, count, strict=True))][0]
                else:
                    value = data[...]
                assert [int(x) for x in item.attrib["Dimensions"].split()] == list(value.shape)
                np.testing.assert_array_equal(value, h5[name], err_msg=name)


def test_every_vtp_file_is_listed(pipeline_run):
    """No frame file is orphaned: the .vtp files in vtk/ are exactly those series.pvd names."""
    listed = {d.attrib["file"] for d in ET.parse(pipeline_run / "vtk" / "series.pvd").getroot().iter("DataSet")}
    on_disk = {p.name for p in (pipeline_run / "vtk").glob("*.vtp")}
    assert on_disk == listed and all(re.fullmatch(r"(grains|projectile)_\d{5}\.vtp|projectile_none\.vtp|"
                                                  r"container\.vtp", n) for n in on_disk)


def test_granular_temperature_of_a_known_field():
    """θ = (1/3)|u − ū_cell|²: zero for a uniform flow, (1/3)·σ² per component-sum for ± fluctuations."""
    x = np.random.default_rng(0).uniform(0, 1, (1000, 3))
    u = np.tile([1.0, 2.0, 3.0], (1000, 1))
    assert np.allclose(granular_temperature(x, u, 0.5), 0)
    du = np.where(np.arange(1000)[:, None] % 2 == 0, 0.1, -0.1) * np.array([[1.0, 0.0, 0.0]])
    theta = granular_temperature(np.zeros((1000, 3)), u + du, 10.0)  # one cell: mean exactly u
    assert np.allclose(theta, 0.01 / 3)


def test_granular_temperature_cells_match_a_direct_grouping():
    """The per-cell grouping behind θ (dense counting on a small grid, a sort on a wide one) equals grouping the
    grains cell by cell directly."""
    from demwarp.analysis.temperature import _cell_fluctuations

    rng = np.random.default_rng(1)
    for spread in (0.01, 1e3):  # (a grain far away makes the grid too large to count densely)
        x = rng.uniform(0, 0.01, (500, 3))
        x[0] = spread
        u = rng.normal(size=(500, 3))
        cells, inverse, counts, fluct_sq = _cell_fluctuations(x, u, 0.002, 0.0)
        key = np.floor(x / 0.002).astype(np.int64)
        want_cells, want_inverse, want_counts = np.unique(key, axis=0, return_inverse=True, return_counts=True)
        np.testing.assert_array_equal(cells, want_cells)
        np.testing.assert_array_equal(inverse, want_inverse.reshape(-1))
        np.testing.assert_array_equal(counts, want_counts)
        for c in range(len(cells)):
            members = inverse == c
            np.testing.assert_allclose(fluct_sq[members], ((u[members] - u[members].mean(0)) ** 2).sum(1))
