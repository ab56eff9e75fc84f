"""Output for ParaView: VTK point clouds with a ``series.pvd`` index, and an XDMF sidecar for ``result.h5``.

- ``vtk/grains_NNNNN.vtp``: the grains as points with ``radius`` [m], ``velocity`` [m/s],
  ``angular_velocity`` [rad/s], ``species``, ``id`` and ``granular_temperature`` [m²/s²]; written
  through pyvista (VTK). ``vtk/projectile_NNNNN.vtp``: the projectile likewise. ``vtk/container.vtp``:
  the walls as a surface. ``vtk/series.pvd`` lists every frame with its simulated time and is rewritten
  after each frame, so a running simulation can be watched. Show grains as spheres with the
  *Point Gaussian* representation, *Scale By* ``radius``, *Gaussian Radius* 1, shader *Sphere*.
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


class WriterVTK:
    """Writes the ``vtk/`` folder of a run (see the module docstring)."""

    def __init__(self, out_dir, container, *, resume_time=None):
        """``resume_time``: continue an earlier run's series, keeping its frames up to that time [s]."""
        import pyvista  # noqa: F401  (fail early when missing)

        self.dir = Path(out_dir) / "vtk"
        self.dir.mkdir(parents=True, exist_ok=True)
        self.container = container
        self.entries = []
        self.count = 0
        self._container_written = False
        if resume_time is not None and (self.dir / "series.pvd").exists():
            import xml.etree.ElementTree as ET

            for d in ET.parse(self.dir / "series.pvd").getroot().iter("DataSet"):
                a = d.attrib
                if a["file"] == "container.vtp":
                    self._container_written = True
                elif float(a["timestep"]) <= resume_time:
                    self.entries.append((float(a["timestep"]), int(a["part"]), a["file"]))
                    self.count = max(self.count, int(a["file"].rsplit("_", 1)[1].split(".")[0]) + 1)

    def frame(self, time, position, velocity, angular_velocity, radius, species, ids, projectile=None, fields=None):
        """Write one frame (grains in stable-id order; ``projectile`` a dict of (P, 3) arrays and radii; ``fields``
        more per-grain arrays by name, e.g. the granular temperature the runner computed)."""
        import pyvista as pv

        if not self._container_written and self.container.shape != "none":
            height = float(np.max(position[:, 2] + radius)) if len(radius) else 1.0
            surface = container_surface(self.container, 1.1 * height)
            if surface is not None:
                surface.save(self.dir / "container.vtp")
            self._container_written = True
        k = self.count
        # a second frame at the same time (the trimmed bed after the settled one) replaces the first in the index
        self.entries = [e for e in self.entries if e[0] != time]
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
        self.entries.append((time, 0, name))
        if projectile is not None:
            body = pv.PolyData(np.asarray(projectile["position"], dtype=np.float64))
            for key in ("radius", "velocity", "angular_velocity"):
                body.point_data[key] = np.asarray(projectile[key], dtype=np.float64)
            pname = f"projectile_{k:05d}.vtp"
            body.save(self.dir / pname)
            self.entries.append((time, 1, pname))
        self.count += 1
        self._write_pvd()

    def _write_pvd(self):
        lines = ['<?xml version="1.0"?>', '<VTKFile type="Collection" version="0.1" byte_order="LittleEndian">',
                 "  <Collection>"]
        for time, part, name in self.entries:
            lines.append(f'    <DataSet timestep="{time!r}" group="" part="{part}" file="{name}"/>')
        if self._container_written and (self.dir / "container.vtp").exists():
            t0 = self.entries[0][0] if self.entries else 0.0
            lines.append(f'    <DataSet timestep="{t0!r}" group="" part="2" file="container.vtp"/>')
        lines += ["  </Collection>", "</VTKFile>", ""]
        tmp = self.dir / "series.pvd.tmp"
        tmp.write_text("\n".join(lines))
        tmp.replace(self.dir / "series.pvd")


def write_xdmf(h5file, xdmf_path, group=schema.GRAINS):
    """Write an XDMF 2 sidecar for ``/particles/<group>`` of an open H5MD file (Polyvertex grids, HyperSlabs
    into the datasets; the sidecar sits beside the HDF5 file and names it relatively)."""
    g = h5file[f"particles/{group}"]
    times = g["position/time"][...]
    n = g["position/value"].shape[1]
    frames = g["position/value"].shape[0]
    src = Path(h5file.filename).name
    precision = {name: g[f"{name}/value"].dtype.itemsize for name in ("position", "velocity", "angular_velocity")}

    def slab(name, k, width):
        dims = f"1 {n} {width}" if width else f"1 {n}"
        start = f"{k} 0 0" if width else f"{k} 0"
        stride = "1 1 1" if width else "1 1"
        count = f"1 {n} {width}" if width else f"1 {n}"
        full = f"{frames} {n} {width}" if width else f"{frames} {n}"
        return (f'<DataItem ItemType="HyperSlab" Dimensions="{dims}" Type="HyperSlab">'
                f'<DataItem Dimensions="3 {3 if width else 2}" Format="XML">{start} {stride} {count}</DataItem>'
                f'<DataItem Dimensions="{full}" NumberType="Float" Precision="{precision[name]}" Format="HDF">'
                f"{src}:/particles/{group}/{name}/value</DataItem></DataItem>")

    grids = []
    for k, t in enumerate(times):
        grids.append(
            f'<Grid Name="{group}_{k}" GridType="Uniform"><Time Value="{float(t)!r}"/>'
            f'<Topology TopologyType="Polyvertex" NumberOfElements="{n}"/>'
            f'<Geometry GeometryType="XYZ">{slab("position", k, 3)}</Geometry>'
            f'<Attribute Name="velocity" AttributeType="Vector" Center="Node">{slab("velocity", k, 3)}</Attribute>'
            f'<Attribute Name="angular_velocity" AttributeType="Vector" Center="Node">'
            f'{slab("angular_velocity", k, 3)}</Attribute>'
            f'<Attribute Name="radius" AttributeType="Scalar" Center="Node"><DataItem Dimensions="{n}" '
            f'NumberType="Float" Precision="8" Format="HDF">{src}:/particles/{group}/radius</DataItem></Attribute>'
            f'<Attribute Name="species" AttributeType="Scalar" Center="Node"><DataItem Dimensions="{n}" '
            f'NumberType="Int" Precision="4" Format="HDF">{src}:/particles/{group}/species</DataItem></Attribute>'
            "</Grid>")
    text = ('<?xml version="1.0" ?>\n<Xdmf Version="2.0"><Domain>'
            f'<Grid Name="{group}" GridType="Collection" CollectionType="Temporal">' + "".join(grids)
            + "</Grid></Domain></Xdmf>\n")
    tmp = Path(str(xdmf_path) + ".tmp")
    tmp.write_text(text)
    tmp.replace(xdmf_path)


def pyvista_available() -> bool:
    try:
        import pyvista  # noqa: F401
    except ImportError:
        return False
    return True


