"""The grains of a scene: ``grains.inline``, ``grains.file`` (CSV, checkpoint or result) or a generated bed.

A :class:`~demwarp.grainset.GrainSet` is plain numpy, in stable-id order; :class:`demwarp.core.state.State` puts it on
the device.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..grainset import GrainSet
from ..io.grain_files import CSV_COLUMNS, material_index, read_grain_csv, read_grain_h5, write_grain_csv
from .bed import generate_bed

__all__ = ["CSV_COLUMNS", "GrainSet", "load_grains", "read_grain_csv", "read_grain_h5", "write_grain_csv"]


def load_grains(scene, material_names) -> GrainSet:
    """Build the scene's grains (``grains.inline``, ``grains.file`` or a generated bed). Raises ConfigError naming the row."""
    src = scene.grains
    if src.inline is not None:
        rows = src.inline
        n = len(rows)
        g = GrainSet(
            position=np.array([r["position"] for r in rows], dtype=np.float64).reshape(n, 3),
            radius=np.array([r["radius"] for r in rows], dtype=np.float64).reshape(n),
            material=np.array([material_index(r["material"], material_names, scene.line_of(f"grains.inline[{k}]"))
                               for k, r in enumerate(rows)], dtype=np.int32).reshape(n),
            velocity=np.array([r["velocity"] for r in rows], dtype=np.float64).reshape(n, 3),
            angular_velocity=np.array([r["angular_velocity"] for r in rows], dtype=np.float64).reshape(n, 3),
        )
        return g
    if src.count is not None:
        return generate_bed(src.count, src.diameters, src.weights, material_names.index(src.material),
                            scene.container, scene.seed)
    if src.file is None:
        raise ConfigError([(scene.line_of("grains"), "no grains: give grains.file, grains.inline or grains.count")])
    path = Path(src.file)
    if not path.is_absolute():
        path = Path(scene.base_dir) / path
    where = scene.line_of("grains.file")
    if not path.is_file():
        raise ConfigError([(where, f"grain file not found: {path}")])
    if path.suffix.lower() in (".h5", ".hdf5"):
        return read_grain_h5(path, material_names, where)
    if path.suffix.lower() != ".csv":
        raise ConfigError([(where, (f"unsupported grain file type '{path.suffix}' (expected .csv, or .h5: a "
                                   f"demwarp checkpoint or result file)"))])
    return read_grain_csv(path, material_names, src.material, where)


