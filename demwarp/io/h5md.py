"""HDF5 output in H5MD 1.1: grain time series, scalar observables, the scene, the stages (layout: ``schema``).

The file is flushed after every frame and sample, so a run stopped at any moment leaves a
readable file. Grain arrays are written in stable-id order, chunked by one frame of about 65536 grains
(docs/design.md §11): float series uncompressed (gzip saved ~20 % at ~35x the write time), integer arrays gzip.
"""

from __future__ import annotations

import os

import h5py
import numpy as np

from ..version import __version__
from . import schema
from .schema import UNITS

CHUNK_GRAINS = 65536


def default_author() -> str:
    """The user's name for ``/h5md/author``: the account's full name (the GECOS field), else the login name."""
    import getpass

    try:
        import pwd

        gecos = pwd.getpwuid(os.getuid()).pw_gecos.split(",")[0].strip()
        if gecos:
            return gecos
    except (ImportError, KeyError, AttributeError):  # (no pwd on Windows; an account without an entry)
        pass
    try:
        return getpass.getuser()
    except Exception:  # noqa: BLE001  (getpass raises whatever the platform's lookup raises)
        return "unknown"


def unit_attribute(unit: str) -> np.bytes_:
    """A ``unit`` attribute as the H5MD units module writes it: a fixed-length ASCII string (e.g. ``m s-1``)."""
    return np.bytes_(unit.encode("ascii"))


def _series(group, name, shape_tail, dtype, unit=None):
    """An H5MD time series: ``value`` [frames, *shape_tail], ``step`` [frames], ``time`` [frames]."""
    g = group.create_group(name)
    chunk = (1, *[min(max(s, 1), CHUNK_GRAINS) if k == 0 else s for k, s in enumerate(shape_tail)])
    if not shape_tail:
        chunk = (1024,)
    v = g.create_dataset("value", shape=(0, *shape_tail), maxshape=(None, *shape_tail), dtype=dtype, chunks=chunk)
    if unit:
        v.attrs["unit"] = unit_attribute(unit)
    g.create_dataset("step", shape=(0,), maxshape=(None,), dtype=np.int64, chunks=(1024,))
    t = g.create_dataset("time", shape=(0,), maxshape=(None,), dtype=np.float64, chunks=(1024,))
    t.attrs["unit"] = unit_attribute("s")
    return g


def _append(series, step, time, value):
    _append_many(series, [step], [time], np.asarray(value)[None])


def _append_many(series, steps, times, values):
    """Append several samples at once (one resize per dataset)."""
    v = series["value"]
    k, m = v.shape[0], len(steps)
    v.resize(k + m, axis=0)
    v[k:] = values
    for name, x in (("step", steps), ("time", times)):
        d = series[name]
        d.resize(k + m, axis=0)
        d[k:] = x


class WriterH5MD:
    """Writes ``result.h5``. Use as a context manager, or call :meth:`close`."""

    def __init__(self, path, scene_yaml: str, *, author: str | None = None, device_name: str = "", run_id: str = ""):
        import warp

        self.file = h5py.File(path, "w")
        h = self.file.create_group("h5md")
        h.attrs["version"] = np.array([1, 1], dtype=np.int32)
        h.create_group("author").attrs["name"] = np.bytes_((author or default_author()).encode())  # (fixed-length, as H5MD's strings)
        units = h.create_group("modules").create_group("units")  # the H5MD units module: SI unit strings
        units.attrs["version"] = np.array([1, 0], dtype=np.int32)
        units.attrs["system"] = np.bytes_(b"SI")
        creator = h.create_group("creator")
        creator.attrs["name"] = "demwarp"
        creator.attrs["version"] = __version__
        creator.attrs["warp_version"] = warp.config.version
        creator.attrs["device"] = device_name  # the Warp device the run started on (e.g. NVIDIA H100 80GB HBM3)
        parameters = self.file.create_group("parameters")
        parameters.attrs["scene_yaml"] = scene_yaml
        parameters.attrs["run_id"] = run_id  # (a checkpoint of this run carries the same id)
        self.file.create_group("particles")
        self.file.create_group("observables")
        self.file.create_group("stages")
        self.file.flush()

    def particles(self, group: str, radius, species, ids, species_names, frame_dtype=np.float64):
        """Create ``/particles/<group>``: box, radius, species, id and the position/velocity/
        angular_velocity time series (in ``frame_dtype``: a float32 or mixed run writes float32 frames, half the
        bytes), for ``len(radius)`` grains in stable-id order."""
        n = len(radius)
        g = self.file["particles"].create_group(group)
        box = g.create_group("box")
        box.attrs["dimension"] = 3
        box.attrs["boundary"] = np.array([b"none", b"none", b"none"])
        chunk = (min(max(n, 1), CHUNK_GRAINS),)
        r = g.create_dataset("radius", data=np.asarray(radius, dtype=np.float64), chunks=chunk if n else None)
        r.attrs["unit"] = unit_attribute("m")
        s = g.create_dataset("species", data=np.asarray(species, dtype=np.int32), chunks=chunk if n else None,
                             compression="gzip" if n else None)
        s.attrs["names"] = np.array([x.encode() for x in species_names])
        g.create_dataset("id", data=np.asarray(ids, dtype=np.int32), chunks=chunk if n else None,
                         compression="gzip" if n else None)
        for name in schema.FRAME_FIELDS:
            _series(g, name, (n, 3), frame_dtype, UNITS[name])
        _series(g, schema.TEMPERATURE, (n,), np.float32, UNITS[schema.TEMPERATURE])
        self.file.flush()

    @classmethod
    def reopen(cls, path, step: int):
        """Open an existing result file to continue a run from ``step``: every time series is cut back to
        its samples at steps ≤ ``step`` (those written after the checkpoint are dropped)."""
        self = cls.__new__(cls)
        self.file = h5py.File(path, "a")

        def cut(name, obj):
            if isinstance(obj, h5py.Group) and "step" in obj and "value" in obj:
                keep = int(np.sum(obj["step"][...] <= step))
                for key in ("value", "step", "time"):
                    obj[key].resize(keep, axis=0)

        self.file.visititems(cut)
        self.file.flush()
        return self

    def rename_particles(self, old: str, new: str):
        """Move ``/particles/<old>`` to ``/particles/<new>`` (one particle group per bed)."""
        self.file["particles"].move(old, new)
        self.file.flush()

    def frame(self, group: str, step: int, time: float, position, velocity, angular_velocity, temperature):
        """Append one grain snapshot (arrays (N, 3), and the granular temperature (N,) [m²/s²], in stable-id
        order)."""
        g = self.file["particles"][group]
        for name, a in zip(schema.FRAME_FIELDS, (position, velocity, angular_velocity), strict=True):
            _append(g[name], step, time, a)
        if schema.TEMPERATURE in g:  # (absent in a file written before it, continued by --resume)
            _append(g[schema.TEMPERATURE], step, time, np.asarray(temperature, dtype=np.float32))
        self.file.flush()

    def observable(self, name: str, step: int, time: float, value):
        """Append one sample of the scalar (or vector) observable ``/observables/<name>``."""
        obs = self.file["observables"]
        if name not in obs:
            shape = np.shape(value)
            _series(obs, name, shape, np.float64 if np.asarray(value).dtype.kind == "f" else np.int64,
                    UNITS.get(name))
        _append(obs[name], step, time, value)

    def results(self, results: dict):
        """Write ``/results`` attributes (SI; docs/design.md §7) and their units (``/results/units``, the same names;
        :data:`demwarp.io.schema.RESULT_UNITS`)."""
        g = self.file.require_group(schema.RESULTS)
        units = self.file.require_group(schema.RESULT_UNITS_GROUP)
        for k, v in results.items():
            g.attrs[k] = v
            units.attrs[k] = schema.RESULT_UNITS.get(k, "")
        self.file.flush()

    def projectile_series(self) -> dict:
        """The projectile's samples so far: time (S,) and position, velocity, angular_velocity, force,
        torque (S, 3)."""
        p = self.file[schema.projectile()]
        out = {"time": p["position/time"][...]}
        for name in schema.PROJECTILE_FIELDS:
            out[name] = p[f"{name}/value"][...]
        return out

    def projectile_samples(self, steps, times, samples):
        """Append the projectile's samples: ``samples`` (S, 5, 3), the fields of :data:`schema.PROJECTILE_FIELDS`."""
        for q, name in enumerate(schema.PROJECTILE_FIELDS):
            self.observable_series(f"{schema.PROJECTILE}/{name}", steps, times, samples[:, q])

    def observable_series(self, name: str, steps, times, values):
        """Append many samples of ``/observables/<name>`` at once (values (S, …))."""
        obs = self.file["observables"]
        values = np.asarray(values)
        if name not in obs:
            _series(obs, name, values.shape[1:], np.float64, UNITS.get(name))
        _append_many(obs[name], steps, times, values)

    def stage(self, name: str, **attrs):
        """Record a finished stage: ``/stages/<name>`` with attributes (t_start, t_end, steps, wall_seconds…)."""
        g = self.file["stages"].require_group(name)
        for k, v in attrs.items():
            g.attrs[k] = v
        self.file.flush()

    def flush(self):
        self.file.flush()

    def close(self):
        if self.file.id.valid:
            self.file.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
        return False
