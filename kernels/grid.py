"""Neighbour search for polydisperse grains: linked cells, Verlet skin and history remapping (physics.md §7).

The list is full (a pair sits in both grains' rows) or half (a pair sits in one row only, as LIGGGHTS'
list: the smaller stable id's when the ids' sum is even, the larger's when odd, which balances the
rows). Each row is sorted by the partner's stable id, so a rebuild or a reordering of the grains does
not change the order of a row's force sum, and the
history of a pair is found again by merging two sorted rows (DEM-Engine's history mapping, done
per grain). A pair is listed when |x_i − x_j| ≤ R_i + R_j + skin (LIGGGHTS' criterion with cdf = 1).
"""

import warp as wp

from .types import ERROR_CAPACITY

_kernels = {}


def make_grid_kernels(scalar):
    """Return the neighbour-search kernels for one scalar type (a namespace of kernels)."""
    if scalar in _kernels:
        return _kernels[scalar]
    vec3 = wp.types.vector(3, scalar)

    @wp.kernel(module="unique", enable_backward=False)
    def displacement_exceeds(
        x: wp.array(dtype=vec3),
        x_at_build: wp.array(dtype=vec3),
        limit_sq: scalar,
        # outputs
        flag: wp.array(dtype=wp.int32),
    ):
        """Sets flag[0] = 1 when some grain moved more than half the skin since the last build (§7.1)."""
        i = wp.tid()
        d = x[i] - x_at_build[i]
        if wp.dot(d, d) > limit_sq:
            flag[0] = 1

    @wp.func
    def owns(id_i: int, id_j: int) -> bool:
        """Whether the pair of stable ids (id_i, id_j) sits in id_i's row of a half list: the smaller id's when
        id_i + id_j is even, the larger's when odd, so that every row holds about half its neighbours whatever
        the numbering (mirrored on the host by :func:`demwarp.contacts.owner_is_first`)."""
        if (id_i + id_j) % 2 == 0:
            return id_i < id_j
        return id_i > id_j

    @wp.func
    def listed(i: int, j: int, id_i: int, id_j: int, half: int, xi: vec3, ri: scalar, x: wp.array(dtype=vec3),
               radius: wp.array(dtype=scalar), skin: scalar) -> bool:
        """The listing criterion of physics.md §7.1: j ≠ i and |x_i − x_j| ≤ R_i + R_j + skin; a half list
        (``half`` ≠ 0) keeps the pair only in the row of its owner (see ``owns``). The distance is computed only
        for the pairs the row may hold, and j's position and radius are read only then (Warp's ``and`` evaluates
        both sides)."""
        if j == i:
            return False
        if half != 0 and not owns(id_i, id_j):
            return False
        cut = ri + radius[j] + skin
        d = xi - x[j]
        return wp.dot(d, d) <= cut * cut

    @wp.func
    def wrapped_cell(c: scalar, dim: int) -> int:
        """The cell coordinate of a scaled coordinate ``c`` on an axis of ``dim`` cells (wraps: any position has a
        cell, far ones share cells with near ones)."""
        k = int(wp.floor(c)) % dim
        if k < 0:
            k += dim
        return k

    @wp.func
    def cell_index(cx: int, cy: int, cz: int, dim_x: int, dim_y: int) -> int:
        """The linear index of cell (cx, cy, cz), z-major: the linked cells and the reordering keys share it."""
        return (cz * dim_y + cy) * dim_x + cx

    @wp.func
    def cell_span(dim: int):
        """The neighbour offsets (lowest, highest) to visit on an axis of ``dim`` cells: -1..1, or each distinct cell
        once where the axis wraps onto itself (0..1 for 2 cells, 0..0 for 1)."""
        lo = int(-1)
        hi = int(1)
        if dim < 3:
            lo = 0
        if dim < 2:
            hi = 0
        return lo, hi

    @wp.func
    def neighbour_cell(g: int, offset: int, dim: int) -> int:
        """Cell ``g + offset`` (offset -1, 0 or 1) on an axis of ``dim`` cells, wrapped (no integer division)."""
        k = g + offset
        if k < 0:
            k += dim
        elif k >= dim:
            k -= dim
        return k

    @wp.func
    def face_gap(offset: int, frac: scalar, dim: int) -> scalar:
        """The distance [cells] from a point at fraction ``frac`` (0..1) across its cell to the neighbour cell at
        ``offset`` (-1, 0, 1) on one axis; 0 where the axis has fewer than 3 cells (a visited cell then stands for
        both sides)."""
        gap = scalar(0.0)
        if dim >= 3:
            if offset < 0:
                gap = frac
            elif offset > 0:
                gap = scalar(1.0) - frac
        return gap

    @wp.kernel(module="unique", enable_backward=False)
    def clear_cells(
        # outputs
        cell_head: wp.array(dtype=wp.int32),
    ):
        """Empties every cell of the linked-cell grid."""
        cell_head[wp.tid()] = -1

    @wp.kernel(module="unique", enable_backward=False)
    def link_cells(
        x: wp.array(dtype=vec3),
        origin: vec3,
        inv_cell: scalar,
        dim_x: int,
        dim_y: int,
        dim_z: int,
        # outputs
        cell_head: wp.array(dtype=wp.int32),
        cell_next: wp.array(dtype=wp.int32),
    ):
        """Pushes grain i onto its cell's list: cell_head[c] is a cell's first grain, cell_next[i] the grain after i
        (-1 ends a list). Kernels only, no sort and no allocation, so a rebuild can run inside a CUDA graph's
        conditional node; the order within a cell varies from run to run, which the rows' sort by stable id
        removes."""
        i = wp.tid()
        c = (x[i] - origin) * inv_cell
        cell = cell_index(wrapped_cell(c[0], dim_x), wrapped_cell(c[1], dim_y), wrapped_cell(c[2], dim_z), dim_x, dim_y)
        cell_next[i] = wp.atomic_exch(cell_head, cell, i)

    @wp.kernel(module="unique", enable_backward=False)
    def fill_neighbors(
        cell_head: wp.array(dtype=wp.int32),
        cell_next: wp.array(dtype=wp.int32),
        origin: vec3,
        inv_cell: scalar,
        dim_x: int,
        dim_y: int,
        dim_z: int,
        x: wp.array(dtype=vec3),
        radius: wp.array(dtype=scalar),
        grain_id: wp.array(dtype=wp.int32),
        skin: scalar,
        half: int,
        capacity: int,
        row_stride: int,
        slot_stride: int,
        # outputs
        nbr_index: wp.array(dtype=wp.int32),
        nbr_count: wp.array(dtype=wp.int32),
        count_max: wp.array(dtype=wp.int32),
    ):
        """Row i of the list: partners' current indices, sorted by their stable ids (insertion sort); slot k of
        row i is ``i * row_stride + k * slot_stride``.

        A row longer than ``capacity`` is cut there; count_max[0] gets the longest row's true length either way.
        """
        i = wp.tid()
        xi = x[i]
        ri = radius[i]
        id_i = grain_id[i]
        row = i * row_stride
        # the 27 cells around grain i's (the cell is 2 R_max + skin wide), each once on axes of fewer than 3 cells,
        # less those farther from x_i than any partner can be, R_i + R_max + skin (about a third of them; a
        # partner lies within one cell width, so its cell is one of the 27 and never skipped)
        q = (xi - origin) * inv_cell
        fx = q[0] - wp.floor(q[0])
        fy = q[1] - wp.floor(q[1])
        fz = q[2] - wp.floor(q[2])
        reach = (ri + scalar(0.5) * skin) * inv_cell + scalar(0.5)  # R_i + R_max + skin [cells]: R_max = (cell-skin)/2
        reach_sq = reach * reach * scalar(1.001)  # (a margin for rounding: a skipped cell holds no partner)
        gx = wrapped_cell(q[0], dim_x)
        gy = wrapped_cell(q[1], dim_y)
        gz = wrapped_cell(q[2], dim_z)
        lo_x, hi_x = cell_span(dim_x)
        lo_y, hi_y = cell_span(dim_y)
        lo_z, hi_z = cell_span(dim_z)
        c = int(0)
        total = int(0)
        for oz in range(lo_z, hi_z + 1):
            cz = neighbour_cell(gz, oz, dim_z)
            gap_z = face_gap(oz, fz, dim_z)
            for oy in range(lo_y, hi_y + 1):
                cy = neighbour_cell(gy, oy, dim_y)
                gap_y = face_gap(oy, fy, dim_y)
                gap_zy = gap_z * gap_z + gap_y * gap_y
                if gap_zy > reach_sq:
                    continue
                for ox in range(lo_x, hi_x + 1):
                    cx = neighbour_cell(gx, ox, dim_x)
                    gap_x = face_gap(ox, fx, dim_x)
                    if gap_zy + gap_x * gap_x > reach_sq:
                        continue
                    j = cell_head[cell_index(cx, cy, cz, dim_x, dim_y)]
                    while j >= 0:
                        pid = grain_id[j]
                        is_listed = listed(i, j, id_i, pid, half, xi, ri, x, radius, skin)
                        if is_listed:
                            total += 1
                        if is_listed and c < capacity:
                            # insertion: shift larger ids one slot up
                            # (Warp's `and` does not short-circuit, so the bound test is a separate branch)
                            s = row + c * slot_stride
                            while s > row:
                                below = s - slot_stride
                                if grain_id[nbr_index[below]] > pid:
                                    nbr_index[s] = nbr_index[below]
                                    s = below
                                else:
                                    break
                            nbr_index[s] = j
                            c += 1
                        j = cell_next[j]
        nbr_count[i] = c
        wp.atomic_max(count_max, 0, total)

    @wp.func
    def partner_id(index: wp.array(dtype=wp.int32), grain_id: wp.array(dtype=wp.int32), row: int, slot: int,
                   slot_stride: int) -> int:
        """The stable id of the partner in ``slot`` of the row starting at ``row``."""
        return grain_id[index[row + slot * slot_stride]]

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
                      overlapping_only: int) -> int:
        """Whether a listed pair keeps its springs over a rebuild: always, or with ``overlapping_only`` (LIGGGHTS'
        keep-until-rebuild emulation, physics.md §7.2) only while it overlaps."""
        if overlapping_only != 0:
            d = x[i] - x[j]
            if wp.length(d) >= radius[i] + radius[j]:
                return 0
        return 1

    @wp.kernel(module="unique", enable_backward=False)
    def remap_history(
        old_index: wp.array(dtype=wp.int32),
        old_count: wp.array(dtype=wp.int32),
        new_index: wp.array(dtype=wp.int32),
        new_count: wp.array(dtype=wp.int32),
        row_stride: int,
        slot_stride: int,
        grain_id: wp.array(dtype=wp.int32),
        x: wp.array(dtype=vec3),
        radius: wp.array(dtype=scalar),
        overlapping_only: int,
        # outputs (in place)
        spring_t: wp.array(dtype=vec3),
        spring_r: wp.array(dtype=vec3),
    ):
        """Carries each pair's springs from its slot in the old row to its slot in the new one, in place (no
        scratch springs). Both rows are sorted by partner id and hold current indices (a partner's stable id is
        ``grain_id`` at its index); slot k of row i sits at ``i * row_stride + k * slot_stride`` in both.

        A pair kept over the rebuild moves from old slot a to new slot b, and b grows with a (both rows are
        sorted), so the pairs that move to an earlier slot (b ≤ a) can go first, in ascending order, and those
        that move to a later one (b > a) second, in descending order: neither pass writes a slot whose old pair
        is still to be moved. A pair absent from the old row is zeroed in the second pass. Thread i reads and
        writes row i only.
        """
        i = wp.tid()
        row = i * row_stride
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
                    keep = keeps_history(i, new_index[row + b * slot_stride], x, radius, overlapping_only)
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
                keep = keeps_history(i, new_index[row + b * slot_stride], x, radius, overlapping_only)
                carry_springs(spring_t, spring_r, row + a * slot_stride, row + b * slot_stride, keep)

    @wp.kernel(module="unique", enable_backward=False)
    def finish_build(
        count_max: wp.array(dtype=wp.int32),
        capacity: int,
        # outputs
        rebuilds: wp.array(dtype=wp.int32),
        error: wp.array(dtype=wp.int32),
    ):
        """One thread: counts the build and raises error[ERROR_CAPACITY] when a row did not fit its slots."""
        rebuilds[0] = rebuilds[0] + 1
        if count_max[0] > capacity:
            error[ERROR_CAPACITY] = 1

    @wp.kernel(module="unique", enable_backward=False)
    def cell_keys(
        x: wp.array(dtype=vec3),
        origin: vec3,
        inv_cell: scalar,
        dim_x: int,
        dim_y: int,
        dim_z: int,
        # outputs
        keys: wp.array(dtype=wp.int32),
        values: wp.array(dtype=wp.int32),
    ):
        """Sort key of a grain for spatial reordering: its cell's linear index (z-major), clamped to the box."""
        i = wp.tid()
        c = (x[i] - origin) * inv_cell
        cx = wp.clamp(int(wp.floor(c[0])), 0, dim_x - 1)
        cy = wp.clamp(int(wp.floor(c[1])), 0, dim_y - 1)
        cz = wp.clamp(int(wp.floor(c[2])), 0, dim_z - 1)
        keys[i] = cell_index(cx, cy, cz, dim_x, dim_y)
        values[i] = i

    @wp.kernel(module="unique", enable_backward=False)
    def invert_permutation(
        perm: wp.array(dtype=wp.int32),
        # outputs
        inverse: wp.array(dtype=wp.int32),
    ):
        """inverse[perm[i]] = i: the new index of the grain that was at index perm[i]."""
        i = wp.tid()
        inverse[perm[i]] = i

    @wp.kernel(module="unique", enable_backward=False)
    def renumber_rows(
        inverse: wp.array(dtype=wp.int32),
        nbr_count: wp.array(dtype=wp.int32),
        row_stride: int,
        slot_stride: int,
        # outputs
        nbr_index: wp.array(dtype=wp.int32),
    ):
        """Each used slot's partner index into the new order (slots past a row's count are left alone)."""
        i, k = wp.tid()
        if k < nbr_count[i]:
            s = i * row_stride + k * slot_stride
            nbr_index[s] = inverse[nbr_index[s]]

    class _GridKernels:
        pass

    g = _GridKernels()
    g.displacement_exceeds = displacement_exceeds
    g.fill_neighbors = fill_neighbors
    g.remap_history = remap_history
    g.finish_build = finish_build
    g.cell_keys = cell_keys
    g.clear_cells = clear_cells
    g.link_cells = link_cells
    g.invert_permutation = invert_permutation
    g.renumber_rows = renumber_rows
    _kernels[scalar] = g
    return g


_gathers = {}


def make_gather(dtype):
    """Return the kernels that permute a per-grain array and per-grain rows by ``perm``, and the one that widens
    rows (``gather, gather_rows, widen_rows``); slot k of row i is ``i * row_stride + k * slot_stride``."""
    if dtype in _gathers:
        return _gathers[dtype]

    @wp.kernel(module="unique", enable_backward=False)
    def gather(
        src: wp.array(dtype=dtype),
        perm: wp.array(dtype=wp.int32),
        # outputs
        dst: wp.array(dtype=dtype),
    ):
        """dst[i] = src[perm[i]]: grain i of the new order is grain perm[i] of the old one."""
        i = wp.tid()
        dst[i] = src[perm[i]]

    @wp.kernel(module="unique", enable_backward=False)
    def gather_rows(
        src: wp.array(dtype=dtype),
        perm: wp.array(dtype=wp.int32),
        row_stride: int,
        slot_stride: int,
        # outputs
        dst: wp.array(dtype=dtype),
    ):
        """Row i of dst = row perm[i] of src (launched over (rows, slots))."""
        i, k = wp.tid()
        dst[i * row_stride + k * slot_stride] = src[perm[i] * row_stride + k * slot_stride]

    @wp.kernel(module="unique", enable_backward=False)
    def widen_rows(
        src: wp.array(dtype=dtype),
        row_stride: int,
        slot_stride: int,
        new_row_stride: int,
        new_slot_stride: int,
        # outputs
        dst: wp.array(dtype=dtype),
    ):
        """Row i of src into the first slots of row i of dst, a list with more slots per row (launched over
        (rows, the old slots))."""
        i, k = wp.tid()
        dst[i * new_row_stride + k * new_slot_stride] = src[i * row_stride + k * slot_stride]

    _gathers[dtype] = (gather, gather_rows, widen_rows)
    return _gathers[dtype]
