"""Large projectiles on the device (docs/design.md §3): spheres 10-25 grain diameters wide, outside the grains' grid.

:class:`Projectiles` holds their state; their contacts with the grains are slots of the grains' neighbour rows
(:mod:`demwarp.kernels.cells`), which hold those springs. The solver advances them with the grains
(:meth:`demwarp.core.solver.Solver.add_projectiles`).
"""

from __future__ import annotations

import math

import numpy as np
import warp as wp


class Projectiles:
    """P projectiles and their contact history.

    Attributes:
        x, v, w: position [m], velocity [m/s], angular velocity [rad/s], (P,) vec3.
        x_lo: the rounding residual of ``x`` [m] with ``compensated`` positions (the mixed precision), else None.
        f, t: total force [N] and torque [N m] of the last evaluation (grains, walls, gravity), (P,) vec3.
        contact_f, contact_t: the grains' part of f and t (gravity and walls excluded), (P,) vec3.
        radius [m], mass [kg], inv_mass, inv_inertia (I = 0.4 m R²): (P,); material: (P,) int32.
        x_at_build: (P,) vec3, positions at the last neighbour build [m] (a projectile that moved farther than skin/2
            since calls for a rebuild, as a grain does).
        wall_spring_t, wall_spring_r: (P*W,) vec3, springs of each (projectile, wall) contact.
    """

    def __init__(self, positions, velocities, angular_velocities, radii, materials, densities, wall_count, scalar,
                 device, compensated=False):
        from .state import split_positions

        self.device = device
        self.scalar = scalar
        self.vec3 = wp.types.vector(3, scalar)
        np_s = np.float64 if scalar == wp.float64 else np.float32
        p = len(radii)
        self.count = p
        r = np.asarray(radii, dtype=np.float64)
        mass = np.asarray(densities, dtype=np.float64) * 4.0 / 3.0 * math.pi * r**3

        def vec(a):
            return wp.array(np.asarray(a, dtype=np_s).reshape(p, 3), dtype=self.vec3, device=device)

        def sca(a):
            return wp.array(np.asarray(a, dtype=np_s).reshape(p), dtype=scalar, device=device)

        x, x_lo = split_positions(np.asarray(positions, dtype=np.float64).reshape(p, 3), np_s)
        self.x, self.v, self.w = vec(x), vec(velocities), vec(angular_velocities)
        self.x_lo = vec(x_lo) if compensated else None
        self.f, self.t = vec(np.zeros((p, 3))), vec(np.zeros((p, 3)))
        self.contact_f, self.contact_t = vec(np.zeros((p, 3))), vec(np.zeros((p, 3)))
        self.radius, self.mass = sca(r), sca(mass)
        self.inv_mass, self.inv_inertia = sca(1.0 / mass), sca(1.0 / (0.4 * mass * r * r))
        self.material = wp.array(np.asarray(materials, dtype=np.int32), dtype=wp.int32, device=device)
        self.x_at_build = vec(x)
        self.wall_spring_t = wp.zeros(p * wall_count, dtype=self.vec3, device=device)
        self.wall_spring_r = wp.zeros(p * wall_count, dtype=self.vec3, device=device)

    @classmethod
    def empty(cls, scalar, device):
        """No projectile (zero-length arrays for the kernels' arguments)."""
        return cls(np.zeros((0, 3)), np.zeros((0, 3)), np.zeros((0, 3)), [], [], [], 0, scalar, device)

    def arrays(self) -> dict:
        """Every device array a step changes, by name (for checkpoints and restore points)."""
        names = ("x", "v", "w", "f", "t", "contact_f", "contact_t", "x_at_build", "wall_spring_t",
                 "wall_spring_r") + (("x_lo",) if self.x_lo is not None else ())
        return {k: getattr(self, k) for k in names}

    def positions(self) -> np.ndarray:
        """The projectiles' positions [m] on the host, (P, 3) float64 (x + x_lo with compensated positions)."""
        x = self.x.numpy().astype(np.float64)
        return x + self.x_lo.numpy() if self.x_lo is not None else x

    def struct(self, types):
        """The kernels' ``Bodies`` struct of ``types`` over these arrays (x_lo: x where there is no residual; it is
        read only with the residuals in the contacts)."""
        b = types.Bodies()
        b.x, b.v, b.w, b.radius, b.mass, b.material, b.count = (self.x, self.v, self.w, self.radius, self.mass,
                                                                self.material, self.count)
        b.x_lo = self.x_lo if self.x_lo is not None else self.x
        return b
