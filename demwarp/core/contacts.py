"""Persistent contacts: the Verlet neighbour list and the springs it carries (docs/design.md §4, docs/physics.md §7).

Row i of the list holds grain i's neighbours within R_i + R_j + skin, sorted by the partner's
stable id, with the pair's tangential spring ξ and rolling history M seen from i. A full list has
every pair in both rows (each grain sums its own force: no atomics, sums independent of memory
order); a half list has it in one row only (see :func:`owner_is_first`; each pair evaluated once, the
reaction added to the partner: half the work, sums in memory order). A rebuild finds every old
spring again by partner id, so histories survive rebuilds and reordering. The walls within R_i + skin are slots of
row i too, after its grains (partner index −1 − k for wall k, see :mod:`demwarp.kernels.cells`), and so are the
projectiles within R_i + R_p + skin (−1 − W − p): only the grains near a wall or a projectile hold its springs.
"""

from __future__ import annotations

import logging
import math

import numpy as np
import warp as wp

from demwarp.kernels.grid import make_grid_kernels
from demwarp.kernels.rows import compact_total, compact_widths
from demwarp.kernels.types import make_types

from . import history_rows as rows_host
from .list_settings import grid_dims, half_list, resolved_layout
from .packed_history import PackedHistory
from .projectile import Projectiles
from .state import permute_in_place
from .walls import DeviceWalls

#: compact rows' arrays are allocated this factor above the slots their rows need, and again when they outgrow that
#: (or shrink below 1/SHRINK of it: after a trim, a settle's loose start)
COMPACT_GROWTH = 1.1
COMPACT_SHRINK = 1.25

log = logging.getLogger(__name__)

class Contacts:
    """Neighbour list and contact history of a scene.

    Attributes:
        half: a half list (each pair in one row only), else a full one (see
            :func:`~demwarp.core.list_settings.half_list`).
        layout: ``row``, ``column`` or ``compact`` (see :func:`~demwarp.core.list_settings.resolved_layout`,
            :meth:`host_rows`).
        capacity: slots of the widest row (K, the slots of every row, unless compact).
        nbr_start, slot_stride: slot k of row i is ``nbr_start[i] + k * slot_stride`` of the row arrays
            (``nbr_index``, ``spring_t``, ``spring_r``); nbr_start is (N+1,) int32 (see :mod:`demwarp.kernels.rows`).
        nbr_index: (slots,) int32, current index of each row's partners (rows sorted by the partners' stable ids,
            ``state.grain_id`` at these indices; a reordering renumbers them), then −1 − k for each wall k within
            reach.
        nbr_count: (N,) int32, partners in each row (grains and walls).
        need: (N+1,) int32 for compact rows (else empty): the true length of a row a build had to cut, for the next
            lay-out (zero else).
        spring_t: (slots,) vec3, tangential spring ξ [m] of each pair, grain i's view.
        spring_r: (slots,) vec3, EPSD2 rolling torque history [N m], grain i's view.
        walls: the model's walls as the kernels' struct (``wall_state.struct``, :class:`DeviceWalls`: their motion).
        projectiles: the :class:`~demwarp.core.projectile.Projectiles` the rows list (:meth:`use_projectiles`; none at
            first), ``bodies`` their struct.
        x_at_build: (N,) vec3, positions at the last build [m].
        rebuilds: number of builds so far.
    """

    def __init__(self, model, state, device, *, origin=None, extent=None, dims=None):
        self.device = device
        self.scalar = state.scalar
        self.vec3 = state.vec3
        self.kernels = make_grid_kernels(self.scalar)
        self.types = make_types(self.scalar)
        n = state.grain_count
        self.grain_count = n
        self.skin = model.skin
        self.radius_max = model.radius_max
        self.cell = max(2.0 * model.radius_max + model.skin, 1e-12)
        self.wall_count = len(model.walls)
        self.wall_list = tuple(model.walls)
        self.wall_state = DeviceWalls(model.walls, self.types, self.scalar, self.vec3, device)
        self.walls = self.wall_state.struct
        self.use_projectiles(Projectiles.empty(self.scalar, device))
        self.half = half_list(model.pair_list)
        self.layout = resolved_layout(model.slot_layout, device)
        self.compact = self.layout == "compact"
        self.row_slack = rows_host.ROW_SLACK  # (compact rows: grows as blocks rerun, :meth:`widen_slack`)
        self.slot_stride = n if self.layout == "column" else 1
        self.capacity = 0
        self._scratch = {}
        self._between = {}  # the reordering's buffers (between blocks only: not in a captured block's key)
        self._rebuilds = wp.zeros(1, dtype=wp.int32, device=device)
        self._build_error = wp.zeros(4, dtype=wp.int32, device=device)  # error word of the growing rebuild()
        self.nbr_index = self.spring_t = self.spring_r = self.nbr_start = None
        self.need = wp.zeros(n + 1 if self.compact else 0, dtype=wp.int32, device=device)
        self._lengths = wp.zeros(2, dtype=wp.int32, device=device)  # a compact lay-out's widest row and total
        self._allocate_rows(rows_host.MIN_CAPACITY)
        self.nbr_count = wp.zeros(n, dtype=wp.int32, device=device)
        self.x_at_build = wp.zeros(n, dtype=self.vec3, device=device)
        self.flag = wp.zeros(1, dtype=wp.int32, device=device)
        self._count_max = wp.zeros(2, dtype=wp.int32, device=device)  # longest row found, a row cut
        # grid box: origin and extent of the domain, for the cell grid dimensions and the reordering keys
        if origin is None or (extent is None and dims is None):
            x = state.x.numpy().astype(np.float64) if n else np.zeros((1, 3))
            lo, hi = x.min(axis=0), x.max(axis=0)
            origin, extent = lo - self.cell, (hi - lo) + 2 * self.cell
        self.origin = np.asarray(origin, dtype=np.float64)
        if dims is None:
            dims = grid_dims(extent, self.cell, n)
        self.dims = [int(d) for d in dims]
        # linked-cell grid (cells of 2 R_max + skin, wrapping): the first grain of each cell, the next of each grain
        self.cell_head = wp.zeros(math.prod(self.dims), dtype=wp.int32, device=device)
        self.cell_next = wp.zeros(max(n, 1), dtype=wp.int32, device=device)

    def use_projectiles(self, projectiles):
        """List ``projectiles`` in the rows from the next build on (their position at each build goes to their
        ``x_at_build``)."""
        self.projectiles = projectiles
        self.bodies = projectiles.struct(self.types)

    def _allocate_rows(self, capacity: int, starts=None, slots=None):
        """New row arrays: rows of ``capacity`` slots each, or (compact) rows from the host ``starts`` ((N+1,), the
        widest ``capacity``) in arrays of ``slots`` entries (default: what the starts need). The history is not
        kept (see :meth:`lay_out`)."""
        n = self.grain_count
        self.capacity = int(capacity)
        if starts is None:
            width = 1 if self.layout == "column" else self.capacity
            starts = np.arange(n + 1, dtype=np.int64) * width
            slots = n * self.capacity
        self.nbr_start = wp.array(np.asarray(starts, dtype=np.int32), dtype=wp.int32, device=self.device)
        self._allocate_slots(int(starts[-1]) if slots is None else int(slots))

    def _allocate_slots(self, slots: int):
        """New (zero) row arrays of ``slots`` entries at the current starts; the scratch goes with the old ones."""
        dev = self.device
        self.nbr_index = wp.zeros(slots, dtype=wp.int32, device=dev)
        self.spring_t = wp.zeros(slots, dtype=self.vec3, device=dev)
        self.spring_r = wp.zeros(slots, dtype=self.vec3, device=dev)
        self._scratch.clear()

    @property
    def slots(self) -> int:
        """Entries of the row arrays (N K, or a compact list's allocation)."""
        return int(self.nbr_index.shape[0])

    @property
    def uniform_capacity(self) -> int:
        """K for rows of one width, 0 for compact rows (the kernels' ``capacity``; see :mod:`demwarp.kernels.rows`)."""
        return 0 if self.compact else self.capacity

    def _host_slots(self):
        """(index, used): the array index of slot k of row i ((N, capacity) int64) and whether that slot is within
        the row's width ((N, capacity) bool), on the host."""
        n, k = self.grain_count, self.capacity
        start = self.nbr_start.numpy().astype(np.int64)
        width = np.diff(start) if self.compact else np.full(n, k)
        slot = np.arange(k)[None, :]
        used = slot < width[:, None]
        return np.where(used, start[:-1, None] + slot * self.slot_stride, 0), used

    def host_rows(self, array) -> np.ndarray:
        """A row array (device or host copy, (slots,) or (slots, 3)) on the host as (N, capacity) or (N, capacity,
        3), memory order, whatever the layout (zeros past a compact row's width)."""
        a = array.numpy() if isinstance(array, wp.array) else np.asarray(array)
        index, used = self._host_slots()
        rows = a[index]
        return np.where(used.reshape(used.shape + (1,) * (a.ndim - 1)), rows, 0).astype(a.dtype)

    def _device_rows(self, rows: np.ndarray, dtype):
        """(N, capacity) or (N, capacity, 3) host rows (memory order) as a device row array of the list's layout."""
        index, used = self._host_slots()
        flat = np.zeros((self.slots,) + rows.shape[2:], dtype=rows.dtype)
        if rows.shape[1] < self.capacity:  # (the slots past the rows' width are unused)
            rows = np.concatenate([rows, np.zeros((rows.shape[0], self.capacity - rows.shape[1]) + rows.shape[2:],
                                                  dtype=rows.dtype)], axis=1)
        flat[index[used]] = rows[:, :self.capacity][used]
        return wp.array(flat, dtype=dtype, device=self.device)

    @property
    def rebuilds(self) -> int:
        """Neighbour builds so far (a counter on the device: reading it waits for the device)."""
        return int(self._rebuilds.numpy()[0])

    @rebuilds.setter
    def rebuilds(self, value: int):
        self._rebuilds.fill_(int(value))

    def scratch(self, dtype, length: int, slot: int = 0, *, pool=None):
        """A reusable device buffer of ``length`` elements (once per dtype, length, slot) from ``pool`` or the step's."""
        pool = self._scratch if pool is None else pool
        key = (dtype, int(length), slot)
        buffer = pool.get(key)
        if buffer is None:
            buffer = pool[key] = wp.empty(int(length), dtype=dtype, device=self.device)
        return buffer

    @property
    def displacement_limit_sq(self):
        """(skin/2)² [m²] in the list's scalar: a grain that moved farther than skin/2 since the last build calls
        for a rebuild (docs/physics.md §7.1)."""
        return self.scalar((0.5 * self.skin) ** 2)

    def rebuild(self, state, *, overlapping_only=False, packed=None):
        """Rebuild the list from the current positions, widening the rows first if one would not fit (a host read
        per fill; the rows are filled again only when they are widened, through ``packed``, a :class:`PackedHistory`
        whose buffers are free now, or one for the call). Compact rows may take a third: a row the first fill did
        not cut is laid out from its old count, and the second may cut it (:attr:`need` then holds its length)."""
        if self.grain_count == 0:
            return
        self.begin_block()
        self._link_cells(state)
        self._fill(state)
        for _ in range(4):
            counts = self._count_max.numpy()
            if not counts[1]:
                break
            self.grow_to_fit(int(counts[0]), packed=packed)
            self._count_max.zero_()
            self._fill(state)
        else:
            raise RuntimeError("a neighbour row was still cut after the rows were widened four times")
        self._commit(state, self._build_error, overlapping_only)

    def begin_block(self):
        """Start a step block: :attr:`largest_row` then holds the longest row of the block's builds."""
        self._count_max.zero_()

    def lay_out_for_block(self, copy=None, packed=None):
        """Before a block: compact rows each as wide as its count plus the slack again, from ``copy`` (the block's
        restore point's packed history) or packed into ``packed`` (free buffers); nothing for rows of one width."""
        if self.compact and self.grain_count:
            self.lay_out(copy if copy is not None else packed.pack(self))

    def end_block(self):
        """A block ran through without a cut row: compact rows forget the lengths of the rows cut before it."""
        if self.compact:
            self.need.zero_()

    @property
    def largest_row(self) -> int:
        """The longest row any build found since :meth:`begin_block` (one host read)."""
        return int(self._count_max.numpy()[0])

    def grow_to_fit(self, longest: int, packed=None, copy=None):
        """Make room for the rows a build had to cut: rows of one width grow to hold a row of ``longest`` partners
        with room to spare (:func:`~demwarp.core.history_rows.capacity_for`); compact rows are laid out anew, each as
        wide as its true length (:attr:`need`) plus the slack. The history comes from ``copy`` (a :meth:`PackedHistory.pack` copy of this
        list as it stands), else it is packed into ``packed`` (free buffers; None: one for the call)."""
        if copy is None:
            copy = (packed if packed is not None else PackedHistory()).pack(self)
        self.lay_out(copy, capacity=None if self.compact else max(self.capacity, rows_host.capacity_for(longest)))

    def lay_out(self, copy, capacity=None):
        """Lay the rows out anew and unpack ``copy`` (a :class:`PackedHistory` copy whose counts and wall masks are
        this list's now) into them: rows of one width take ``capacity`` slots (None: as they are); compact rows
        take each count (or :attr:`need`) plus :attr:`row_slack`. The arrays keep their memory
        (captured blocks stay valid) unless the slots change: a wider K, compact rows that outgrew their
        allocation or need less than 1/:data:`COMPACT_SHRINK` of it."""
        if self.compact:
            self._lay_out_compact()
        elif capacity is not None and int(capacity) != self.capacity:
            self._allocate_rows(int(capacity))
        PackedHistory.unpack(copy, self)

    def widen_slack(self) -> int:
        """After a block a compact row outgrew: every row gets ``SLACK_STEP`` more slots of slack (at most
        ``MAX_ROW_SLACK``, :mod:`~demwarp.core.history_rows`) at its next lay-out. Returns the slack."""
        self.row_slack = max(self.row_slack, min(self.row_slack + rows_host.SLACK_STEP, rows_host.MAX_ROW_SLACK))
        return self.row_slack

    def _lay_out_compact(self):
        """New starts for compact rows from the counts and :attr:`need`, on the device (a scan and one host read of
        the total and the widest row). The needs stay until a block runs through (:meth:`end_block`)."""
        n, dev = self.grain_count, self.device
        if n == 0:
            return
        self._lengths.zero_()
        _, width = self.refresh_buffers()  # (the rebuild's counts: free between blocks)
        wp.launch(compact_widths, dim=n, inputs=[self.nbr_count, self.need, self.row_slack],
                  outputs=[width, self._lengths], device=dev)
        wp.utils.array_scan(width, self.nbr_start[:n], inclusive=False)
        wp.launch(compact_total, dim=1, inputs=[width, n], outputs=[self.nbr_start, self._lengths], device=dev)
        widest, total = (int(v) for v in self._lengths.numpy())
        self.capacity = widest
        if total > self.slots or total * COMPACT_SHRINK < self.slots:
            self._allocate_slots(max(int(total * COMPACT_GROWTH), 1))

    def refresh(self, state, error, *, overlapping_only=False):
        """Rebuild the list in place at the current capacity and carry every pair's springs over.

        No host read and no allocation, so a CUDA graph can hold it (the solver runs it under a
        conditional node). A row longer than :attr:`capacity` is cut and error[ERROR_CAPACITY] is raised:
        the caller then goes back to the state of the block's start, calls :meth:`grow` and steps again.
        """
        if self.grain_count == 0:
            return
        self._link_cells(state)
        self._fill(state)
        self._commit(state, error, overlapping_only)

    def _grid_box(self):
        """The grid's box as the kernels' struct (origin [m], 1/cell [1/m], cells per axis)."""
        box = self.types.GridBox()
        box.origin, box.inv_cell = self.vec3(*self.origin), self.scalar(1.0 / self.cell)
        box.dim_x, box.dim_y, box.dim_z = self.dims
        return box

    def _link_cells(self, state):
        """Sort the grains into the linked-cell grid (two kernels; see ``link_cells``)."""
        k = self.kernels
        wp.launch(k.clear_cells, dim=self.cell_head.shape[0], inputs=[], outputs=[self.cell_head], device=self.device)
        wp.launch(k.link_cells, dim=self.grain_count, inputs=[state.x, self._grid_box()],
                  outputs=[self.cell_head, self.cell_next], device=self.device)

    def _fill(self, state):
        """The new rows into the scratch buffers (cells linked); the longest row's true length into count_max[0], a
        cut row into count_max[1] (and its length into :attr:`need`, compact rows)."""
        self.wall_state.at_build()  # (the walls are listed where they are now)
        new_index, new_count = self.refresh_buffers()
        wp.launch(self.kernels.fill_neighbors, dim=self.grain_count,
                  inputs=[self.cell_head, self.cell_next, self._grid_box(), state.x, state.radius, state.grain_id,
                          self.walls, self.bodies, self.scalar(self.skin), int(self.half), self.nbr_start,
                          self.slot_stride, self.uniform_capacity],
                  outputs=[new_index, new_count, self._count_max, self.need], device=self.device)

    def _commit(self, state, error, overlapping_only):
        """Carry the springs from the live rows to the filled ones (in place, see ``remap_history``), make the
        filled rows live and count the build."""
        k = self.kernels
        new_index, new_count = self.refresh_buffers()
        wp.launch(k.remap_history, dim=self.grain_count,
                  inputs=[self.nbr_index, self.nbr_count, new_index, new_count, self.nbr_start, self.slot_stride,
                          state.grain_id, state.x, state.radius, int(overlapping_only), self.wall_count, self.bodies],
                  outputs=[self.spring_t, self.spring_r], device=self.device)
        pj = self.projectiles
        for live, new in ((self.nbr_index, new_index), (self.nbr_count, new_count), (self.x_at_build, state.x),
                          (pj.x_at_build, pj.x)):
            if live.shape[0]:
                wp.copy(live, new)
        wp.launch(k.finish_build, dim=1, inputs=[self._count_max], outputs=[self._rebuilds, error],
                  device=self.device)

    def refresh_buffers(self):
        """The scratch rows and counts :meth:`refresh` fills (once per capacity: call it before a capture)."""
        return self.scratch(wp.int32, self.slots, 0), self.scratch(wp.int32, self.grain_count, 0)

    def grow(self, capacity: int, packed=None):
        """Widen rows of one width to ``capacity`` slots, keeping their partners and springs (new arrays; through
        ``packed``, free :class:`PackedHistory` buffers, or one for the call)."""
        if capacity <= self.capacity or self.compact:
            return
        log.debug("neighbour rows grow from %d to %d slots", self.capacity, capacity)
        self.lay_out((packed if packed is not None else PackedHistory()).pack(self), capacity=capacity)

    def reorder_permutation(self, state):
        """A permutation (device int32) that sorts the grains by grid cell (z-major, clamped to the domain box)."""
        n = self.grain_count
        keys = wp.empty(2 * n, dtype=wp.int32, device=self.device)
        values = wp.empty(2 * n, dtype=wp.int32, device=self.device)
        # linear cell keys over the domain box (clamped at its faces), so neighbours in space sit near in memory
        wp.launch(self.kernels.cell_keys, dim=n,
                  inputs=[state.x, self._grid_box()],
                  outputs=[keys, values], device=self.device)
        wp.utils.radix_sort_pairs(keys, values, n)
        return values[:n]

    def reorder_buffers(self, spare=None):
        """The buffers a reordering permutes per-grain arrays through, as ``through(dtype, length)``: one that
        ``spare(dtype, length)`` lends (the solver lends its restore point's, idle between blocks), else one kept
        outside the step's scratch, so not in a captured block's key. (The rows: a packed copy, :meth:`permute`.)"""

        def through(dtype, length):
            lent = spare(dtype, length) if spare is not None else None
            return lent if lent is not None else self.scratch(dtype, length, pool=self._between)

        return through

    def permute(self, perm, spare=None, packed=None):
        """Move the rows of the history with the grains (``perm[i]``: old index of new grain i) and renumber the
        partners' indices into the new order, in place (the list stays valid; no rebuild is needed).

        The rows go through a packed copy (``packed``, a :class:`PackedHistory` whose buffers are
        free now, e.g. the solver's restore point's; None: one for the call), the per-grain arrays through
        :meth:`reorder_buffers` of ``spare``."""
        n = self.grain_count
        if n == 0:
            return
        packed = packed if packed is not None else PackedHistory()
        copy = packed.pack(self)  # (old order)
        through = self.reorder_buffers(spare)
        for name in ("nbr_count", "x_at_build"):
            permute_in_place(getattr(self, name), perm, 1, through)
        if self.compact:
            self.need.zero_()  # (no block ran on a cut row since: its rebuild finds the true lengths again)
            self._lay_out_compact()  # (the rows' widths follow their counts into the new order)
        inverse = self.scratch(wp.int32, n, 2, pool=self._between)
        wp.launch(self.kernels.invert_permutation, dim=n, inputs=[perm], outputs=[inverse], device=self.device)
        PackedHistory.unpack(copy, self, perm=perm, inverse=inverse)

    def partner_ids(self, state) -> np.ndarray:
        """(N, K) int32 on the host, memory order: the stable id of each slot's grain partner, −1 − k for wall k (0
        past a row's count)."""
        k = self.capacity
        index = self.host_rows(self.nbr_index)
        used = np.arange(k)[None, :] < self.nbr_count.numpy()[:, None]
        grains = used & (index >= 0)
        ids = state.grain_id.numpy()[np.where(grains, index, 0)]
        return np.where(grains, ids, np.where(used, index, 0)).astype(np.int32)

    def pair_counts(self) -> np.ndarray:
        """(N,) int32 on the host, memory order: the grain partners of each row (its count less the walls listed)."""
        index = self.host_rows(self.nbr_index)
        used = np.arange(self.capacity)[None, :] < self.nbr_count.numpy()[:, None]
        return (used & (index >= 0)).sum(axis=1).astype(np.int32)

    def history_rows(self, state) -> dict:
        """The contact history on the host in stable-id order, as a full list whatever :attr:`half` (a half list's
        pairs also appear in the partner's row, with the opposite springs): ``count`` (N,), ``partner`` (N, K)
        (stable ids), ``spring_t``, ``spring_r`` (N, K, 3) of the grain pairs, ``wall_spring_t``, ``wall_spring_r``
        (N, W, 3) of each (grain, wall) and ``projectile_spring_t``, ``projectile_spring_r`` (N, P, 3) of each (grain,
        projectile) (zero where the partner is not listed)."""
        order = state.order()
        partner = self.partner_ids(state)[order]
        count = self.nbr_count.numpy()[order]
        springs = {name: self.host_rows(getattr(self, name))[order] for name in ("spring_t", "spring_r")}
        rows, wall_rows = rows_host.split_others(count, partner, springs, self.wall_count, self.projectiles.count)
        if self.half:
            rows = rows_host.mirrored_rows(rows)
        return {**rows, **wall_rows}

    def load_history(self, state, rows, *, overlapping_only=False, x_at_build=None, rebuilds=None, projectiles=None):
        """Install history rows of :meth:`history_rows`'s layout (stable-id order) into the state's memory order.

        Without ``x_at_build`` the list is then rebuilt from the current positions (every pair still listed
        finds its springs again). With ``x_at_build`` [m] (stable-id order) and ``rebuilds``, the rows are taken
        as the list itself, exactly as it was: no rebuild, so the rebuild (and reordering) schedule goes on
        unchanged — what an exact resume needs. The walls and ``projectiles`` (listed from now on; their
        ``x_at_build`` is their build's) of a row are those holding a spring and, with ``x_at_build``, those within
        reach of it (:func:`~demwarp.core.history_rows.listed_others`).
        """
        if projectiles is not None:
            self.use_projectiles(projectiles)
        dev = self.device
        ids = state.grain_id.numpy()  # stable id at each memory index
        pj = self.projectiles
        if self.half:
            rows = {**rows, **rows_host.owned_rows(rows)}
        x_build = None if x_at_build is None else np.asarray(x_at_build, dtype=np.float64)[ids]
        held_t, held_r = (np.concatenate([rows.get(f"{who}_{name}", np.zeros((len(ids), count, 3)))[ids]
                                          for who, count in (("wall", self.wall_count), ("projectile", pj.count))],
                                         axis=1) for name in ("spring_t", "spring_r"))
        bodies = (pj.x_at_build.numpy(), pj.radius.numpy())
        listed = rows_host.listed_others(self.wall_list, bodies, x_build, state.radius.numpy(), self.skin, held_t,
                                         held_r)
        pairs = {name: rows[name][ids] for name in ("count", "partner", "spring_t", "spring_r")}
        pairs["partner"] = state.order()[pairs["partner"]]  # (current indices)
        index, count, springs = rows_host.rows_with_others(pairs, listed, held_t, held_r)
        k = index.shape[1]
        if self.compact:
            width = count.astype(np.int64) + self.row_slack
            starts = np.concatenate(([0], np.cumsum(width)))
            self._allocate_rows(int(width.max()) if width.size else self.row_slack, starts=starts,
                                slots=max(int(starts[-1] * COMPACT_GROWTH), 1))
        else:
            self._allocate_rows(k)
        self.nbr_index = self._device_rows(index, wp.int32)
        self.nbr_count = wp.array(count, dtype=wp.int32, device=dev)
        for name, value in springs.items():
            setattr(self, name, self._device_rows(value, self.vec3))
        if x_at_build is None:
            self.rebuild(state, overlapping_only=overlapping_only)
            return
        self.x_at_build = wp.array(np.asarray(x_at_build)[ids], dtype=self.vec3, device=dev)
        self.rebuilds = int(rebuilds)

    def arrays(self) -> dict:
        """The history arrays (and the build counter) by attribute name."""
        return {name: getattr(self, name) for name in
                ("nbr_start", "nbr_index", "nbr_count", "need", "spring_t", "spring_r", "x_at_build", "_rebuilds")}

    def per_grain_arrays(self) -> dict:
        """The history arrays of one entry per grain (and the build counter) by attribute name: what a restore
        point copies whole beside the packed rows (:class:`PackedHistory`)."""
        return {name: getattr(self, name) for name in ("nbr_count", "x_at_build", "_rebuilds")}

    def memory(self) -> dict:
        """Bytes of the device arrays held [B]: ``contacts`` (rows, springs, flags, the walls), ``scratch``
        (the rebuild's filled rows, the reordering's buffers) and ``cell_grid`` (a head per cell, a link per grain)."""

        def total(arrays):
            return int(sum(a.capacity for a in arrays if a is not None and a.capacity))
        return {"contacts": total([*self.arrays().values(), *self.wall_state.arrays(), self.flag, self._count_max, self._lengths]),
                "scratch": total([*self._scratch.values(), *self._between.values()]), "cell_grid": total([self.cell_head, self.cell_next])}

    def layout_arrays(self) -> list:
        """Every device array a step may touch (history, flags, the rebuild's scratch), for a captured block's
        key: a graph replays addresses."""
        return [*self.arrays().values(), self.flag, self._count_max, self._lengths, *self._scratch.values()]

    def kernel_list(self) -> list:
        """The kernels a step block may launch (loaded before a capture)."""
        return list(vars(self.kernels).values())
