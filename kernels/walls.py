"""Analytic walls of LIGGGHTS' ``fix wall/gran … primitive`` (docs/physics.md §5): plane and cylinder.

Both are two-sided as in LIGGGHTS: the overlap is δ = R_i − d with d the distance from the grain
centre to the surface, whichever side the grain is on.
"""

import warp as wp

WALL_PLANE = wp.constant(0)
WALL_CYLINDER = wp.constant(1)

_geometry = {}


def make_wall_geometry(scalar, compensated: bool = False):
    """Return the ``wp.func`` giving the distance and normal of a grain centre to one wall (``compensated``: the
    centre is x + x_lo, the mixed precision's position and its residual; else ``lo`` is not read)."""
    key = (scalar, bool(compensated))
    if key in _geometry:
        return _geometry[key]
    vec3 = wp.types.vector(3, scalar)

    @wp.func
    def wall_distance(kind: int, point: vec3, axis: vec3, wall_radius: scalar, x: vec3, lo: vec3):
        """Distance d [m] from centre x (+ lo) to the wall surface and the unit normal from the surface to x.

        kind WALL_PLANE: the plane through ``point`` with unit normal ``axis`` (zplane, docs/physics.md §5).
        kind WALL_CYLINDER: the cylinder of radius ``wall_radius`` about the line through ``point``
        along the unit vector ``axis`` (zcylinder; its curvature is not in R*, docs/physics.md §1.3).
        The residual ``lo`` (|lo| below half an ulp of x) enters to first order: along the normal.
        """
        if kind == WALL_PLANE:
            s = wp.dot(x - point, axis)
            if wp.static(compensated):
                s = s + wp.dot(lo, axis)
            if s >= scalar(0.0):
                return s, axis
            return -s, -axis
        r_vec = x - point
        r_vec = r_vec - wp.dot(r_vec, axis) * axis
        r = wp.length(r_vec)
        u = vec3(scalar(1.0), scalar(0.0), scalar(0.0))
        if r > scalar(0.0):
            u = r_vec / r
        if wp.static(compensated):
            r = r + wp.dot(lo, u)  # (lo along the axis moves nothing: u is normal to it)
        if r <= wall_radius:
            return wall_radius - r, -u
        return r - wall_radius, u

    _geometry[key] = wall_distance
    return wall_distance
