"""What the solver's neighbour-list keys mean on a device: the linked-cell grid's size, a half or a full list
(``solver.pair_list``), the slot layout (``solver.slot_layout``), the force kernels (``solver.body_contacts``;
docs/design.md §4)."""

from __future__ import annotations

import math

import warp as wp

#: grid cells at most: max(MIN_GRID_CELLS, GRID_CELLS_PER_GRAIN × grains) (the grid wraps, so this bounds its
#: memory, 4 B a cell, not the domain); a domain of no more than 128³ cells gets all of them
MIN_GRID_CELLS = 128**3
GRID_CELLS_PER_GRAIN = 2


def grid_dims(extent, cell: float, grain_count: int) -> list:
    """Cells per axis of the linked-cell grid for a domain of ``extent`` [m] and cells of ``cell`` [m].

    The domain's own cells, unless there are more than max(:data:`MIN_GRID_CELLS`, :data:`GRID_CELLS_PER_GRAIN` ×
    ``grain_count``): then every axis shrinks by one factor and the grid wraps (a sparse domain, e.g. a tall
    cloud settling, whose far cells share a list). A wide bed keeps a cell per cell width, so the cells' lists stay
    as short at 4·10⁷ grains as at 10⁴ (the cap of 128 cells per axis before folded the benchmark's bed one tile
    deep, 1037 cells wide at 4·10⁷ grains, 66 cells into each: the rebuild was 81 % of a step on an H100)."""
    dims = [max(1, math.ceil(float(e) / cell)) for e in extent]
    cap = max(MIN_GRID_CELLS, GRID_CELLS_PER_GRAIN * int(grain_count))
    total = math.prod(dims)
    if total > cap:
        shrink = (cap / total) ** (1.0 / 3.0)
        need = dims
        dims = [max(1, int(d * shrink)) for d in need]
        grown = True
        while grown:  # (the truncation left room: give it to the axes folded most)
            grown = False
            for k in sorted(range(3), key=lambda k: dims[k] / need[k]):
                if dims[k] < need[k] and math.prod(dims) // dims[k] * (dims[k] + 1) <= cap:
                    dims[k] += 1
                    grown = True
                    break
    return dims


def half_list(pair_list: str) -> bool:
    """Whether ``solver.pair_list`` (``full``, ``half`` or ``auto``) means a half list.

    ``auto``: half on every device, measured fastest on both: each pair once, half the work of a full list on one
    CPU core, and on an H100 2.4 times the speed of the best full-list case at 10^6 grains (benchmarks/NOTES.md
    §11). A full list (gather sums, no atomics) keeps a GPU run's sums independent of the order in which
    threads run, so the same run repeats bit for bit; a half list's atomic reactions do not.
    """
    return pair_list in ("auto", "half")


def resolved_layout(slot_layout: str, device) -> str:
    """What ``solver.slot_layout`` (``row``, ``column``, ``compact`` or ``auto``) means on ``device``.

    Row slots (slot k of grain i at ``i*K + k``) keep a grain's row in one stretch of memory: what one CPU
    thread walking its row wants. Column slots (at ``k*N + i``) put slot k of consecutive grains side by side,
    so the 32 threads of a GPU warp read one contiguous stretch at each step of their rows (coalesced; the
    layout LAMMPS-KOKKOS gives its neighbour lists on GPUs). Compact rows are as wide as each grain's own row
    (its count plus :data:`~demwarp.core.history_rows.ROW_SLACK`, laid out anew before every block) instead of the
    widest row's K × 1.25: about 7 slots per grain instead of 15 in a settled bed (the layout for the largest
    beds). ``auto``: row on the CPU, column on CUDA. The layout changes addresses only: the sums and the results are
    the same bit for bit (see :mod:`demwarp.kernels.rows`).
    """
    if slot_layout == "auto":
        return "column" if wp.get_device(device).is_cuda else "row"
    return slot_layout


def bodies_apart(body_contacts: str, device) -> bool:
    """Whether ``solver.body_contacts`` (``inline``, ``apart`` or ``auto``) puts the walls' and projectiles'
    contacts in a kernel of their own, after the pairs' (:func:`demwarp.kernels.forces.make_body_force_kernel`).

    Few grains touch a wall or the projectile, but inline their code costs every thread of the force kernel on
    CUDA: the values it keeps across the pair loop make the sm_90 stack frame 184-208 B, against 24-32 B for the
    pairs alone (``python benchmarks/cuda_frames.py``). Apart, it costs a second launch and a pass over every row's
    last slot. The sums are the same: bit for bit with a full list, in the last bits with a half list, whose atomic
    reactions then come before the walls' instead of after. ``auto``: apart on CUDA (10⁶ grains of the study's bed,
    mixed, an NVIDIA H200: 0.576 ms per step against 0.737 inline, 2026-12-24), inline on the CPU (where apart costs
    1.0-1.2 %; benchmarks/NOTES.md §33-34).
    """
    if body_contacts == "auto":
        return wp.get_device(device).is_cuda
    return body_contacts == "apart"
