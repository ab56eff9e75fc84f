"""Packed contact history: the used slots of every neighbour row side by side (a compressed-row copy), for restore
points and reorderings (docs/design.md §4).

A row of K slots holds ``count[i]`` partners (grains, then the walls within reach), 4.8 on average against K = 15 in
a settled bed, and only the pairs that touch hold springs (2.1 of them). The copy keeps every used slot's partner and
only the springs that are not zero: row i's partners start at ``offset[i]`` (an exclusive scan of the counts), each
as 2 j + 1 when its springs follow, 2 j when they are zero; its springs start at ``spring_offset[i]`` (a scan of the
rows' held springs). A spring is zero when every component compares equal to 0 (a −0 comes back as +0).
"""

import warp as wp

from .types import Namespace

_kernels = {}


@wp.kernel(module="unique", enable_backward=False)
def packed_lengths(
    count: wp.array(dtype=wp.int32),
    offset: wp.array(dtype=wp.int32),
    held: wp.array(dtype=wp.int32),
    spring_offset: wp.array(dtype=wp.int32),
    last: int,
    # outputs
    lengths: wp.array(dtype=wp.int32),
):
    """lengths = (partners, springs) of the packed copy (one thread; ``last`` is the last grain)."""
    lengths[0] = offset[last] + count[last]
    lengths[1] = spring_offset[last] + held[last]


def make_packing_kernels(scalar):
    """Return the struct of a packed copy (``Packed``) and the kernels that pack a list's history
    (``pack_history``) and unpack it, in place or permuted (``unpack_history``), for one scalar type, as a
    namespace."""
    if scalar in _kernels:
        return _kernels[scalar]
    vec3 = wp.types.vector(3, scalar)

    @wp.struct
    class Packed:
        """A packed copy: row i's partners (2 j + 1 with springs, 2 j without) from ``offset[i]``, its springs (ξ [m],
        M [N m]) from ``spring_offset[i]``."""

        offset: wp.array(dtype=wp.int32)
        index: wp.array(dtype=wp.int32)
        spring_offset: wp.array(dtype=wp.int32)
        spring_t: wp.array(dtype=vec3)
        spring_r: wp.array(dtype=vec3)

    @wp.func
    def holds(t: vec3, r: vec3) -> int:
        """1 where a slot's springs are not zero (every component tested: a tiny one squared would vanish)."""
        zero = scalar(0.0)
        if t[0] != zero or t[1] != zero or t[2] != zero or r[0] != zero or r[1] != zero or r[2] != zero:
            return 1
        return 0

    @wp.kernel(module="unique", enable_backward=False)
    def count_held(
        count: wp.array(dtype=wp.int32),
        nbr_start: wp.array(dtype=wp.int32),
        slot_stride: int,
        spring_t: wp.array(dtype=vec3),
        spring_r: wp.array(dtype=vec3),
        # outputs
        held: wp.array(dtype=wp.int32),
    ):
        """held[i]: the slots of row i whose springs are not zero."""
        i = wp.tid()
        m = int(0)
        for k in range(count[i]):
            s = nbr_start[i] + k * slot_stride
            m += holds(spring_t[s], spring_r[s])
        held[i] = m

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
        """Row i's used slots to ``packed``: partners from offset[i], the springs that are not zero from
        spring_offset[i]. Slot k of row i is ``nbr_start[i] + k * slot_stride``."""
        i = wp.tid()
        o = packed.offset[i]
        h = packed.spring_offset[i]
        for k in range(count[i]):
            s = nbr_start[i] + k * slot_stride
            t = spring_t[s]
            r = spring_r[s]
            flag = holds(t, r)
            packed.index[o + k] = 2 * nbr_index[s] + flag
            if flag != 0:
                packed.spring_t[h] = t
                packed.spring_r[h] = r
                h += 1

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
        inverse[j] (a wall's, j < 0, stays); springs not packed are zero. ``count`` is in the target order (already
        permuted), the packed offsets in the packed one."""
        i = wp.tid()
        src = i
        if permuted != 0:
            src = perm[i]
        o = packed.offset[src]
        h = packed.spring_offset[src]
        zero = vec3(scalar(0.0))
        for k in range(count[i]):
            s = nbr_start[i] + k * slot_stride
            e = packed.index[o + k]
            j = e >> 1  # (arithmetic: a wall's −1 − k comes back)
            if permuted != 0 and j >= 0:
                j = inverse[j]
            nbr_index[s] = j
            if (e & 1) != 0:
                spring_t[s] = packed.spring_t[h]
                spring_r[s] = packed.spring_r[h]
                h += 1
            else:
                spring_t[s] = zero
                spring_r[s] = zero

    _kernels[scalar] = Namespace(Packed=Packed, count_held=count_held, pack_history=pack_history,
                                 unpack_history=unpack_history, packed_lengths=packed_lengths)
    return _kernels[scalar]
