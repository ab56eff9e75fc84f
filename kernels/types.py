"""Structs that bundle what the force kernels read together: the pair tables, the walls, the projectiles, the grains,
the neighbour rows, the springs, the loads and the checks.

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
    ``tangential_damping`` (the sticking dashpot on), ``cap_total`` (``friction_cap: total``) and ``resist_torsion``
    (``torsion: resisted``: EPSD2 keeps the normal part of ω_rel)."""

    update_history: int
    limit_force: int
    tangential_damping: int
    cap_total: int
    resist_torsion: int


class Namespace:
    """The kernels (and funcs) a factory returns, by name."""

    def __init__(self, **items):
        self.__dict__.update(items)


def make_types(scalar):
    """Return a namespace with the ``PairTables``, ``Walls``, ``Bodies``, ``Grains``, ``Sphere``, ``Rows``, ``Springs``,
    ``Loads``, ``Checks`` and ``GridBox`` structs for one scalar type."""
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
        """Analytic walls (docs/physics.md §5): kind (WALL_*), point [m], unit axis, radius [m], material, velocity
        [m/s] (a moving wall's, in the contacts' relative velocity), and a cylinder's ends along its axis from
        ``point``, span_lo ≤ s ≤ span_hi [m] (±inf: unbounded)."""

        kind: wp.array(dtype=wp.int32)
        point: wp.array(dtype=vec3)
        axis: wp.array(dtype=vec3)
        radius: wp.array(dtype=scalar)
        material: wp.array(dtype=wp.int32)
        velocity: wp.array(dtype=vec3)
        span_lo: wp.array(dtype=scalar)
        span_hi: wp.array(dtype=scalar)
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
    class Grains:
        """The grains the force kernel reads: position [m] (and its residual x_lo in the mixed precision with residual
        contacts, else empty), velocity [m/s], angular velocity [rad/s], radius [m], mass [kg], material."""

        x: wp.array(dtype=vec3)
        x_lo: wp.array(dtype=vec3)
        v: wp.array(dtype=vec3)
        w: wp.array(dtype=vec3)
        radius: wp.array(dtype=scalar)
        mass: wp.array(dtype=scalar)
        material: wp.array(dtype=wp.int32)

    @wp.struct
    class Sphere:
        """One sphere as a contact sees it (a grain or a projectile, by value): centre x [m] and its residual lo
        (zero unless compensated), velocity v [m/s], angular velocity w [rad/s], radius r [m], mass m [kg], material."""

        x: vec3
        lo: vec3
        v: vec3
        w: vec3
        r: scalar
        m: scalar
        material: int

    @wp.struct
    class Rows:
        """The neighbour rows (see demwarp.kernels.rows): slot k of row i is ``start[i] + k * slot_stride``, ``count[i]``
        slots long; ``index`` holds the partner (a grain ≥ 0, wall −1 − k, projectile −1 − W − p)."""

        index: wp.array(dtype=wp.int32)
        count: wp.array(dtype=wp.int32)
        start: wp.array(dtype=wp.int32)
        slot_stride: int

    @wp.struct
    class Springs:
        """A contact's history by slot: the tangential spring ξ [m] (``t``) and the EPSD2 rolling torque M_hist [N m]
        (``r``), each from the row owner's side (docs/physics.md §3.3, §4.1, §7.2)."""

        t: wp.array(dtype=vec3)
        r: wp.array(dtype=vec3)

    @wp.struct
    class Loads:
        """Force [N] and torque [N m] per body (grains or projectiles)."""

        f: wp.array(dtype=vec3)
        t: wp.array(dtype=vec3)

    @wp.struct
    class Checks:
        """What the force kernel checks and, on a step that measures, reports: error[ERROR_OVERLAP] is set when
        some δ/min(R_i, R_j) exceeds ``overlap_limit`` (every step); with ``measure``, ``max_overlap_ratio[0]`` gets the
        largest δ/min(R_i, R_j) and ``contact_count[0]`` the touching pairs and wall contacts."""

        measure: int
        overlap_limit: scalar
        max_overlap_ratio: wp.array(dtype=scalar)
        contact_count: wp.array(dtype=wp.int32)
        error: wp.array(dtype=wp.int32)

    @wp.struct
    class GridBox:
        """The linked-cell grid: its ``origin`` [m], 1/cell width [1/m] and cells per axis (the grid wraps)."""

        origin: vec3
        inv_cell: scalar
        dim_x: int
        dim_y: int
        dim_z: int

    t = Namespace(PairTables=PairTables, Walls=Walls, Bodies=Bodies, Grains=Grains, Sphere=Sphere, Rows=Rows,
                  Springs=Springs, Loads=Loads, Checks=Checks, GridBox=GridBox)
    _types[scalar] = t
    return t
