"""Analytic walls of LIGGGHTS' ``fix wall/gran … primitive`` (docs/physics.md §5): plane and cylinder, and their motion.

Both are two-sided as in LIGGGHTS: the overlap is δ = R_i − d with d the distance from the grain
centre to the surface, whichever side the grain is on. A cylinder may be finite (``span_lo`` ≤ s ≤ ``span_hi``
along its axis from ``point``): beyond its ends the nearest point of the surface is on the rim circle, as for a
mesh cylinder in LIGGGHTS. A wall moves at its ``velocity`` (``move_walls``) and is removed as kind ``WALL_OFF``.
"""

import warp as wp

from .types import make_types

WALL_PLANE = wp.constant(0)
WALL_CYLINDER = wp.constant(1)
WALL_OFF = wp.constant(2)  # a removed wall: touches nothing, is listed in no row

_geometry = {}
_motion = {}


def make_wall_geometry(scalar, compensated: bool = False):
    """Return the ``wp.func`` giving the distance and normal of a grain centre to one wall (``compensated``: the
    centre is x + x_lo, the mixed precision's position and its residual; else ``lo`` is not read)."""
    key = (scalar, bool(compensated))
    if key in _geometry:
        return _geometry[key]
    vec3 = wp.types.vector(3, scalar)
    types = make_types(scalar)
    far = scalar(1.0e30)

    @wp.func
    def wall_distance(walls: types.Walls, k: int, x: vec3, lo: vec3):
        """Distance d [m] from centre x (+ lo) to the surface of wall k and the unit normal from the surface to x.

        WALL_PLANE: the plane through ``point`` with unit normal ``axis`` (zplane, docs/physics.md §5).
        WALL_CYLINDER: the cylinder of radius ``radius`` about the line through ``point`` along the unit vector
        ``axis`` (zcylinder; its curvature is not in R*, docs/physics.md §1.3), between ``span_lo`` and ``span_hi``
        along the axis (beyond them the nearest point is on the rim). WALL_OFF: far from everything.
        The residual ``lo`` (|lo| below half an ulp of x) enters to first order: along the normal.
        """
        kind = walls.kind[k]
        point = walls.point[k]
        axis = walls.axis[k]
        if kind == WALL_PLANE:
            s = wp.dot(x - point, axis)
            if wp.static(compensated):
                s = s + wp.dot(lo, axis)
            if s >= scalar(0.0):
                return s, axis
            return -s, -axis
        if kind == WALL_OFF:
            return far, axis
        wall_radius = walls.radius[k]
        r_vec = x - point
        along = wp.dot(r_vec, axis)
        r_vec = r_vec - along * axis
        r = wp.length(r_vec)
        u = vec3(scalar(1.0), scalar(0.0), scalar(0.0))
        if r > scalar(0.0):
            u = r_vec / r
        if wp.static(compensated):
            r = r + wp.dot(lo, u)  # (lo along the axis moves nothing: u is normal to it)
        if along < walls.span_lo[k] or along > walls.span_hi[k]:  # beyond an end: the rim circle's nearest point
            if wp.static(compensated):
                along = along + wp.dot(lo, axis)
            end = wp.clamp(along, walls.span_lo[k], walls.span_hi[k])
            gap = (r - wall_radius) * u + (along - end) * axis
            d = wp.length(gap)
            if d > scalar(0.0):
                return d, gap / d
            return d, u
        if r <= wall_radius:
            return wall_radius - r, -u
        return r - wall_radius, u

    _geometry[key] = wall_distance
    return wall_distance


def make_wall_motion(scalar):
    """Return the kernel ``move_walls`` for one scalar type (see its docstring)."""
    if scalar in _motion:
        return _motion[scalar]
    vec3 = wp.types.vector(3, scalar)
    types = make_types(scalar)

    @wp.kernel(module="unique", enable_backward=False)
    def move_walls(
        walls: types.Walls,
        origin: wp.array(dtype=wp.vec3d),
        dt: wp.float64,
        point_at_build: wp.array(dtype=vec3),
        displacement_limit_sq: scalar,
        # outputs
        clock: wp.array(dtype=wp.float64),
        flag: wp.array(dtype=wp.int32),
    ):
        """Wall k one step on: its clock [s] by Δt and its ``point`` to origin + velocity·clock [m] (in float64, so
        a slow wall's travel is not rounded step by step), as LIGGGHTS' ``fix move/mesh`` moves a mesh before the
        forces; flag[0] = 1 (rebuild) once it moved more than skin/2 since the last neighbour build."""
        k = wp.tid()
        v = walls.velocity[k]
        if v[0] == scalar(0.0) and v[1] == scalar(0.0) and v[2] == scalar(0.0):
            return
        t = clock[k] + dt
        clock[k] = t
        o = origin[k]
        p = vec3(scalar(o[0] + wp.float64(v[0]) * t), scalar(o[1] + wp.float64(v[1]) * t),
                 scalar(o[2] + wp.float64(v[2]) * t))
        walls.point[k] = p
        d = p - point_at_build[k]
        if wp.dot(d, d) > displacement_limit_sq:
            flag[0] = 1

    _motion[scalar] = move_walls
    return move_walls
