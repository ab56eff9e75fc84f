"""Output for ParaView: VTK point clouds with a ``series.pvd`` index, and an XDMF sidecar for ``result.h5``.

- ``vtk/grains_NNNNN.vtp``: the grains as points with ``radius`` [m], ``velocity`` [m/s],
  ``angular_velocity`` [rad/s], ``species``, ``id`` (stable through the trim) and ``granular_temperature``
  [m²/s²]; written through pyvista (VTK). ``vtk/projectile_NNNNN.vtp``: the projectile likewise
  (``projectile_none.vtp``, no points, before the impact). ``vtk/container.vtp``: the walls as a surface.
  ``vtk/series.pvd`` lists, at every time, the same three named blocks in the same order (grains,
  projectile, container) and is rewritten after each frame, so a running simulation can be watched.
  Show grains as spheres with the *Point Gaussian* representation, *Scale By* ``radius`` with
  *Use Scale Function* off, *Gaussian Radius* 1, shader *Sphere* (``python -m demwarp.view`` does it).
- ``result.xdmf``: an XDMF 2 temporal collection whose grids point into ``result.h5`` (HyperSlabs of the
  H5MD datasets, no copy), so ParaView opens the HDF5 directly as a time series.

pyvista is optional: without it, VTK output is skipped with a warning (GPU machines may lack it).
"""

from __future__ import annotations

import logging
from pathlib import Path

import numpy as np

from . import schema

log = logging.getLogger(__name__)


def container_surface(container, height):
    """The container's walls as a pyvista surface (cylinder side + floor, or the box's five faces)."""
    import pyvista as pv

    if container.shape == "cylinder":
        r = 0.5 * container.diameter
        side = pv.CylinderStructured(radius=r, height=height, center=(0, 0, 0.5 * height), direction=(0, 0, 1),
                                     theta_resolution=96, z_resolution=2).extract_surface(algorithm=None)
        floor = pv.Disc(center=(0, 0, 0), inner=0, outer=r, normal=(0, 0, 1), c_res=96)
        return side.merge(floor).extract_surface(algorithm=None)
    if container.shape == "box":
        lx, ly = container.size
        box = pv.Box(bounds=(-0.5 * lx, 0.5 * lx, -0.5 * ly, 0.5 * ly, 0.0, height))
        return box
    if container.shape == "floor":
        return pv.Plane(center=(0, 0, 0), direction=(0, 0, 1), i_size=1.0, j_size=1.0)
    return None


#: the blocks of every time of ``series.pvd``, in order (ParaView names them from the ``name`` attribute)
BLOCKS = ("grains", "projectile", "container")
#: the projectile's file at the times without one (no points, the same arrays): the block numbering never shifts
NO_PROJECTILE = "projectile_none.vtp"
CONTAINER = "container.vtp"


class WriterVTK:
    """Writes the ``vtk/`` folder of a run (see the module docstring). Every time of ``series.pvd`` lists the same
    blocks, named, in the same order: grains (part 0), projectile (part 1; an empty point set before the impact)
    and the container (part 2, one file shown at every time; absent for ``shape: none``)."""

    def __init__(self, out_dir, container, *, resume_time=None):
        """``resume_time``: continue an earlier run's series, keeping its frames up to that time [s]."""
        import pyvista  # noqa: F401  (fail early when missing)

        self.dir = Path(out_dir) / "vtk"
        self.dir.mkdir(parents=True, exist_ok=True)
        self.container = container
        self.frames = []  # (time [s], grains file, projectile file or None)
        self.count = 0
        self._container_written = False
        if resume_time is not None and (self.dir / "series.pvd").exists():
            self._read_series(resume_time)

    def _read_series(self, resume_time):
        """The frames of an earlier run's ``series.pvd`` up to ``resume_time`` [s]."""
        import xml.etree.ElementTree as ET

        by_time = {}
        for d in ET.parse(self.dir / "series.pvd").getroot().iter("DataSet"):
            a = d.attrib
            if a["file"] == CONTAINER:
                self._container_written = True
                continue
            t = float(a["timestep"])
            if t > resume_time or a["file"] == NO_PROJECTILE:
                continue
            entry = by_time.setdefault(t, [None, None])
            entry[0 if a["file"].startswith("grains_") else 1] = a["file"]
            self.count = max(self.count, int(a["file"].rsplit("_", 1)[1].split(".")[0]) + 1)
        self.frames = [(t, g, p) for t, (g, p) in sorted(by_time.items()) if g is not None]
        listed = {name for frame in self.frames for name in frame[1:]}
        self._remove(*(p.name for p in self.dir.glob("*_[0-9]*.vtp") if p.name not in listed))  # (after the point)

    def _remove(self, *files):
        for name in files:
            if name is not None:
                (self.dir / name).unlink(missing_ok=True)

    def frame(self, time, position, velocity, angular_velocity, radius, species, ids, projectile=None, fields=None):
        """Write one frame (grains in stable-id order; ``projectile`` a dict of (P, 3) arrays and radii; ``fields``
        more per-grain arrays by name, e.g. the granular temperature the runner computed)."""
        import pyvista as pv

        if not self._container_written and self.container.shape != "none":
            height = float(np.max(position[:, 2] + radius)) if len(radius) else 1.0
            surface = container_surface(self.container, 1.1 * height)
            if surface is not None:
                surface.save(self.dir / CONTAINER)
            self._container_written = True
        k = self.count
        # a second frame at the same time (the trimmed bed after the settled one) replaces the first, files and all
        for _, *files in [f for f in self.frames if f[0] == time]:
            self._remove(*files)
        self.frames = [f for f in self.frames if f[0] != time]
        cloud = pv.PolyData(np.asarray(position, dtype=np.float64))
        cloud.point_data["radius"] = np.asarray(radius, dtype=np.float64)
        cloud.point_data["velocity"] = np.asarray(velocity, dtype=np.float64)
        cloud.point_data["angular_velocity"] = np.asarray(angular_velocity, dtype=np.float64)
        cloud.point_data["species"] = np.asarray(species, dtype=np.int32)
        cloud.point_data["id"] = np.asarray(ids, dtype=np.int32)
        for key, values in (fields or {}).items():
            cloud.point_data[key] = np.asarray(values)
        name = f"grains_{k:05d}.vtp"
        cloud.save(self.dir / name)
        pname = None
        if projectile is not None:
            pname = f"projectile_{k:05d}.vtp"
            _projectile_points(projectile).save(self.dir / pname)
        elif not (self.dir / NO_PROJECTILE).exists():
            _projectile_points(None).save(self.dir / NO_PROJECTILE)
        self.frames.append((time, name, pname))
        self.count += 1
        self._write_pvd()

    def _write_pvd(self):
        lines = ['<?xml version="1.0"?>', '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
                 "  <Collection>"]
        container = self._container_written and (self.dir / CONTAINER).exists()
        for time, grains, projectile in self.frames:
            files = [grains, projectile or NO_PROJECTILE] + ([CONTAINER] if container else [])
            for part, (block, name) in enumerate(zip(BLOCKS, files)):
                lines.append(f'    <DataSet timestep="{time!r}" group="" part="{part}" name="{block}" file="{name}"/>')
        lines += ["  </Collection>", "</VTKFile>", ""]
        tmp = self.dir / "series.pvd.tmp"
        tmp.write_text("\n".join(lines))
        tmp.replace(self.dir / "series.pvd")


def _projectile_points(projectile):
    """The projectile(s) as points with ``radius`` [m], ``velocity`` [m/s], ``angular_velocity`` [rad/s]; no points
    for ``None``."""
    import pyvista as pv

    if projectile is None:  # (pyvista refuses empty arrays: VTK's own)
        from vtkmodules.vtkCommonCore import vtkDoubleArray, vtkPoints
        from vtkmodules.vtkCommonDataModel import vtkPolyData

        empty = vtkPolyData()
        empty.SetPoints(vtkPoints())
        for key, width in (("radius", 1), ("velocity", 3), ("angular_velocity", 3)):
            array = vtkDoubleArray()
            array.SetName(key)
            array.SetNumberOfComponents(width)
            empty.GetPointData().AddArray(array)
        return pv.wrap(empty)
    body = pv.PolyData(np.asarray(projectile["position"], dtype=np.float64).reshape(-1, 3))
    for key in ("radius", "velocity", "angular_velocity"):
        body.point_data[key] = np.asarray(projectile[key], dtype=np.float64)
    return body


def write_xdmf(h5file, xdmf_path):
    """Write the XDMF sidecars of an open H5MD file: ``xdmf_path`` in XDMF 3 (ParaView's Xdmf3 readers, the ones
    it picks for ``.xdmf``) and the same path with the suffix ``.xdmf2`` in XDMF 2 (ParaView's legacy *XDMF
    Reader*, VTK's ``vtkXdmfReader``, VisIt). Both are one temporal collection over every bed of the run
    (``settled``, then ``grains``; at a time both have, the trimmed bed), each frame a Polyvertex grid whose
    arrays point into the HDF5 file (hyperslabs of the H5MD datasets, no copy): velocity, angular_velocity,
    radius, species, id and granular_temperature. The sidecars name the HDF5 file relatively. (The datasets'
    shapes are read once per bed, not per frame: a run rewrites the sidecars after every frame.)"""
    src = Path(h5file.filename).name
    beds = {group: _xdmf_bed(h5file[schema.particles(group)], src)
            for group in (schema.SETTLED, schema.GRAINS) if group in h5file["particles"]}
    by_time = {}
    for group, bed in beds.items():
        for k, t in enumerate(bed["times"]):
            by_time[float(t)] = (group, k)
    frames = [(group, k, t) for t, (group, k) in sorted(by_time.items())]
    for version, path in ((3, Path(xdmf_path)), (2, Path(xdmf_path).with_suffix(".xdmf2"))):
        grids = "".join(_xdmf_grid(beds[group], group, k, t, version) for group, k, t in frames)
        text = (f'<?xml version="1.0" ?>\n<Xdmf Version="{version}.0"><Domain>'
                '<Grid Name="grains" GridType="Collection" CollectionType="Temporal">' + grids
                + "</Grid></Domain></Xdmf>\n")
        tmp = Path(str(path) + ".tmp")
        tmp.write_text(text)
        tmp.replace(path)


#: the arrays of a sidecar's grid: (name, XDMF attribute type, a time series?)
_XDMF_ARRAYS = (("velocity", "Vector", True), ("angular_velocity", "Vector", True), ("radius", "Scalar", False),
                ("species", "Scalar", False), ("id", "Scalar", False), (schema.TEMPERATURE, "Scalar", True))


def _xdmf_bed(h5group, src):
    """What the sidecars need of one particle group: its frame times and, per array, (path, shape, number type,
    bytes per number)."""
    arrays = {}
    for name, _, series in (("position", "", True), *_XDMF_ARRAYS):
        key = f"{name}/value" if series else name
        if key in h5group:
            d = h5group[key]
            arrays[name] = (f"{src}:{d.name}", d.shape, "Int" if d.dtype.kind in "iu" else "Float", d.dtype.itemsize)
    return {"n": h5group["radius"].shape[0], "times": h5group["position/time"][...], "arrays": arrays}


def _xdmf_item(array, k, version):
    """The DataItem of frame ``k`` of a series (or of a per-grain array, ``k`` None) in XDMF ``version``."""
    path, shape, kind, size = array
    leaf = f'NumberType="{kind}" Precision="{size}" Format="HDF"'
    if k is None:
        return f'<DataItem Dimensions="{shape[0]}" {leaf}>{path}</DataItem>'
    tail = shape[1:]
    full, count = " ".join(map(str, shape)), " ".join(map(str, (1, *tail)))
    start, stride = " ".join(map(str, (k,) + (0,) * len(tail))), " ".join(["1"] * len(shape))
    if version == 3:  # Xdmf3's hyperslab of a heavy dataset: path|start:stride:count:dimensions
        return f'<DataItem Dimensions="{" ".join(map(str, tail))}" {leaf}>{path}|{start}:{stride}:{count}:{full}' \
               "</DataItem>"
    return (f'<DataItem ItemType="HyperSlab" Dimensions="{count}" Type="HyperSlab">'
            f'<DataItem Dimensions="3 {len(shape)}" Format="XML">{start} {stride} {count}</DataItem>'
            f'<DataItem Dimensions="{full}" {leaf}>{path}</DataItem></DataItem>')


def _xdmf_grid(bed, group, k, time, version):
    arrays = bed["arrays"]
    attributes = "".join(
        f'<Attribute Name="{name}" AttributeType="{kind}" Center="Node">'
        f"{_xdmf_item(arrays[name], k if series else None, version)}</Attribute>"
        for name, kind, series in _XDMF_ARRAYS
        if name in arrays and (not series or arrays[name][1][0] > k))  # (θ: absent before a resume added it)
    return (f'<Grid Name="{group}_{k}" GridType="Uniform"><Time Value="{time!r}"/>'
            f'<Topology TopologyType="Polyvertex" NumberOfElements="{bed["n"]}"/>'
            f'<Geometry GeometryType="XYZ">{_xdmf_item(arrays["position"], k, version)}</Geometry>'
            f"{attributes}</Grid>")


def pyvista_available() -> bool:
    try:
        import pyvista  # noqa: F401
    except ImportError:
        return False
    return True


