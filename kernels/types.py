"""Structs that bundle what the force kernels read together: the pair tables, the walls, the projectiles.

Built per scalar type by :func:`make_types`; the solver fills them (arrays are referenced, not copied).
"""

import warp as wp

# slots of the error word (int32[4]) that the kernels raise and demwarp.solver reads once per step block
ERROR_NONFINITE = wp.constant(0)  # a non-finite position or velocity
ERROR_OVERLAP = wp.constant(1)  # an overlap above the solver's max_overlap_ratio
ERROR_CAPACITY = wp.constant(2)  # a neighbour row longer than the list's fixed capacity
ERROR_SPEED = wp.constant(3)  # a grain faster than the solver's max_speed: an explosion

_types = {}


def make_types(scalar):
    """Return a namespace with the ``PairTables``, ``Walls`` and ``Bodies`` structs for one scalar type."""
    if scalar in _types:
        return _types[scalar]
    vec3 = wp.types.vector(3, scalar)

    @wp.struct
    class PairTables:
        """Per material pair, flattened [count²]: E* [Pa], G* [Pa], β, μ, μ_r (physics.md §1.2)."""

        e: wp.array(dtype=scalar)
        g: wp.array(dtype=scalar)
        beta: wp.array(dtype=scalar)
        mu: wp.array(dtype=scalar)
        mu_r: wp.array(dtype=scalar)
        count: int

    @wp.struct
    class Walls:
        """Analytic walls (physics.md §5): kind (WALL_*), point [m], unit axis, radius [m], material."""

        kind: wp.array(dtype=wp.int32)
        point: wp.array(dtype=vec3)
        axis: wp.array(dtype=vec3)
        radius: wp.array(dtype=scalar)
        material: wp.array(dtype=wp.int32)
        count: int

    @wp.struct
    class Bodies:
        """Large projectiles: position [m] (and its residual x_lo in the mixed precision, else empty), velocity
        [m/s], angular velocity [rad/s], radius [m], mass [kg], material."""

        x: wp.array(dtype=vec3)
        x_lo: wp.array(dtype=vec3)
        v: wp.array(dtype=vec3)
        w: wp.array(dtype=vec3)
        radius: wp.array(dtype=scalar)
        mass: wp.array(dtype=scalar)
        material: wp.array(dtype=wp.int32)
        count: int

    class _Types:
        pass

    t = _Types()
    t.PairTables, t.Walls, t.Bodies = PairTables, Walls, Bodies
    _types[scalar] = t
    return t
