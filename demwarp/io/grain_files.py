"""Grain files: CSV (columns x,y,z,radius[,material][,vx,vy,vz][,wx,wy,wz]) and the grains of a demwarp
``checkpoint.h5`` or ``result.h5`` (one settled bed seeds many impacts)."""

from __future__ import annotations

import csv

import numpy as np

from ..errors import ConfigError
from ..grainset import GrainSet
from . import schema

CSV_COLUMNS = ("x", "y", "z", "radius", "material", "vx", "vy", "vz", "wx", "wy", "wz", "glued")  # ("glued" last)


def material_index(name, material_names, where) -> int:
    """The index of material ``name`` among the model's ``material_names``; ConfigError at ``where`` if absent."""
    if name not in material_names:
        raise ConfigError([(where, f"unknown material '{name}' (defined: {', '.join(material_names)})")])
    return material_names.index(name)


def read_grain_h5(path, material_names, where) -> GrainSet:
    """The grains of a demwarp ``checkpoint.h5`` (its state) or ``result.h5`` (the last frame of
    ``/particles/grains``), so that one settled bed seeds many impacts. Materials are matched by name;
    the contact history is not carried (the first force evaluation starts every spring at zero). A file that is
    neither, or whose arrays are missing, of unequal lengths, not finite, with a radius ≤ 0 or a species without a
    name, is bad input (ConfigError at ``where``)."""
    import h5py

    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise ConfigError([(where, f"cannot read {path}: {exc}")]) from None
    try:
        with f:
            if "grains" in f and "x" in f["grains"]:  # a checkpoint
                x, v, w, radius, species, names = _checkpoint_grains(f)
                ids = f["grains/ids"][...] if "ids" in f["grains"] else None
            elif schema.particles(schema.GRAINS, "position/value") in f:  # a result file
                x, v, w, radius, species, names = _result_grains(f, path, where)
                ids = f[schema.particles(schema.GRAINS, "id")][...]
            else:
                raise ConfigError([(where, f"{path} is neither a demwarp checkpoint nor a result file")])
    except (KeyError, ValueError, TypeError, OSError) as exc:
        raise ConfigError([(where, f"{path}: a demwarp file with a part missing or unreadable ({str(exc)[:120]})")]) \
            from None
    _check_arrays(path, where, x, v, w, radius, species, names)
    _check_ids(path, where, ids, radius.shape[0])
    material = np.array([material_index(names[k], material_names, where) for k in species], dtype=np.int32)
    return GrainSet(position=x, radius=radius, material=material, velocity=v, angular_velocity=w, ids=ids)


def _checkpoint_grains(f):
    from ..config import load_yaml

    g = f["grains"]
    names = list(load_yaml(str(f.attrs["scene_yaml"]))["materials"])
    x, v, w = (g[k][...].astype(np.float64) for k in ("x", "v", "w"))
    if "x_lo" in g:  # the mixed precision: the whole position
        x = x + g["x_lo"][...].astype(np.float64)
    radius = g["radius_host"][...] if "radius_host" in g else g["radius"][...]
    return x, v, w, np.asarray(radius, dtype=np.float64), g["material"][...], names


def _result_grains(f, path, where):
    g = f[schema.particles(schema.GRAINS)]
    if g["position/value"].shape[0] == 0:
        raise ConfigError([(where, f"{path} holds no grain frame")])
    frames = [g[f"{name}/value"] for name in schema.FRAME_FIELDS]
    x, v, w = (a[a.shape[0] - 1].astype(np.float64) for a in frames)
    names = [n.decode() if isinstance(n, bytes) else str(n) for n in g["species"].attrs["names"]]
    return x, v, w, np.asarray(g["radius"][...], dtype=np.float64), g["species"][...], names


def _check_arrays(path, where, x, v, w, radius, species, names):
    """The arrays of an h5 grain file: one length, (N, 3) vectors, finite, radii > 0, species with a name."""
    n = radius.shape[0] if radius.ndim == 1 else -1
    for label, a, shape in (("position", x, (n, 3)), ("velocity", v, (n, 3)), ("angular velocity", w, (n, 3)),
                            ("species", species, (n,))):
        if n < 0 or a.shape != shape:
            raise ConfigError([(where, (f"{path}: the {label} array has shape {a.shape}, not {shape} (one per "
                                       f"grain's radius)"))])
    for label, a in (("position", x), ("velocity", v), ("angular velocity", w), ("radius", radius)):
        bad = ~np.isfinite(a)
        if bad.any():
            k = int(np.nonzero(bad.reshape(n, -1).any(axis=1))[0][0])
            raise ConfigError([(where, f"{path}: grain {k} has a {label} that is not finite")])
    if n and radius.min() <= 0:
        raise ConfigError([(where, f"{path}: grain {int(np.argmin(radius))} has a radius ≤ 0 ({radius.min():g} m)")])
    if n and (species.min() < 0 or species.max() >= len(names)):
        raise ConfigError([(where, (f"{path}: a grain's species ({int(species.max())}) has no material name "
                                   f"(names: {', '.join(names)})"))])


def _check_ids(path, where, ids, n):
    """The grains' ids of an h5 grain file (None: none stored, an older checkpoint): one per grain, ≥ 0, unique."""
    if ids is None:
        return
    if ids.shape != (n,) or ids.dtype.kind not in "iu":
        raise ConfigError([(where, (f"{path}: the id array has shape {ids.shape} and type {ids.dtype}, not ({n},) "
                                   f"integers"))])
    if n and (ids.min() < 0 or np.unique(ids).size != n):
        raise ConfigError([(where, f"{path}: the grains' ids are not unique non-negative integers")])


def read_grain_csv(path, material_names, default_material, where) -> GrainSet:
    """Read a CSV with a header row naming columns x,y,z,radius[,material][,vx,vy,vz][,wx,wy,wz][,glued] (glued:
    nonzero marks a grain that a ``glue: {marked: true}`` stage fixes)."""
    try:
        return _read_csv(path, material_names, default_material, where)
    except UnicodeDecodeError as exc:
        raise ConfigError([(where, f"{path}: not UTF-8 text (byte {exc.start}): a grain CSV is text")]) from None
    except csv.Error as exc:
        raise ConfigError([(where, f"{path}: not a readable CSV ({str(exc)[:120]})")]) from None


def _read_csv(path, material_names, default_material, where) -> GrainSet:
    with open(path, newline="", encoding="utf-8-sig") as fh:  # (a UTF-8 byte-order mark is accepted)
        reader = csv.reader(fh)
        try:
            header = [h.strip() for h in next(reader)]
        except StopIteration:
            raise ConfigError([(where, f"{path}: empty file")]) from None
        unknown = [h[:40] for h in header if h not in CSV_COLUMNS]
        if unknown:
            raise ConfigError([(where, (f"{path}:1: unknown column(s) {unknown[:5]}; allowed: "
                                       f"{', '.join(CSV_COLUMNS)}"))])
        twice = sorted({h for h in header if header.count(h) > 1})
        if twice:
            raise ConfigError([(where, f"{path}:1: column(s) {', '.join(twice)} given more than once")])
        for need in ("x", "y", "z", "radius"):
            if need not in header:
                raise ConfigError([(where, f"{path}:1: column '{need}' is missing")])
        for group in (("vx", "vy", "vz"), ("wx", "wy", "wz")):
            present = [c in header for c in group]
            if any(present) and not all(present):
                raise ConfigError([(where, f"{path}:1: columns {', '.join(group)} go together")])
        col = {h: k for k, h in enumerate(header)}
        pos, rad, mat, vel, ang, glued = [], [], [], [], [], []
        for lineno, row in enumerate(reader, start=2):
            if not row or all(not c.strip() for c in row):
                continue
            if len(row) != len(header):
                raise ConfigError([(where, f"{path}:{lineno}: {len(row)} values for {len(header)} columns")])
            try:
                num = {h: float(row[col[h]]) for h in header if h != "material"}
            except ValueError as exc:
                raise ConfigError([(where, f"{path}:{lineno}: not a number ({exc})")]) from None
            if not all(np.isfinite(v) for v in num.values()):
                raise ConfigError([(where, f"{path}:{lineno}: values must be finite")])
            if num["radius"] <= 0:
                raise ConfigError([(where, f"{path}:{lineno}: radius must be > 0, got {num['radius']:g}")])
            mname = row[col["material"]].strip() if "material" in col else default_material
            if mname is None:
                raise ConfigError([(where, f"{path}:{lineno}: no material column and no grains.material")])
            mat.append(material_index(mname, material_names, f"{where} ({path}:{lineno})"))
            pos.append((num["x"], num["y"], num["z"]))
            rad.append(num["radius"])
            vel.append((num.get("vx", 0.0), num.get("vy", 0.0), num.get("vz", 0.0)))
            ang.append((num.get("wx", 0.0), num.get("wy", 0.0), num.get("wz", 0.0)))
            glued.append(num.get("glued", 0.0) != 0.0)
    n = len(rad)
    return GrainSet(
        position=np.array(pos, dtype=np.float64).reshape(n, 3),
        radius=np.array(rad, dtype=np.float64).reshape(n),
        material=np.array(mat, dtype=np.int32).reshape(n),
        velocity=np.array(vel, dtype=np.float64).reshape(n, 3),
        angular_velocity=np.array(ang, dtype=np.float64).reshape(n, 3),
        marked=np.array(glued, dtype=bool).reshape(n) if "glued" in col else None,
    )


def write_grain_csv(path, grains: GrainSet, material_names):
    """Write grains as a CSV that :func:`read_grain_csv` reads back (full float64 precision; the ``glued`` column
    where the grains carry marks)."""
    marked = grains.marked
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(CSV_COLUMNS if marked is not None else CSV_COLUMNS[:-1])
        for k in range(grains.count):
            w.writerow([*(repr(float(c)) for c in grains.position[k]), repr(float(grains.radius[k])),
                        material_names[grains.material[k]],
                        *(repr(float(c)) for c in grains.velocity[k]),
                        *(repr(float(c)) for c in grains.angular_velocity[k]),
                        *((int(marked[k]),) if marked is not None else ())])
