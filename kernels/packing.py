"""Packed contact history: the used slots of every neighbour row, and every wall spring a sphere holds, side by
side (a compressed-row copy), for restore points and reorderings (docs/design.md §5).

A row of K slots holds ``count[i]`` partners, 4.8 on average against K = 15 in a settled bed, so a copy of the used
slots moves and keeps about a third of the rows' bytes. Row i's entries start at ``offset[i]`` (an exclusive scan
of the counts); its wall springs start at ``wall_offset[i]``, one entry per wall its ``wall_held`` mask keeps (the
other walls' springs are zero, docs/physics.md §5), each with the wall's slot.
"""

import warp as wp

from .forces import wall_kept
from .types import Namespace

_kernels = {}


@wp.func
def count_walls(held: int, wall_count: int) -> int:
    """The walls whose springs a sphere of mask ``held`` may hold."""
    m = int(0)
    for k in range(wall_count):
        m += wall_kept(held, k)
    return m


@wp.kernel(module="unique", enable_backward=False)
def count_kept_walls(
    held: wp.array(dtype=wp.int32),
    wall_count: int,
    # outputs
    kept: wp.array(dtype=wp.int32),
):
    """kept[i]: the walls whose springs sphere i may hold."""
    i = wp.tid()
    kept[i] = count_walls(held[i], wall_count)


@wp.kernel(module="unique", enable_backward=False)
def packed_lengths(
    count: wp.array(dtype=wp.int32),
    offset: wp.array(dtype=wp.int32),
    wall_kept_count: wp.array(dtype=wp.int32),
    wall_offset: wp.array(dtype=wp.int32),
    wall_count: int,
    last: int,
    # outputs
    lengths: wp.array(dtype=wp.int32),
):
    """lengths = (row entries, wall entries) of the packed copy (one thread; ``last`` is the last grain; the wall
    arrays are read only with walls)."""
    lengths[0] = offset[last] + count[last]
    lengths[1] = 0
    if wall_count > 0:
        lengths[1] = wall_offset[last] + wall_kept_count[last]


def make_packing_kernels(scalar):
    """Return the struct of a packed copy (``Packed``) and the kernels that pack a list's history
    (``pack_history``) and unpack it, in place or permuted (``unpack_history``), for one scalar type, as a
    namespace."""
    if scalar in _kernels:
        return _kernels[scalar]
    vec3 = wp.types.vector(3, scalar)

    @wp.struct
    class Packed:
        """A packed copy: row i's entries (partner index, ξ [m], M [N m]) from ``offset[i]``, its kept wall springs
        (wall slot, ξ, M) from ``wall_offset[i]``."""

        offset: wp.array(dtype=wp.int32)
        index: wp.array(dtype=wp.int32)
        spring_t: wp.array(dtype=vec3)
        spring_r: wp.array(dtype=vec3)
        wall_offset: wp.array(dtype=wp.int32)
        wall: wp.array(dtype=wp.int32)
        wall_t: wp.array(dtype=vec3)
        wall_r: wp.array(dtype=vec3)

    @wp.kernel(module="unique", enable_backward=False)
    def pack_history(
        count: wp.array(dtype=wp.int32),
        nbr_start: wp.array(dtype=wp.int32),
        slot_stride: int,
        nbr_index: wp.array(dtype=wp.int32),
        spring_t: wp.array(dtype=vec3),
        spring_r: wp.array(dtype=vec3),
        held: wp.array(dtype=wp.int32),
        wall_count: int,
        wall_spring_t: wp.array(dtype=vec3),
        wall_spring_r: wp.array(dtype=vec3),
        # outputs (its offsets are inputs)
        packed: Packed,
    ):
        """Row i's used slots to ``packed`` from offset[i], its kept wall springs from wall_offset[i]. Slot k of
        row i is ``nbr_start[i] + k * slot_stride``."""
        i = wp.tid()
        o = packed.offset[i]
        for k in range(count[i]):
            s = nbr_start[i] + k * slot_stride
            packed.index[o + k] = nbr_index[s]
            packed.spring_t[o + k] = spring_t[s]
            packed.spring_r[o + k] = spring_r[s]
        o = packed.wall_offset[i]
        for k in range(wall_count):
            if wall_kept(held[i], k) != 0:
                packed.wall[o] = k
                packed.wall_t[o] = wall_spring_t[i * wall_count + k]
                packed.wall_r[o] = wall_spring_r[i * wall_count + k]
                o += 1

    @wp.kernel(module="unique", enable_backward=False)
    def unpack_history(
        count: wp.array(dtype=wp.int32),
        held: wp.array(dtype=wp.int32),
        permuted: int,
        perm: wp.array(dtype=wp.int32),
        inverse: wp.array(dtype=wp.int32),
        nbr_start: wp.array(dtype=wp.int32),
        slot_stride: int,
        wall_count: int,
        packed: Packed,
        # outputs
        nbr_index: wp.array(dtype=wp.int32),
        spring_t: wp.array(dtype=vec3),
        spring_r: wp.array(dtype=vec3),
        wall_spring_t: wp.array(dtype=vec3),
        wall_spring_r: wp.array(dtype=vec3),
    ):
        """Row i (``count[i]`` slots; slots past it are left alone) and wall springs i (the walls that ``held[i]``
        does not keep set to zero) from the packed entries of grain i or, if ``permuted``, of grain perm[i] of the
        packed order, each partner index j then renumbered to inverse[j]. ``count`` and ``held`` are in the
        target order (already permuted), the packed offsets in the packed one."""
        i = wp.tid()
        src = i
        if permuted != 0:
            src = perm[i]
        o = packed.offset[src]
        for k in range(count[i]):
            s = nbr_start[i] + k * slot_stride
            j = packed.index[o + k]
            if permuted != 0:
                j = inverse[j]
            nbr_index[s] = j
            spring_t[s] = packed.spring_t[o + k]
            spring_r[s] = packed.spring_r[o + k]
        if wall_count > 0:
            zero = vec3(scalar(0.0))
            for k in range(wall_count):
                wall_spring_t[i * wall_count + k] = zero
                wall_spring_r[i * wall_count + k] = zero
            o = packed.wall_offset[src]
            for m in range(count_walls(held[i], wall_count)):
                k = packed.wall[o + m]
                wall_spring_t[i * wall_count + k] = packed.wall_t[o + m]
                wall_spring_r[i * wall_count + k] = packed.wall_r[o + m]

    _kernels[scalar] = Namespace(Packed=Packed, pack_history=pack_history, unpack_history=unpack_history,
                                 count_kept_walls=count_kept_walls, packed_lengths=packed_lengths)
    return _kernels[scalar]
