"""Where a neighbour row lives (docs/design.md §5): slot k of grain i's row is ``start[i] + k * slot_stride`` of the
row arrays (partner index, springs), for every ``solver.slot_layout``:

- ``row``: rows of K slots side by side, start[i] = i K, stride 1;
- ``column``: slot k of every grain side by side, start[i] = i, stride N (a GPU warp reads a stretch per slot);
- ``compact``: rows of their own width one after another, stride 1, start an exclusive scan of the widths (each
  row's count at the last lay-out plus a slack; no slot is kept for a partner few rows have).

A list of one width passes its K as ``capacity``; compact rows pass 0 and a row's width is start[i+1] − start[i].
"""

import warp as wp


@wp.func
def row_slots(start: wp.array(dtype=wp.int32), i: int, capacity: int) -> int:
    """The slots of row i: ``capacity`` for rows of one width, start[i+1] − start[i] for compact rows (capacity 0)."""
    if capacity > 0:
        return capacity
    return start[i + 1] - start[i]


@wp.kernel(module="unique", enable_backward=False)
def compact_widths(
    count: wp.array(dtype=wp.int32),
    need: wp.array(dtype=wp.int32),
    slack: int,
    grains: int,
    # outputs
    width: wp.array(dtype=wp.int32),
    longest: wp.array(dtype=wp.int32),
):
    """width[i] = max(count[i], need[i]) + ``slack`` slots for each of the ``grains`` rows, 0 past them (launched
    over grains + 1, so that the exclusive scan's last entry is the total); longest[0] gets the widest. ``need``
    holds the true length of a row a build had to cut (0 else)."""
    i = wp.tid()
    if i >= grains:
        width[i] = 0
        return
    m = wp.max(count[i], need[i]) + slack
    width[i] = m
    wp.atomic_max(longest, 0, m)


@wp.kernel(module="unique", enable_backward=False)
def compact_total(
    start: wp.array(dtype=wp.int32),
    grains: int,
    # outputs
    lengths: wp.array(dtype=wp.int32),
):
    """lengths[1] = start[grains], the slots of every row together (one thread; lengths[0] holds the widest row)."""
    lengths[1] = start[grains]


@wp.kernel(module="unique", enable_backward=False)
def compact_widths_back(
    start: wp.array(dtype=wp.int32),
    count: wp.array(dtype=wp.int32),
    slack: int,
    grains: int,
    # outputs
    need: wp.array(dtype=wp.int32),
):
    """need[i] back from the starts scanned over the widths it held (the lay-out scans ``need`` itself into the
    starts): the row's width less the slack where that is more than its count, else 0."""
    i = wp.tid()
    if i >= grains:
        need[i] = 0
        return
    m = start[i + 1] - start[i] - slack
    if m > count[i]:
        need[i] = m
    else:
        need[i] = 0
