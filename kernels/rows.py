"""Where a neighbour row lives (docs/design.md §4): slot k of grain i's row is ``start[i] + k * slot_stride`` of the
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
    # outputs
    width: wp.array(dtype=wp.int32),
    longest: wp.array(dtype=wp.int32),
):
    """width[i] = max(count[i], need[i]) + ``slack`` slots for each row; longest[0] gets the widest. ``need``
    holds the true length of a row a build had to cut (0 else)."""
    i = wp.tid()
    m = wp.max(count[i], need[i]) + slack
    width[i] = m
    wp.atomic_max(longest, 0, m)


@wp.kernel(module="unique", enable_backward=False)
def compact_total(
    width: wp.array(dtype=wp.int32),
    grains: int,
    # outputs
    start: wp.array(dtype=wp.int32),
    lengths: wp.array(dtype=wp.int32),
):
    """start[grains] and lengths[1]: the slots of every row together, after the exclusive scan of the ``grains``
    widths into start (one thread; lengths[0] holds the widest row)."""
    total = start[grains - 1] + width[grains - 1]
    start[grains] = total
    lengths[1] = total

