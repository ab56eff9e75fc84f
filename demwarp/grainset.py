"""A grain population on the host: positions, radii, materials, velocities and spins as plain numpy.

:class:`demwarp.state.State` puts it on the device; :mod:`demwarp.grains` builds one from a scene.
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
    """

    position: np.ndarray
    radius: np.ndarray
    material: np.ndarray
    velocity: np.ndarray
    angular_velocity: np.ndarray

    @property
    def count(self) -> int:
        return int(self.radius.shape[0])
