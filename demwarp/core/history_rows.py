"""Contact history on the host: rows of partners and springs in stable-id order, as a full or a half list.

A row holds a grain's partners, sorted by stable id, with the pair's tangential spring ξ [m] and rolling history
M [N m] seen from that grain. A full list has every pair in both rows (the two views opposite); a half list has it
in its owner's row only (:func:`owner_is_first`). Checkpoints and trims move history in the full layout.
"""

from __future__ import annotations

import math

import numpy as np

#: initial slots per grain; rows of one width grow by this factor over the largest count when they overflow
MIN_CAPACITY = 8
GROWTH = 1.25
#: slots a compact row has beyond its count when it is laid out (before every block): room for the partners the
#: block's rebuilds add (a row that outgrows it sends the block back to its start, laid out for its true length)
ROW_SLACK = 2
#: a block a compact row outgrew gives every row this many more slots of slack, up to :data:`MAX_ROW_SLACK`: a run
#: whose rows gain partners fast (a projectile ploughing) finds its slack in a few reruns instead of rerunning
#: block after block (2 slots reran 4 of 8 blocks of 500 steps at 2·10⁴ grains; benchmarks/NOTES.md §31)
SLACK_STEP = 2
MAX_ROW_SLACK = 10


def capacity_for(longest: int) -> int:
    """Slots per row for a longest row of ``longest`` partners: :data:`GROWTH` times it, at least :data:`MIN_CAPACITY`."""
    return max(MIN_CAPACITY, int(math.ceil(longest * GROWTH)))


def split_others(count, partner, springs, wall_count, body_count=0):
    """Device-layout rows on the host (a row's grains, then its walls and projectiles: ``partner`` (N, K) stable ids,
    −1 − k for wall k, −1 − W − p for projectile p; ``count`` (N,); ``springs`` (N, K, 3) by name) as (pair rows,
    other rows): the rows of the grain pairs (``count``, ``partner``, ``spring_t``, ``spring_r``) and each (grain,
    wall)'s springs ``wall_spring_t``, ``wall_spring_r`` (N, W, 3) and each (grain, projectile)'s
    ``projectile_spring_t``, ``projectile_spring_r`` (N, P, 3), zero where the partner is not listed."""
    used = np.arange(partner.shape[1])[None, :] < count[:, None]  # (slots past a row's count: stale, written as 0)
    pairs, others = used & (partner >= 0), used & (partner < 0)
    rows = {"count": pairs.sum(axis=1).astype(np.int32), "partner": np.where(pairs, partner, 0)}
    other_rows = {}
    grain, slot = np.nonzero(others)
    for name, value in springs.items():
        rows[name] = np.where(pairs[:, :, None], value, 0)
        held = np.zeros((count.shape[0], wall_count + body_count, 3), dtype=value.dtype)
        held[grain, -1 - partner[grain, slot]] = value[grain, slot]
        other_rows["wall_" + name], other_rows["projectile_" + name] = held[:, :wall_count], held[:, wall_count:]
    return rows, other_rows


def listed_others(walls, bodies, x_at_build, radius, skin, held_t, held_r) -> np.ndarray:
    """(N, W + P) bool: the walls and projectiles a row lists, those holding a spring (``held_t``, ``held_r``
    (N, W + P, 3)) and, with ``x_at_build`` ((N, 3) [m]; None: none), those a build there lists: the ``walls`` within
    R_i + skin, and the ``bodies`` ((positions at their build (P, 3) [m], radii (P,) [m])) within R_i + R_p + skin;
    on the host in float64 with a margin (a partner listed in excess only costs a slot)."""
    held = np.any(held_t != 0, axis=2) | np.any(held_r != 0, axis=2)
    if x_at_build is None or not held.shape[1]:
        return held
    x = np.asarray(x_at_build, dtype=np.float64)
    cut = np.asarray(radius, dtype=np.float64) + skin
    slack = 1e-6 * cut + 1e-12
    near = [wall.distance(x) <= cut + slack for wall in walls]
    near += [np.linalg.norm(x - np.asarray(xb, dtype=np.float64), axis=1) <= (cut + float(rb)) * (1 + 1e-6) + 1e-12
             for xb, rb in zip(*bodies)]
    return held | np.stack(near, axis=1)


def rows_with_others(pairs, listed, held_t, held_r):
    """The inverse of :func:`split_others`: (index (N, K'), count (N,), springs by name (N, K', 3)) from the pair rows
    ``pairs`` (``count``, ``partner`` as indices, ``spring_t``, ``spring_r``) and the walls and projectiles each row
    lists (``listed`` (N, W + P) bool) with their springs ``held_t``, ``held_r`` (N, W + P, 3), placed after the row's
    grains in order (partner index −1 − m for column m)."""
    n, width = pairs["partner"].shape
    count = (pairs["count"].astype(np.int64) + listed.sum(axis=1)).astype(np.int32)
    k = max(width, int(count.max()) if n else 0, 1)
    is_pair = np.arange(width)[None, :] < pairs["count"][:, None]
    index = np.zeros((n, k), dtype=np.int32)
    index[:, :width] = np.where(is_pair, pairs["partner"], 0)
    grain, m = np.nonzero(listed)  # (grain-major, in order)
    at = pairs["count"][grain] + (np.cumsum(listed, axis=1) - 1)[grain, m]
    index[grain, at] = -1 - m
    springs = {}
    for name, held in (("spring_t", held_t), ("spring_r", held_r)):
        springs[name] = np.zeros((n, k, 3), dtype=pairs[name].dtype)
        springs[name][:, :width] = np.where(is_pair[:, :, None], pairs[name], 0)
        springs[name][grain, at] = held[grain, m]
    return index, count, springs


def owner_is_first(id_a, id_b):
    """Whether a half list keeps the pair (id_a, id_b) in id_a's row (the host mirror of ``owns`` in
    :mod:`demwarp.kernels.cells`): the smaller id's row when the sum is even, the larger's when odd."""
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
