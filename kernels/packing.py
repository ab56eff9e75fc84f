"""Packed contact history: the used slots of every neighbour row side by side (a compressed-row copy), for restore
points and reorderings (docs/design.md §5).

A row of K slots holds ``count[i]`` partners (grains, then the walls within reach), 4.8 on average against K = 15 in
a settled bed, so a copy of the used slots moves and keeps about a third of the rows' bytes. Row i's entries start at
``offset[i]``, an exclusive scan of the counts.
"""

import warp as wp

from .types import Namespace

_kernels = {}


@wp.kernel(module="unique", enable_backward=False)
def packed_length(
    count: wp.array(dtype=wp.int32),
    offset: wp.array(dtype=wp.int32),
    last: int,
    # outputs
    length: wp.array(dtype=wp.int32),
):
    """length[0]: the entries of the packed copy (one thread; ``last`` is the last grain)."""
    length[0] = offset[last] + count[last]


def make_packing_kernels(scalar):
    """Return the struct of a packed copy (``Packed``) and the kernels that pack a list's history
    (``pack_history``) and unpack it, in place or permuted (``unpack_history``), for one scalar type, as a
    namespace."""
    if scalar in _kernels:
        return _kernels[scalar]
    vec3 = wp.types.vector(3, scalar)

    @wp.struct
    class Packed:
        """A packed copy: row i's entries (partner index, ξ [m], M [N m]) from ``offset[i]``."""

        offset: wp.array(dtype=wp.int32)
        index: wp.array(dtype=wp.int32)
        spring_t: wp.array(dtype=vec3)
        spring_r: wp.array(dtype=vec3)

    @wp.kernel(module="unique", enable_backward=False)
    def pack_history(
        count: wp.array(dtype=wp.int32),
        nbr_start: wp.array(dtype=wp.int32),
        slot_stride: int,
        nbr_index: wp.array(dtype=wp.int32),
        spring_t: wp.array(dtype=vec3),
        spring_r: wp.array(dtype=vec3),
        # outputs (its offsets are inputs)
        packed: Packed,
    ):
        """Row i's used slots to ``packed`` from offset[i]. Slot k of row i is ``nbr_start[i] + k * slot_stride``."""
        i = wp.tid()
        o = packed.offset[i]
        for k in range(count[i]):
            s = nbr_start[i] + k * slot_stride
            packed.index[o + k] = nbr_index[s]
            packed.spring_t[o + k] = spring_t[s]
            packed.spring_r[o + k] = spring_r[s]

    @wp.kernel(module="unique", enable_backward=False)
    def unpack_history(
        count: wp.array(dtype=wp.int32),
        permuted: int,
        perm: wp.array(dtype=wp.int32),
        inverse: wp.array(dtype=wp.int32),
        nbr_start: wp.array(dtype=wp.int32),
        slot_stride: int,
        packed: Packed,
        # outputs
        nbr_index: wp.array(dtype=wp.int32),
        spring_t: wp.array(dtype=vec3),
        spring_r: wp.array(dtype=vec3),
    ):
        """Row i (``count[i]`` slots; slots past it are left alone) from the packed entries of grain i or, if
        ``permuted``, of grain perm[i] of the packed order, each grain partner's index j then renumbered to
        inverse[j] (a wall's, j < 0, stays). ``count`` is in the target order (already permuted), the packed offsets
        in the packed one."""
        i = wp.tid()
        src = i
        if permuted != 0:
            src = perm[i]
        o = packed.offset[src]
        for k in range(count[i]):
            s = nbr_start[i] + k * slot_stride
            j = packed.index[o + k]
            if permuted != 0 and j >= 0:
                j = inverse[j]
            nbr_index[s] = j
            spring_t[s] = packed.spring_t[o + k]
            spring_r[s] = packed.spring_r[o + k]

    _kernels[scalar] = Namespace(Packed=Packed, pack_history=pack_history, unpack_history=unpack_history,
                                 packed_length=packed_length)
    return _kernels[scalar]
