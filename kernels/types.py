"""Structs that bundle what the force kernels read together: the pair tables, the walls, the projectiles.

Built per scalar type by :func:`make_types`; the solver fills them (arrays are referenced, not copied).
"""

import warp as wp

# slots of the error word (int32[4]) that the kernels raise and demwarp.core.solver reads once per step block
ERROR_NONFINITE = wp.constant(0)  # a non-finite position or velocity
ERROR_OVERLAP = wp.constant(1)  # an overlap above the solver's max_overlap_ratio
ERROR_CAPACITY = wp.constant(2)  # a neighbour row longer than the list's fixed capacity
ERROR_SPEED = wp.constant(3)  # a grain faster than the solver's max_speed: an explosion

_types = {}


@wp.struct
class ContactSwitches:
    """The contact law's runtime switches (docs/physics.md §11), one branch each instead of a kernel variant:
    ``update_history`` (0 in the setup evaluation: springs read, not written), ``limit_force`` (clamp F_n ≥ 0),
    ``tangential_damping`` (the sticking dashpot on) and ``cap_total`` (``friction_cap: total``)."""

    update_history: int
    limit_force: int
    tangential_damping: int
    cap_total: int


class Namespace:
    """The kernels (and funcs) a factory returns, by name."""

    def __init__(self, **items):
        self.__dict__.update(items)


def make_types(scalar):
    """Return a namespace with the ``PairTables``, ``Walls``, ``Bodies`` and ``GridBox`` structs for one scalar
    type."""
    if scalar in _types:
        return _types[scalar]
    vec3 = wp.types.vector(3, scalar)

    @wp.struct
    class PairTables:
        """Per material pair, flattened [count²]: E* [Pa], G* [Pa], β, μ, μ_r (docs/physics.md §1.2)."""

        e: wp.array(dtype=scalar)
        g: wp.array(dtype=scalar)
        beta: wp.array(dtype=scalar)
        mu: wp.array(dtype=scalar)
        mu_r: wp.array(dtype=scalar)
        count: int

    @wp.struct
    class Walls:
        """Analytic walls (docs/physics.md §5): kind (WALL_*), point [m], unit axis, radius [m], material."""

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

    @wp.struct
    class GridBox:
        """The linked-cell grid: its ``origin`` [m], 1/cell width [1/m] and cells per axis (the grid wraps)."""

        origin: vec3
        inv_cell: scalar
        dim_x: int
        dim_y: int
        dim_z: int

    t = Namespace(PairTables=PairTables, Walls=Walls, Bodies=Bodies, GridBox=GridBox)
    _types[scalar] = t
    return t
