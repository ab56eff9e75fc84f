"""``result.h5`` in MDAnalysis: the grains of one bed as a Universe whose trajectory is the H5MD frames.

MDAnalysis' own H5MD reader cannot open a demwarp file as it stands (MDAnalysis 2.11): its unit table has no metre
(lengths only in Å, nm, pm, fm), it compares the ``unit`` attributes as Python strings while H5MD's units module
writes fixed-length ASCII (bytes in h5py), it reads the first particle group only, and it copies every observable
into each frame by the frame's index although demwarp samples observables on their own clock. :class:`DemwarpReader`
is that reader with those four points changed (format ``"DEMWARP"``); :func:`universe` builds the Universe::

    from demwarp.io.mdanalysis import universe
    u = universe("runs/impact-small/result.h5")              # the bed after the trim; group="settled" before it
    for ts in u.trajectory:
        print(ts.time, u.atoms.positions.mean(axis=0))       # SI: s, m (no conversion to Å)

Atoms carry the grains' ``ids`` (stable through the trim), ``radii`` [m] and ``types`` (material names). The
observables stay in ``result.h5`` (``demwarp.io.reader``).
"""

from __future__ import annotations

import numpy as np

from . import schema


def _reader_class():
    from MDAnalysis.coordinates.H5MD import H5MDReader

    class DemwarpReader(H5MDReader):
        """MDAnalysis' H5MD reader for demwarp's ``result.h5``: SI units kept (``convert_units`` is always off),
        one particle group chosen by ``group``, the observables left out of the frames."""

        format = "DEMWARP"
        UNITS = (("time", "s"), ("length", "m"), ("velocity", "m/s"), ("force", None))

        def __init__(self, filename, group=schema.GRAINS, **kwargs):
            self._group = group
            kwargs["convert_units"] = False
            super().__init__(filename, **kwargs)

        @staticmethod
        def _format_hint(thing):  # (never chosen for a plain h5py.File: H5MDReader is)
            return False

        def open_trajectory(self):
            super().open_trajectory()
            if self._group not in self._file["particles"]:
                names = ", ".join(self._file["particles"])
                raise ValueError(f"{self.filename}: no particle group {self._group!r} (it has: {names})")
            self._particle_group = self._file["particles"][self._group]

        def _set_translated_units(self):
            for path, field in (("position/time", "time"), ("position/value", "position"),
                                ("velocity/value", "velocity")):  # (the units MDAnalysis asks for, as written)
                unit = self._particle_group[path].attrs.get("unit", b"")
                unit = unit.decode() if isinstance(unit, bytes) else str(unit)
                if unit != schema.UNITS[field]:
                    raise ValueError(f"{self.filename}: {path} is in {unit!r}, not {schema.UNITS[field]!r}")
            self.units = dict(self.UNITS)

        def _copy_to_data(self):
            g = self._particle_group["position"]
            self.ts.time = float(g["time"][self._frame])
            self.ts.data["step"] = int(g["step"][self._frame])

    return DemwarpReader


_READER = None


def reader_class():
    """The MDAnalysis reader class for demwarp files (built on first use: MDAnalysis is imported only then)."""
    global _READER
    if _READER is None:
        _READER = _reader_class()
    return _READER


def universe(path, group: str = schema.GRAINS):
    """An ``MDAnalysis.Universe`` of the grains of ``/particles/<group>`` of ``path``, their frames its
    trajectory (SI units). Needs MDAnalysis (``pip install MDAnalysis``)."""
    try:
        import MDAnalysis as mda
    except ImportError as e:
        raise ImportError("demwarp.io.mdanalysis needs MDAnalysis: pip install MDAnalysis") from e
    import h5py

    with h5py.File(path, "r") as f:
        if group not in f["particles"]:
            raise ValueError(f"{path}: no particle group {group!r} (it has: {', '.join(f['particles'])})")
        g = f[schema.particles(group)]
        ids, radius, species = g["id"][...], g["radius"][...], g["species"][...]
        names = [x.decode() for x in g["species"].attrs["names"]]
    u = mda.Universe.empty(len(ids), trajectory=False)
    u.add_TopologyAttr("ids", np.asarray(ids))
    u.add_TopologyAttr("radii", np.asarray(radius, dtype=float))
    u.add_TopologyAttr("types", np.array([names[s] for s in species], dtype=object))
    u.load_new(str(path), format=reader_class(), group=group)
    return u
