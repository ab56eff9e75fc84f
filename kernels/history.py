"""Contact history over a rebuild: each pair's springs carried from its old slot to its new one, in place
(DEM-Engine's history mapping, done per grain; docs/physics.md §7).

Both rows are sorted by the partner's stable id (a wall's slot by its key after them, see
:func:`demwarp.kernels.cells.partner_key`), so a pair's history is found again by merging the two rows.
"""

import warp as wp

from .cells import partner_key
from .types import Namespace, make_types

_kernels = {}


def make_history_kernels(scalar):
    """Return the history-remapping kernel (``remap_history``) for one scalar type, as a namespace."""
    if scalar in _kernels:
        return _kernels[scalar]
    vec3 = wp.types.vector(3, scalar)
    types = make_types(scalar)

    @wp.func
    def partner_id(index: wp.array(dtype=wp.int32), grain_id: wp.array(dtype=wp.int32), row: int, slot: int,
                   slot_stride: int) -> int:
        """The sort key of the partner in ``slot`` of the row starting at ``row``: its stable id (a wall's key)."""
        return partner_key(index[row + slot * slot_stride], grain_id)

    @wp.func
    def carry_springs(spring_t: wp.array(dtype=vec3), spring_r: wp.array(dtype=vec3), source: int, target: int,
                      keep: int):
        """Both springs of a pair from slot ``source`` to slot ``target`` (zeros unless ``keep``)."""
        if keep != 0:
            spring_t[target] = spring_t[source]
            spring_r[target] = spring_r[source]
        else:
            spring_t[target] = vec3(scalar(0.0))
            spring_r[target] = vec3(scalar(0.0))

    @wp.func
    def keeps_history(i: int, j: int, x: wp.array(dtype=vec3), radius: wp.array(dtype=scalar),
                      overlapping_only: int, wall_count: int, bodies: types.Bodies) -> int:
        """Whether a listed pair keeps its springs over a rebuild: always, or with ``overlapping_only`` (LIGGGHTS'
        keep-until-rebuild emulation, docs/physics.md §7.2) only while it overlaps, for a grain pair (j ≥ 0) and a
        projectile's (j = −1 − W − p) alike. A wall's springs (−W ≤ j < 0) are always kept: the force kernel zeroes
        them at once when apart (docs/physics.md §5)."""
        if overlapping_only != 0:
            if j >= 0:
                if wp.length(x[i] - x[j]) >= radius[i] + radius[j]:
                    return 0
            elif -1 - j >= wall_count:
                p = -1 - j - wall_count
                if wp.length(x[i] - bodies.x[p]) >= radius[i] + bodies.radius[p]:
                    return 0
        return 1

    @wp.kernel(module="unique", enable_backward=False)
    def remap_history(
        old_index: wp.array(dtype=wp.int32),
        old_count: wp.array(dtype=wp.int32),
        new_index: wp.array(dtype=wp.int32),
        new_count: wp.array(dtype=wp.int32),
        nbr_start: wp.array(dtype=wp.int32),
        slot_stride: int,
        grain_id: wp.array(dtype=wp.int32),
        x: wp.array(dtype=vec3),
        radius: wp.array(dtype=scalar),
        overlapping_only: int,
        wall_count: int,
        bodies: types.Bodies,
        # outputs (in place)
        spring_t: wp.array(dtype=vec3),
        spring_r: wp.array(dtype=vec3),
    ):
        """Carries each pair's springs from its slot in the old row to its slot in the new one, in place (no
        scratch springs). Both rows are sorted by partner id and hold current indices (a partner's stable id is
        ``grain_id`` at its index); slot k of row i sits at ``nbr_start[i] + k * slot_stride`` in both.

        A pair kept over the rebuild moves from old slot a to new slot b, and b grows with a (both rows are
        sorted), so the pairs that move to an earlier slot (b ≤ a) can go first, in ascending order, and those
        that move to a later one (b > a) second, in descending order: neither pass writes a slot whose old pair
        is still to be moved. A pair absent from the old row is zeroed in the second pass. Thread i reads and
        writes row i only.
        """
        i = wp.tid()
        row = nbr_start[i]
        n_old = old_count[i]
        n_new = new_count[i]
        # pairs moving to an earlier slot or staying, ascending
        a = int(0)
        for b in range(n_new):
            pid = partner_id(new_index, grain_id, row, b, slot_stride)
            while a < n_old:
                if partner_id(old_index, grain_id, row, a, slot_stride) < pid:
                    a += 1
                else:
                    break
            if a < n_old and b <= a:
                if partner_id(old_index, grain_id, row, a, slot_stride) == pid:
                    keep = keeps_history(i, new_index[row + b * slot_stride], x, radius, overlapping_only, wall_count,
                                         bodies)
                    carry_springs(spring_t, spring_r, row + a * slot_stride, row + b * slot_stride, keep)
        # pairs moving to a later slot, descending; a pair new to the row starts at zero (every old pair that sat in
        # its slot has moved by then: to an earlier slot in the first pass, to a later one already in this one)
        a = int(n_old - 1)
        for k in range(n_new):
            b = int(n_new - 1 - k)
            pid = partner_id(new_index, grain_id, row, b, slot_stride)
            while a >= 0:
                if partner_id(old_index, grain_id, row, a, slot_stride) > pid:
                    a -= 1
                else:
                    break
            found = int(0)
            if a >= 0:
                if partner_id(old_index, grain_id, row, a, slot_stride) == pid:
                    found = 1
            if found == 0:
                carry_springs(spring_t, spring_r, row + b * slot_stride, row + b * slot_stride, 0)
            elif b > a:
                keep = keeps_history(i, new_index[row + b * slot_stride], x, radius, overlapping_only, wall_count,
                                         bodies)
                carry_springs(spring_t, spring_r, row + a * slot_stride, row + b * slot_stride, keep)

    _kernels[scalar] = Namespace(remap_history=remap_history)
    return _kernels[scalar]
