"""The neighbour list of polydisperse grains: linked cells and the Verlet skin (docs/physics.md §7).

The list is full (a pair sits in both grains' rows) or half (a pair sits in one row only, as LIGGGHTS'
list: the smaller stable id's when the ids' sum is even, the larger's when odd, which balances the
rows). Each row is sorted by the partner's stable id, so a rebuild or a reordering of the grains does
not change the order of a row's force sum, and the
history of a pair is found again by merging two sorted rows (DEM-Engine's history mapping, done
per grain). A pair is listed when |x_i − x_j| ≤ R_i + R_j + skin (LIGGGHTS' criterion with cdf = 1).

The walls within R_i + skin of a grain are slots of its row too (in a full list and a half list alike), after the
grains, in wall order: partner index −1 − k for wall k, sort key ``WALL_KEY`` + k (above every stable id; see
:func:`partner_key`); then the projectiles within R_i + R_p + skin, index −1 − W − p for projectile p of W walls.
A grain away from the walls and the projectiles then holds no springs of theirs and its force sum reads none of
them, and no contact can be missed: a grain listed without wall k was farther than R_i + skin from it, and moves
less than skin/2 before the next build; a projectile triggers a build as a grain does, when it moved more than
skin/2.
"""

import warp as wp

from .rows import row_slots
from .types import ERROR_CAPACITY, Namespace, make_types
from .walls import make_wall_geometry

_kernels = {}

#: the sort key of wall k's slot is WALL_KEY + k, of projectile p's WALL_KEY + W + p: after every stable id (ids stay
#: below 2^30)
WALL_KEY = wp.constant(1 << 30)


@wp.func
def partner_key(index: int, grain_id: wp.array(dtype=wp.int32)) -> int:
    """The sort key of a row slot holding partner ``index``: the grain's stable id, or ``WALL_KEY`` + k for wall k
    (index −1 − k; a projectile's index continues the walls')."""
    if index < 0:
        return WALL_KEY - 1 - index
    return grain_id[index]


def make_cell_kernels(scalar):
    """Return the linked-cell and list-building kernels (and the cell funcs the reordering shares) for one scalar
    type, as a namespace."""
    if scalar in _kernels:
        return _kernels[scalar]
    vec3 = wp.types.vector(3, scalar)
    types = make_types(scalar)
    wall_distance = make_wall_geometry(scalar, False)

    @wp.func
    def owns(id_i: int, id_j: int) -> bool:
        """Whether the pair of stable ids (id_i, id_j) sits in id_i's row of a half list: the smaller id's when
        id_i + id_j is even, the larger's when odd, so that every row holds about half its neighbours whatever
        the numbering (mirrored on the host by :func:`demwarp.core.contacts.owner_is_first`)."""
        if (id_i + id_j) % 2 == 0:
            return id_i < id_j
        return id_i > id_j

    @wp.func
    def listed(i: int, j: int, id_i: int, id_j: int, half: int, xi: vec3, ri: scalar, x: wp.array(dtype=vec3),
               radius: wp.array(dtype=scalar), skin: scalar) -> bool:
        """The listing criterion of docs/physics.md §7.1: j ≠ i and |x_i − x_j| ≤ R_i + R_j + skin; a half list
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
        box: types.GridBox,
        # outputs
        cell_head: wp.array(dtype=wp.int32),
        cell_next: wp.array(dtype=wp.int32),
    ):
        """Pushes grain i onto its cell's list: cell_head[c] is a cell's first grain, cell_next[i] the grain after i
        (-1 ends a list). Kernels only, no sort and no allocation, so a rebuild can run inside a CUDA graph's
        conditional node; the order within a cell varies from run to run, which the rows' sort by stable id
        removes."""
        i = wp.tid()
        c = (x[i] - box.origin) * box.inv_cell
        cell = cell_index(wrapped_cell(c[0], box.dim_x), wrapped_cell(c[1], box.dim_y), wrapped_cell(c[2], box.dim_z), box.dim_x, box.dim_y)
        cell_next[i] = wp.atomic_exch(cell_head, cell, i)

    @wp.func
    def insert_by_id(nbr_index: wp.array(dtype=wp.int32), grain_id: wp.array(dtype=wp.int32), row: int, c: int,
                     slot_stride: int, j: int, pid: int):
        """Grain j (stable id ``pid``) into slot c of a row whose first c slots are sorted by stable id: the larger
        ids shift one slot up (insertion sort)."""
        s = row + c * slot_stride
        while s > row:
            below = s - slot_stride
            if grain_id[nbr_index[below]] > pid:
                nbr_index[s] = nbr_index[below]
                s = below
            else:
                break
        nbr_index[s] = j

    @wp.func
    def append_walls_and_bodies(xi: vec3, ri: scalar, skin: scalar, walls: types.Walls, bodies: types.Bodies,
                                row: int, slots: int, slot_stride: int, c: int, total: int,
                                nbr_index: wp.array(dtype=wp.int32)):
        """The walls within R_i + skin (index −1 − k) and the projectiles within R_i + R_p + skin (−1 − W − p)
        appended after the c partners of a row of ``slots`` slots; returns the slots used and the row's true length
        (``total`` counts those beyond the slots too)."""
        for k in range(walls.count):  # (keys above every grain's: appended in order)
            dw, _normal = wall_distance(walls, k, xi, xi)
            if dw <= ri + skin:
                total += 1
                if c < slots:
                    nbr_index[row + c * slot_stride] = -1 - k
                    c += 1
        for p in range(bodies.count):
            cut = ri + bodies.radius[p] + skin
            d = xi - bodies.x[p]
            if wp.dot(d, d) <= cut * cut:
                total += 1
                if c < slots:
                    nbr_index[row + c * slot_stride] = -1 - walls.count - p
                    c += 1
        return c, total

    @wp.kernel(module="unique", enable_backward=False)
    def fill_neighbors(
        cell_head: wp.array(dtype=wp.int32),
        cell_next: wp.array(dtype=wp.int32),
        box: types.GridBox,
        x: wp.array(dtype=vec3),
        radius: wp.array(dtype=scalar),
        grain_id: wp.array(dtype=wp.int32),
        walls: types.Walls,
        bodies: types.Bodies,
        skin: scalar,
        half: int,
        nbr_start: wp.array(dtype=wp.int32),
        slot_stride: int,
        capacity: int,
        # outputs
        nbr_index: wp.array(dtype=wp.int32),
        nbr_count: wp.array(dtype=wp.int32),
        count_max: wp.array(dtype=wp.int32),
        need: wp.array(dtype=wp.int32),
    ):
        """Row i of the list: partners' current indices, sorted by their stable ids, then the walls and projectiles
        (``append_walls_and_bodies``); slot k of row i is ``nbr_start[i] + k * slot_stride``, the row has
        ``row_slots`` slots (``capacity``; 0: compact rows, see :mod:`.rows`).

        A row longer than its slots is cut there, count_max[1] is set and, for compact rows, need[i] gets its true
        length; count_max[0] gets the longest row's true length either way.
        """
        i = wp.tid()
        xi = x[i]
        ri = radius[i]
        id_i = grain_id[i]
        row = nbr_start[i]
        slots = row_slots(nbr_start, i, capacity)
        # the 27 cells around i's (2 R_max + skin wide; each once on axes of fewer than 3 cells), less those farther
        # than any partner can be, R_i + R_max + skin (about a third; a partner's cell is one of the 27, never skipped)
        q = (xi - box.origin) * box.inv_cell
        fx = q[0] - wp.floor(q[0])
        fy = q[1] - wp.floor(q[1])
        fz = q[2] - wp.floor(q[2])
        reach = (ri + scalar(0.5) * skin) * box.inv_cell + scalar(0.5)  # R_i + R_max + skin [cells]: R_max = (cell-skin)/2
        reach_sq = reach * reach * scalar(1.001)  # (a margin for rounding: a skipped cell holds no partner)
        gx = wrapped_cell(q[0], box.dim_x)
        gy = wrapped_cell(q[1], box.dim_y)
        gz = wrapped_cell(q[2], box.dim_z)
        lo_x, hi_x = cell_span(box.dim_x)
        lo_y, hi_y = cell_span(box.dim_y)
        lo_z, hi_z = cell_span(box.dim_z)
        c = int(0)
        total = int(0)
        for oz in range(lo_z, hi_z + 1):
            cz = neighbour_cell(gz, oz, box.dim_z)
            gap_z = face_gap(oz, fz, box.dim_z)
            for oy in range(lo_y, hi_y + 1):
                cy = neighbour_cell(gy, oy, box.dim_y)
                gap_y = face_gap(oy, fy, box.dim_y)
                gap_zy = gap_z * gap_z + gap_y * gap_y
                if gap_zy > reach_sq:
                    continue
                for ox in range(lo_x, hi_x + 1):
                    cx = neighbour_cell(gx, ox, box.dim_x)
                    gap_x = face_gap(ox, fx, box.dim_x)
                    if gap_zy + gap_x * gap_x > reach_sq:
                        continue
                    j = cell_head[cell_index(cx, cy, cz, box.dim_x, box.dim_y)]
                    while j >= 0:
                        pid = grain_id[j]
                        is_listed = listed(i, j, id_i, pid, half, xi, ri, x, radius, skin)
                        if is_listed:
                            total += 1
                        if is_listed and c < slots:  # (Warp's `and` does not short-circuit: a separate branch)
                            insert_by_id(nbr_index, grain_id, row, c, slot_stride, j, pid)
                            c += 1
                        j = cell_next[j]
        c, total = append_walls_and_bodies(xi, ri, skin, walls, bodies, row, slots, slot_stride, c, total, nbr_index)
        nbr_count[i] = c
        wp.atomic_max(count_max, 0, total)
        if total > slots:
            count_max[1] = 1
            if capacity == 0:
                need[i] = total

    @wp.kernel(module="unique", enable_backward=False)
    def finish_build(
        count_max: wp.array(dtype=wp.int32),
        # outputs
        rebuilds: wp.array(dtype=wp.int32),
        error: wp.array(dtype=wp.int32),
    ):
        """One thread: counts the build and raises error[ERROR_CAPACITY] when a row did not fit its slots
        (count_max[1] set by ``fill_neighbors``)."""
        rebuilds[0] = rebuilds[0] + 1
        if count_max[1] != 0:
            error[ERROR_CAPACITY] = 1

    _kernels[scalar] = Namespace(
        clear_cells=clear_cells, link_cells=link_cells,
        fill_neighbors=fill_neighbors, finish_build=finish_build, cell_index=cell_index, owns=owns,
    )
    return _kernels[scalar]
