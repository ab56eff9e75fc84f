"""A grain population on the host: positions, radii, materials, velocities and spins as plain numpy.

:class:`demwarp.core.state.State` puts it on the device; :mod:`demwarp.core.grains` builds one from a scene.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np


@dataclass
class GrainSet:
    """Grains on the host, in stable-id order.

    Attributes:
        position: [m], (N, 3) float64.
        radius: [m], (N,) float64.
        material: index into the model's materials, (N,) int32.
        velocity: [m/s], (N, 3) float64.
        angular_velocity: [rad/s], (N, 3) float64.
        ids: each grain's id in the output, (N,) int64: ``0 … N−1`` for a new bed; a trim removes ids and
            renumbers none, and a bed read from a demwarp file keeps the ids it had there (the H5MD ``id``). The
            solver's stable ids are the rows' ranks; these label the rows in every output.
        marked: the grains a file marks to be glued (its ``glued`` column), (N,) bool, or None (no such column).
    """

    position: np.ndarray
    radius: np.ndarray
    material: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray
    ids: np.ndarray | None = None
    marked: np.ndarray | None = None

    def __post_init__(self):
        n = int(np.shape(self.radius)[0])
        self.ids = np.arange(n, dtype=np.int64) if self.ids is None else np.asarray(self.ids, dtype=np.int64)
        if self.ids.shape != (n,):
            raise ValueError(f"ids: {self.ids.shape[0]} ids for {n} grains")

    @property
    def count(self) -> int:
        return int(self.radius.shape[0])
