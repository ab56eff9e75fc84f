"""The packed copy of the contact history (restore points, reorderings): only the used slots (grains' and walls') are
kept, and they come back exactly, in place, into rows laid out anew, or in a new order."""

import numpy as np
import pytest

from demwarp.core.packed_history import PackedHistory

HISTORY = ("count", "partner", "spring_t", "spring_r", "wall_spring_t", "wall_spring_r")


def _bed(bed_simulation, random_bed, tmp_path, device, pair_list, slot_layout, steps=300):
    """343 grains shaken in a box a little wider than the cloud, so that they touch each other and the walls."""
    g = random_bed(343, d_min=1.0e-3, d_max=1.4e-3, spacing=1.0, speed=0.5)
    sim = bed_simulation(tmp_path, g, device, precision="float32",
                         container="{shape: box, size: [0.011, 0.011], material: steel}",
                         extra=[f"solver.pair_list={pair_list}", f"solver.slot_layout={slot_layout}"])
    sim.solver.setup()
    sim.solver.advance(steps)
    return sim


def _assert_same_history(a, b):
    """The same history, whatever the rows' widths (compact rows are as wide as the widest row's lay-out): the
    slots past the narrower one's width are empty."""
    width = min(a["partner"].shape[1], b["partner"].shape[1])
    for name in HISTORY:
        x, y = a[name], b[name]
        if name in ("partner", "spring_t", "spring_r"):
            assert not x[:, width:].any() and not y[:, width:].any(), name
            x, y = x[:, :width], y[:, :width]
        assert np.array_equal(x, y), name


@pytest.mark.parametrize("slot_layout", ["row", "column", "compact"])
@pytest.mark.parametrize("pair_list", ["full", "half"])
def test_a_packed_copy_gives_the_history_back_exactly(bed_simulation, random_bed, tmp_path, device, pair_list,
                                                       slot_layout):
    sim = _bed(bed_simulation, random_bed, tmp_path, device, pair_list, slot_layout)
    c, st = sim.contacts, sim.state
    before = c.history_rows(st)
    count = c.nbr_count.numpy()
    # the bed exercises what the copy must keep: listed pairs with springs, and walls holding springs
    assert np.abs(before["spring_t"]).max() > 0 and np.abs(before["wall_spring_t"]).max() > 0
    assert (c.partner_ids(st) < 0).any()  # (walls listed in the rows)
    assert 0 < count.sum() < 0.8 * count.size * c.capacity  # rows with empty slots, which the copy leaves out
    copy = PackedHistory().pack(c)
    assert copy["entries"] == count.sum()
    used = np.arange(c.capacity)[None, :] < count[:, None]
    t, r = (c.host_rows(a) for a in (c.spring_t, c.spring_r))
    assert copy["springs"] == (used & ((t != 0).any(axis=2) | (r != 0).any(axis=2))).sum() < count.sum()
    # spoil every live slot, then unpack
    for name in ("spring_t", "spring_r"):
        getattr(c, name).fill_(1.0)
    c.nbr_index.fill_(0)
    PackedHistory.unpack(copy, c)
    _assert_same_history(before, c.history_rows(st))


@pytest.mark.parametrize("slot_layout", ["column", "compact"])
@pytest.mark.parametrize("pair_list", ["full", "half"])
def test_rows_laid_out_anew_keep_the_history(bed_simulation, random_bed, tmp_path, device, pair_list, slot_layout):
    """A packed copy gives its history back into rows laid out anew: 7 slots wider, or compact rows where some must
    hold far more than their count (a build cut them) and the arrays outgrow their allocation."""
    sim = _bed(bed_simulation, random_bed, tmp_path, device, pair_list, slot_layout)
    c, st = sim.contacts, sim.state
    before, capacity, slots = c.history_rows(st), c.capacity, c.slots
    copy = PackedHistory().pack(c)
    if c.compact:
        need = np.zeros(st.grain_count + 1, np.int32)
        need[::3] = capacity + 40
        c.need.assign(need)
        c.lay_out(copy)
        width = np.diff(c.nbr_start.numpy())
        assert (width[::3] == capacity + 40 + c.row_slack).all() and c.slots > slots
        assert np.array_equal(c.need.numpy(), need)  # (kept for a rerun's lay-out until a block runs through)
        c.end_block()
        assert not c.need.numpy().any()
        assert (width >= c.nbr_count.numpy() + c.row_slack).all()
    else:
        c.lay_out(copy, capacity=capacity + 7)
        assert c.capacity == capacity + 7 and c.slots == st.grain_count * (capacity + 7)
    _assert_same_history(before, c.history_rows(st))


@pytest.mark.parametrize("slot_layout", ["row", "column", "compact"])
@pytest.mark.parametrize("pair_list", ["full", "half"])
def test_a_reordering_moves_the_history_with_the_grains(bed_simulation, random_bed, tmp_path, device, pair_list,
                                                        slot_layout):
    """The rows go through a packed copy in a reordering: by stable id, every pair keeps its springs and every
    grain its wall springs, while the memory order changes."""
    sim = _bed(bed_simulation, random_bed, tmp_path, device, pair_list, slot_layout)
    c, st = sim.contacts, sim.state
    before, ids = c.history_rows(st), st.grain_id.numpy().copy()
    sim.solver.reorder(rebuild=False)
    assert not np.array_equal(ids, st.grain_id.numpy())
    _assert_same_history(before, c.history_rows(st))
