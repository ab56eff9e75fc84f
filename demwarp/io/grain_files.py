"""Grain files: CSV (columns x,y,z,radius[,material][,vx,vy,vz][,wx,wy,wz]) and the grains of a demwarp
``checkpoint.h5`` or ``result.h5`` (one settled bed seeds many impacts)."""

from __future__ import annotations

import csv

import numpy as np

from ..errors import ConfigError
from ..grainset import GrainSet
from . import schema

CSV_COLUMNS = ("x", "y", "z", "radius", "material", "vx", "vy", "vz", "wx", "wy", "wz")


def material_index(name, material_names, where) -> int:
    """The index of material ``name`` among the model's ``material_names``; ConfigError at ``where`` if absent."""
    if name not in material_names:
        raise ConfigError([(where, f"unknown material '{name}' (defined: {', '.join(material_names)})")])
    return material_names.index(name)


def read_grain_h5(path, material_names, where) -> GrainSet:
    """The grains of a demwarp ``checkpoint.h5`` (its state) or ``result.h5`` (the last frame of
    ``/particles/grains``), so that one settled bed seeds many impacts. Materials are matched by name;
    the contact history is not carried (the first force evaluation starts every spring at zero)."""
    import h5py

    try:
        f = h5py.File(path, "r")
    except OSError as exc:
        raise ConfigError([(where, f"cannot read {path}: {exc}")]) from None
    with f:
        if "grains" in f and "x" in f["grains"]:  # a checkpoint
            from ..config import load_yaml

            g = f["grains"]
            names = list(load_yaml(str(f.attrs["scene_yaml"]))["materials"])
            x, v, w = (g[k][...].astype(np.float64) for k in ("x", "v", "w"))
            radius = g["radius_host"][...] if "radius_host" in g else g["radius"][...].astype(np.float64)
            species = g["material"][...]
        elif schema.particles(schema.GRAINS, "position/value") in f:  # a result file
            g = f[schema.particles(schema.GRAINS)]
            if g["position/value"].shape[0] == 0:
                raise ConfigError([(where, f"{path} holds no grain frame")])
            x = g["position/value"][-1]
            v = g["velocity/value"][-1]
            w = g["angular_velocity/value"][-1]
            radius = g["radius"][...]
            species = g["species"][...]
            names = [n.decode() if isinstance(n, bytes) else str(n) for n in g["species"].attrs["names"]]
        else:
            raise ConfigError([(where, f"{path} is neither a demwarp checkpoint nor a result file")])
    material = np.array([material_index(names[k], material_names, where) for k in species], dtype=np.int32)
    return GrainSet(position=x, radius=np.asarray(radius, dtype=np.float64), material=material, velocity=v,
                    angular_velocity=w)


def read_grain_csv(path, material_names, default_material, where) -> GrainSet:
    """Read a CSV with a header row naming columns x,y,z,radius[,material][,vx,vy,vz][,wx,wy,wz]."""
    with open(path, newline="") as fh:
        reader = csv.reader(fh)
        try:
            header = [h.strip() for h in next(reader)]
        except StopIteration:
            raise ConfigError([(where, f"{path}: empty file")]) from None
        unknown = [h for h in header if h not in CSV_COLUMNS]
        if unknown:
            raise ConfigError([(where, f"{path}:1: unknown column(s) {unknown}; allowed: {', '.join(CSV_COLUMNS)}")])
        for need in ("x", "y", "z", "radius"):
            if need not in header:
                raise ConfigError([(where, f"{path}:1: column '{need}' is missing")])
        for group in (("vx", "vy", "vz"), ("wx", "wy", "wz")):
            present = [c in header for c in group]
            if any(present) and not all(present):
                raise ConfigError([(where, f"{path}:1: columns {', '.join(group)} go together")])
        col = {h: k for k, h in enumerate(header)}
        pos, rad, mat, vel, ang = [], [], [], [], []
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
    n = len(rad)
    return GrainSet(
        position=np.array(pos, dtype=np.float64).reshape(n, 3),
        radius=np.array(rad, dtype=np.float64).reshape(n),
        material=np.array(mat, dtype=np.int32).reshape(n),
        velocity=np.array(vel, dtype=np.float64).reshape(n, 3),
        angular_velocity=np.array(ang, dtype=np.float64).reshape(n, 3),
    )


def write_grain_csv(path, grains: GrainSet, material_names):
    """Write grains as a CSV that :func:`read_grain_csv` reads back (full float64 precision)."""
    with open(path, "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(CSV_COLUMNS)
        for k in range(grains.count):
            w.writerow([*(repr(float(c)) for c in grains.position[k]), repr(float(grains.radius[k])),
                        material_names[grains.material[k]],
                        *(repr(float(c)) for c in grains.velocity[k]),
                        *(repr(float(c)) for c in grains.angular_velocity[k])])
