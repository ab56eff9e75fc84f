"""Contact history on the host: rows of partners and springs in stable-id order, as a full or a half list.

A row holds a grain's partners, sorted by stable id, with the pair's tangential spring ξ [m] and rolling history
M [N m] seen from that grain. A full list has every pair in both rows (the two views opposite); a half list has it
in its owner's row only (:func:`owner_is_first`). Checkpoints and trims move history in the full layout.
"""

from __future__ import annotations

import math

import numpy as np

from demwarp.kernels.forces import HELD_BITS

#: initial slots per grain; rows of one width grow by this factor over the largest count when they overflow
MIN_CAPACITY = 8
GROWTH = 1.25
#: slots a compact row has beyond its count when it is laid out (before every block): room for the partners the
#: block's rebuilds add (a row that outgrows it sends the block back to its start, laid out for its true length)
ROW_SLACK = 2


def capacity_for(longest: int) -> int:
    """Slots per row for a longest row of ``longest`` partners: :data:`GROWTH` times it, at least :data:`MIN_CAPACITY`."""
    return max(MIN_CAPACITY, int(math.ceil(longest * GROWTH)))


def held_mask(spring_t, spring_r) -> np.ndarray:
    """The ``wall_held`` mask of (N, W, 3) wall springs: bit k of grain i set where either spring of wall k is
    non-zero (walls from ``HELD_BITS`` on are read whatever the mask)."""
    tracked = min(spring_t.shape[1], int(HELD_BITS))
    nonzero = (np.any(spring_t != 0, axis=2) | np.any(spring_r != 0, axis=2))[:, :tracked]
    return (nonzero.astype(np.int64) << np.arange(tracked, dtype=np.int64)).sum(axis=1).astype(np.int32)


def owner_is_first(id_a, id_b):
    """Whether a half list keeps the pair (id_a, id_b) in id_a's row (the host mirror of ``owns`` in
    :mod:`demwarp.kernels.grid`): the smaller id's row when the sum is even, the larger's when odd."""
    id_a, id_b = np.asarray(id_a), np.asarray(id_b)
    return np.where((id_a + id_b) % 2 == 0, id_a < id_b, id_a > id_b)


def _rows_from_pairs(n, owner, partner, springs, width=None):
    """Rows (stable-id order, each sorted by partner id) from flat pair entries (owner, partner, springs)."""
    order = np.lexsort((partner, owner))
    owner, partner = owner[order], partner[order]
    count = np.bincount(owner, minlength=n).astype(np.int32)
    start = np.concatenate(([0], np.cumsum(count)[:-1]))
    slot = np.arange(len(owner)) - start[owner]
    width = max(int(count.max()) if n else 0, 1) if width is None else width
    out = {"count": count, "partner": np.zeros((n, width), dtype=np.int32)}
    out["partner"][owner, slot] = partner
    for name, value in springs.items():
        out[name] = np.zeros((n, width, 3), dtype=value.dtype)
        out[name][owner, slot] = value[order]
    return out


def _pair_entries(rows):
    """The used slots of history rows as flat arrays: owner id, partner id and the springs by name."""
    count, partner = rows["count"], rows["partner"]
    used = np.arange(partner.shape[1])[None, :] < count[:, None]
    owner = np.nonzero(used)[0]
    return owner, partner[used].astype(np.int64), {name: rows[name][used] for name in ("spring_t", "spring_r")}


def mirrored_rows(rows):
    """A half list's history rows as a full list: every pair also in its partner's row, with opposite springs
    (docs/physics.md §7.2)."""
    n = rows["count"].shape[0]
    owner, partner, springs = _pair_entries(rows)
    both = {name: np.concatenate((v, -v)) for name, v in springs.items()}
    return _rows_from_pairs(n, np.concatenate((owner, partner)), np.concatenate((partner, owner)), both)


def owned_rows(rows):
    """Full-list history rows cut to a half list's: each pair kept in its owner's row only (``owner_is_first``),
    the rows as wide as :func:`capacity_for` the longest."""
    n = rows["count"].shape[0]
    owner, partner, springs = _pair_entries(rows)
    mine = owner_is_first(owner, partner)
    width = capacity_for(int(np.bincount(owner[mine], minlength=n).max()) if n else 0)
    return _rows_from_pairs(n, owner[mine], partner[mine], {name: v[mine] for name, v in springs.items()}, width)


def drop_grains(rows: dict, keep) -> dict:
    """History rows (full layout) of the grains flagged in ``keep`` ((N,) bool): partners renumbered to the
    survivors' ranks and removed partners dropped (each row's valid slots compacted to the front in their order,
    so rows stay sorted by partner id)."""
    keep = np.asarray(keep, dtype=bool)
    new_id = np.full(keep.size, -1, dtype=np.int64)
    new_id[keep] = np.arange(int(keep.sum()))
    rows = {k: v[keep] for k, v in rows.items()}
    slot = np.arange(rows["partner"].shape[1])[None, :]
    mapped = np.where(slot < rows["count"][:, None], new_id[np.maximum(rows["partner"], 0)], -1)
    valid = mapped >= 0
    front = np.argsort(~valid, axis=1, kind="stable")
    kept = np.take_along_axis(valid, front, 1)
    rows["count"] = valid.sum(axis=1)
    rows["partner"] = np.where(kept, np.take_along_axis(mapped, front, 1), 0)
    for name in ("spring_t", "spring_r"):
        rows[name] = np.where(kept[:, :, None], np.take_along_axis(rows[name], front[:, :, None], 1), 0.0)
    return rows
