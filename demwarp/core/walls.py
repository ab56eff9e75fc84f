"""The walls on the device, and their motion: a wall moved at a velocity or removed during a stage (docs/physics.md §5).

The model's walls (:class:`demwarp.core.model.Wall`) are the scene's, fixed; :class:`DeviceWalls` holds them as the
kernels' ``Walls`` struct and moves them: a wall with a velocity advances every step (``move_walls``, before the
forces, as LIGGGHTS' ``fix move/mesh``), its point computed in float64 from where its motion started, and enters
the contacts' relative velocity; a removed wall (``WALL_OFF``) touches nothing. A wall that moved more than skin/2
since the last neighbour build asks for a rebuild, as a grain does. The state of the walls (points, kinds,
velocities, clocks) is part of a checkpoint, so a resume continues a lift exactly.
"""

from __future__ import annotations

import numpy as np
import warp as wp

from demwarp.kernels.walls import WALL_OFF, make_wall_motion

#: the walls' arrays a checkpoint holds (``/walls/<name>``)
WALL_STATE = ("kind", "point", "velocity", "origin", "clock")


class DeviceWalls:
    """The model's ``walls`` on ``device`` as the kernels' struct (:attr:`struct`), and their motion.

    Args:
        walls: a sequence of :class:`demwarp.core.model.Wall`.
        types: :func:`demwarp.kernels.types.make_types`'s namespace for ``scalar``.
        scalar, vec3: the run's scalar and vector types.
    """

    def __init__(self, walls, types, scalar, vec3, device):
        self.names = [w.name for w in walls]
        self.count = len(walls)
        self.scalar, self.vec3, self.device = scalar, vec3, device
        np_s = self.np_scalar = np.float64 if scalar == wp.float64 else np.float32

        def arr(values, dtype, np_dtype, shape=(-1,)):
            return wp.array(np.array(values, dtype=np_dtype).reshape(shape), dtype=dtype, device=device)

        w = self.struct = types.Walls()
        w.kind = arr([int(x.kind) for x in walls], wp.int32, np.int32)
        w.point = arr([x.point for x in walls], vec3, np_s, (-1, 3))
        w.axis = arr([x.axis for x in walls], vec3, np_s, (-1, 3))
        w.radius = arr([x.radius for x in walls], scalar, np_s)
        w.material = arr([x.material for x in walls], wp.int32, np.int32)
        w.velocity = wp.zeros(self.count, dtype=vec3, device=device)
        w.span_lo = arr([x.span[0] for x in walls], scalar, np_s)
        w.span_hi = arr([x.span[1] for x in walls], scalar, np_s)
        w.count = self.count
        self.origin = arr([x.point for x in walls], wp.vec3d, np.float64, (-1, 3))  # where each motion started [m]
        self.clock = wp.zeros(self.count, dtype=wp.float64, device=device)  # each motion's time [s]
        self.point_at_build = wp.clone(w.point)
        self._velocity = np.zeros((self.count, 3))  # (the host's copy: whether any wall moves)
        self._move = make_wall_motion(scalar) if self.count else None

    def index(self, name: str) -> int:
        """The index of the wall ``name`` (ValueError naming the walls there are)."""
        if name not in self.names:
            raise ValueError(f"no wall '{name}' (the container's walls: {', '.join(self.names) or 'none'})")
        return self.names.index(name)

    @property
    def moving(self) -> bool:
        """Whether some wall has a velocity (then every step launches ``move_walls``)."""
        return bool(np.any(self._velocity != 0.0))

    def set_velocity(self, name: str, velocity):
        """Move wall ``name`` at ``velocity`` (3,) [m/s] from where it is now (zero: it stops there)."""
        k = self.index(name)
        points = self.struct.point.numpy().astype(np.float64)
        origin = self.origin.numpy()
        origin[k] = points[k]
        clock = self.clock.numpy()
        clock[k] = 0.0
        self._velocity[k] = np.asarray(velocity, dtype=np.float64)
        self.origin.assign(origin)
        self.clock.assign(clock)
        self.struct.velocity.assign(self._velocity.astype(self.np_scalar))

    def remove(self, name: str):
        """Take wall ``name`` out of the scene (kind ``WALL_OFF``; it stops); its springs go at the next contact test."""
        k = self.index(name)
        self.set_velocity(name, (0.0, 0.0, 0.0))
        kind = self.struct.kind.numpy()
        kind[k] = int(WALL_OFF)
        self.struct.kind.assign(kind)

    def launch(self, dt: float, displacement_limit_sq, flag):
        """One step of the moving walls (nothing when none moves); flag[0] = 1 where one moved past skin/2."""
        if not self.moving:
            return
        wp.launch(self._move, dim=self.count,
                  inputs=[self.struct, self.origin, float(dt), self.point_at_build, displacement_limit_sq],
                  outputs=[self.clock, flag], device=self.device)

    def at_build(self):
        """A neighbour build lists the walls where they are now (no host read: a graph can hold it)."""
        if self.count:
            wp.copy(self.point_at_build, self.struct.point)

    def arrays(self) -> list:
        """The device arrays a step may touch (for a captured block's key, and the memory census)."""
        w = self.struct
        return [w.kind, w.point, w.axis, w.radius, w.material, w.velocity, w.span_lo, w.span_hi, self.origin,
                self.clock, self.point_at_build]

    def to_host(self) -> dict:
        """The walls' state, for a checkpoint: :data:`WALL_STATE` as numpy arrays."""
        w = self.struct
        return {"kind": w.kind.numpy().copy(), "point": w.point.numpy().copy(), "velocity": self._velocity.copy(),
                "origin": self.origin.numpy().copy(), "clock": self.clock.numpy().copy()}

    def from_host(self, data: dict):
        """Restore a checkpoint's :meth:`to_host` (the same walls, by count)."""
        w = self.struct
        w.kind.assign(np.asarray(data["kind"], dtype=np.int32))
        w.point.assign(np.asarray(data["point"], dtype=self.np_scalar))
        self._velocity = np.asarray(data["velocity"], dtype=np.float64).reshape(-1, 3)
        w.velocity.assign(self._velocity.astype(self.np_scalar))
        self.origin.assign(np.asarray(data["origin"], dtype=np.float64))
        self.clock.assign(np.asarray(data["clock"], dtype=np.float64))
        wp.copy(self.point_at_build, w.point)
