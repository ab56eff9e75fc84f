"""Neighbour search and contact history: brute-force equality, rebuild and reordering invariance (docs/physics.md
§7, docs/design.md §4)."""

import numpy as np
import pytest


def _pairs_from_list(sim):
    """The listed pairs (stable ids); a half list's are checked to sit in their owner's row and mirrored."""
    from demwarp.core.history_rows import owner_is_first

    c, st = sim.contacts, sim.state
    ids = st.grain_id.numpy()
    counts = c.nbr_count.numpy()
    partner = c.partner_ids(st)
    pairs = set()
    for i in range(st.grain_count):
        row = partner[i, : counts[i]]
        assert np.all(np.diff(row) > 0), "rows must be sorted by stable id"
        if c.half:
            assert np.all(owner_is_first(ids[i], row)), "a half list keeps a pair in its owner's row only"
            pairs.update((int(b), int(a)) for a, b in ((ids[i], j) for j in row))
        pairs.update((int(ids[i]), int(j)) for j in row)
    return pairs


def _pairs_brute_force(grains, skin):
    x, r = grains.position, grains.radius
    d = np.linalg.norm(x[:, None, :] - x[None, :, :], axis=-1)
    cut = r[:, None] + r[None, :] + skin
    i, j = np.nonzero((d <= cut) & ~np.eye(len(r), dtype=bool))
    return set(zip(i.tolist(), j.tolist()))


@pytest.mark.parametrize("pair_list", ["full", "half"])
@pytest.mark.parametrize("d_min,d_max", [(0.6e-3, 1.4e-3), (0.2e-3, 3.0e-3)])
def test_neighbor_list_equals_brute_force(bed_simulation, random_bed, device, tmp_path, d_min, d_max, pair_list):
    """The list holds exactly the pairs with |x_i − x_j| ≤ R_i + R_j + skin, in both rows (full) or in the owner's
    row only (half), for polydisperse sets."""
    g = random_bed(300, d_min=d_min, d_max=d_max, spacing=0.8)  # dense: many candidates, some overlaps
    sim = bed_simulation(tmp_path, g, device, gravity=0.0, extra=[f"solver.pair_list={pair_list}"])
    sim.contacts.rebuild(sim.state)
    assert sim.contacts.half == (pair_list == "half")
    expected = _pairs_brute_force(g, sim.model.skin)
    assert len(expected) > 300
    assert _pairs_from_list(sim) == expected
    builds = sim.contacts.rebuilds
    sim.solver.reorder(rebuild=False)  # a reordering renumbers the rows' partner indices: the list stays valid
    assert sim.contacts.rebuilds == builds
    assert not np.array_equal(sim.state.grain_id.numpy(), np.arange(300))  # really reordered
    assert _pairs_from_list(sim) == expected
    if pair_list == "half":  # about half the neighbours in every row, whatever the numbering
        counts = sim.contacts.nbr_count.numpy()
        assert counts.sum() * 2 == len(expected)
        assert counts.max() < 0.75 * np.bincount([a for a, _ in expected]).max()
    sim.solver.reorder()
    assert _pairs_from_list(sim) == expected


@pytest.mark.parametrize("cells", [8, 150])
@pytest.mark.parametrize("pair_list", ["full", "half"])
def test_a_wrapping_grid_lists_the_same_pairs(bed_simulation, random_bed, device, tmp_path, monkeypatch, cells,
                                              pair_list):
    """A grid of fewer cells than the domain (capped at ``cells``) folds far cells into one list; the list still
    equals the brute force's, with the walk's skipping (150 cells: every axis ≥ 3) and without (8: axes of 1-4)."""
    monkeypatch.setattr("demwarp.core.list_settings.MIN_GRID_CELLS", cells)
    monkeypatch.setattr("demwarp.core.list_settings.GRID_CELLS_PER_GRAIN", 0)
    g = random_bed(300, d_min=0.6e-3, d_max=1.4e-3, spacing=0.8)
    sim = bed_simulation(tmp_path, g, device, gravity=0.0, extra=[f"solver.pair_list={pair_list}"])
    c = sim.contacts
    assert np.prod(c.dims) <= cells and (min(c.dims) >= 3) == (cells == 150)
    assert any(np.ptp(g.position, axis=0) > np.array(c.dims) * c.cell)  # the grains span more cells: it wraps
    c.rebuild(sim.state)
    assert _pairs_from_list(sim) == _pairs_brute_force(g, sim.model.skin)


def test_grid_cells_follow_the_domain_up_to_a_cap_per_grain():
    """Every cell of the domain up to max(128³, 2 N) cells, whatever one axis's length (a wide bed one tile deep
    keeps one cell per cell width); beyond that every axis shrinks by one factor."""
    from demwarp.core.list_settings import MIN_GRID_CELLS, grid_dims

    cell = 1.7e-3
    assert grid_dims([1037 * cell, 1037 * cell, 9.5 * cell], cell, 40_000_000) == [1037, 1037, 10]
    assert grid_dims([127.5 * cell, 127.5 * cell, 127.5 * cell], cell, 10) == [128, 128, 128]
    assert grid_dims([300 * cell, 5 * cell, 5 * cell], cell, 10) == [300, 5, 5]
    sparse = grid_dims([1000 * cell, 1000 * cell, 4000 * cell], cell, 1000)
    assert MIN_GRID_CELLS * 0.99 < np.prod(sparse) <= MIN_GRID_CELLS
    assert abs(sparse[0] - sparse[1]) <= 1 and abs(sparse[2] / sparse[0] - 4) < 0.05
    many = grid_dims([1000 * cell, 1000 * cell, 4000 * cell], cell, 10_000_000)
    assert np.prod(many) <= 2 * 10_000_000 < np.prod(many) * 1.01


@pytest.mark.parametrize("precision", ["float32", "float64"])
def test_pairs_just_inside_the_cutoff_are_listed(bed_simulation, device, tmp_path, precision):
    """Pairs set at 0.99999 of their listing distance R_i + R_j + skin in random directions, the largest grains
    among them, across the cells' faces, edges and corners: the neighbour walk skips only cells no partner can
    be in, so every such pair is listed (and nothing else than the brute force's pairs)."""
    from demwarp.core.grains import GrainSet

    rng = np.random.default_rng(3)
    n_pairs, r_max = 400, 0.7e-3
    skin = 0.35e-3  # the bed scene's solver.skin (checked below)
    r_a = np.full(n_pairs, r_max)
    r_b = rng.uniform(0.3e-3, r_max, n_pairs)
    a = np.column_stack([rng.uniform(-8e-3, 8e-3, (n_pairs, 2)), rng.uniform(1e-3, 17e-3, n_pairs)])
    u = rng.normal(size=(n_pairs, 3))
    u /= np.linalg.norm(u, axis=1)[:, None]
    b = a + u * ((r_a + r_b + skin) * (1.0 - 1e-5))[:, None]
    x, r = np.concatenate([a, b]), np.concatenate([r_a, r_b])
    n = len(r)
    g = GrainSet(x, r, np.zeros(n, dtype=np.int32), np.zeros((n, 3)), np.zeros((n, 3)))
    sim = bed_simulation(tmp_path, g, device, precision=precision, gravity=0.0, container="{shape: none}",
                         extra=["solver.pair_list=full"])  # (some pairs reach below z = 0: no floor here)
    assert sim.model.skin == pytest.approx(skin)
    assert min(sim.contacts.dims) >= 3  # every axis walks three cells: the skipping is in play
    sim.contacts.rebuild(sim.state)
    expected = _pairs_brute_force(g, skin)
    assert {(k, k + n_pairs) for k in range(n_pairs)} <= expected
    assert _pairs_from_list(sim) == expected


def _final_positions(sim):
    return sim.state.to_host(("x", "v", "w"))


@pytest.mark.parametrize("pair_list,precision", [("full", "float64"), ("half", "float64"), ("full", "mixed")])
def test_rebuilds_and_reordering_do_not_change_the_trajectory(bed_simulation, random_bed, device, tmp_path, pair_list,
                                                              precision):
    """Forced rebuilds and reorderings every 7 steps give the same trajectory as a plain run: bit-identical with a
    full list (gather sums in partner-id order); with a half list the partners' reactions add up in memory order,
    so a reordering changes the last bits only. In the mixed precision the positions' residuals move with their
    grains (else the full list's runs would part)."""
    g = random_bed(216, d_min=1.2e-3, spacing=1.0, speed=0.5)
    extra = [f"solver.pair_list={pair_list}"]
    plain = bed_simulation(tmp_path, g, device, extra=extra, precision=precision)
    plain.solver.advance(700)
    shuffled = bed_simulation(tmp_path, g, device, extra=extra, precision=precision)
    shuffled.solver.setup()
    for _ in range(100):
        shuffled.solver.advance(7)
        shuffled.solver.reorder()
    a, b = _final_positions(plain), _final_positions(shuffled)
    assert plain.solver.observables().contacts > 5  # the springs were exercised
    assert plain.contacts.rebuilds > 3
    assert not np.array_equal(shuffled.state.grain_id.numpy(), np.arange(216))  # really reordered
    for k in ("x", "v", "w"):
        if pair_list == "full":
            assert np.array_equal(a[k], b[k]), k
        else:
            scale = np.abs(a[k]).max()
            np.testing.assert_allclose(b[k], a[k], rtol=0, atol=1e-9 * scale, err_msg=k)


@pytest.mark.parametrize("keep_last_good", [True, False])
def test_no_spring_sized_scratch_stays_allocated(bed_simulation, random_bed, device, tmp_path, keep_last_good):
    """After rebuilds and reorderings the list holds no scratch the size of a spring array (the rebuild carries the
    springs in place, a reordering moves the rows through a packed copy), and the memory census adds up: the rows
    and springs take 28 B per slot (index and two vec3 springs, float32), the restore point (and the reorderings'
    packed copy) 28 B per listed pair, never a copy of the full rows."""
    import warp as wp

    g = random_bed(216, d_min=1.2e-3, spacing=1.0, speed=0.5)
    sim = bed_simulation(tmp_path, g, device, precision="float32", extra=["solver.pair_list=full"])
    sim.solver.keep_last_good = keep_last_good
    sim.solver.setup()
    for _ in range(6):
        sim.solver.advance(7)
        sim.solver.reorder()
    sim.solver.advance(7)
    c, n = sim.contacts, sim.state.grain_count
    assert c.rebuilds > 6
    spring_rows = n * c.capacity
    scratch = [*c._scratch.values(), *c._between.values()]  # (the step's and the reorderings')
    assert not [b for b in scratch if b.dtype == c.vec3 and b.shape[0] >= spring_rows]
    census = sim.device_memory()
    assert census["total"] == sum(v for k, v in census.items() if k not in ("total", "device_pool"))
    assert census["contacts"] >= 28 * spring_rows
    assert census["scratch"] == sum(b.capacity for b in scratch)
    listed = int(c.nbr_count.numpy().sum())
    assert listed < 0.8 * spring_rows  # (rows with room to spare: a packed copy is smaller)
    packed = sum(b.capacity for b in sim.solver.restore_points.history.arrays())
    t, r = (c.host_rows(a) for a in (c.spring_t, c.spring_r))
    used = np.arange(c.capacity)[None, :] < c.nbr_count.numpy()[:, None]
    held = int((used & ((t != 0).any(axis=2) | (r != 0).any(axis=2))).sum())
    assert held < 0.8 * listed  # (listed pairs apart: their zero springs are not packed)
    assert 4 * listed <= packed < 4 * listed + 24 * held + 8 * n + 28 * 0.25 * listed
    moving = sum(getattr(sim.state, name).capacity for name in sim.state.moving)
    assert (census["restore_point"] - packed >= moving) == keep_last_good  # the state's copy beside it
    assert wp.get_device(device).is_cuda == ("device_pool" in census)


def test_half_and_full_lists_give_the_same_dynamics(bed_simulation, random_bed, device, tmp_path):
    """The half list evaluates each pair once and adds its reaction to the partner: the same forces as the full
    list's two views (to rounding), the same trajectory over a collapsing, frictional bed with walls."""
    g = random_bed(216, d_min=1.2e-3, spacing=1.0, speed=0.5)
    runs = {}
    for mode in ("full", "half"):
        sim = bed_simulation(tmp_path, g, device, extra=[f"solver.pair_list={mode}"])
        sim.solver.advance(500)
        runs[mode] = sim
    assert runs["half"].contacts.half and not runs["full"].contacts.half
    a, b = (runs[m].state.to_host(("x", "v", "w")) for m in ("full", "half"))
    assert runs["full"].solver.observables().contacts == runs["half"].solver.observables().contacts > 20
    for k in ("x", "v", "w"):
        scale = np.abs(a[k]).max()
        np.testing.assert_allclose(b[k], a[k], rtol=0, atol=1e-9 * scale, err_msg=k)
    # and the history: the half list's rows, mirrored, are the full list's
    ha, hb = runs["full"].contacts.history_rows(runs["full"].state), runs["half"].contacts.history_rows(
        runs["half"].state)
    assert np.array_equal(ha["count"], hb["count"])
    k = min(ha["partner"].shape[1], hb["partner"].shape[1])
    assert np.array_equal(ha["partner"][:, :k], hb["partner"][:, :k])
    assert np.abs(ha["spring_t"]).max() > 0
    np.testing.assert_allclose(hb["spring_t"][:, :k], ha["spring_t"][:, :k], rtol=0,
                               atol=1e-9 * np.abs(ha["spring_t"]).max())


def test_half_rows_mirror_and_cut_exactly():
    """Host conversions of history rows: a half list mirrored into a full one holds every pair twice with exactly
    opposite springs, and cut back to its owners it is the half list again, bit for bit."""
    from demwarp.core.history_rows import mirrored_rows, owned_rows, owner_is_first

    rng = np.random.default_rng(3)
    n = 40
    pairs = {(int(a), int(b)) for a, b in rng.integers(0, n, (150, 2)) if a != b}
    owned = sorted({(a, b) if owner_is_first(a, b) else (b, a) for a, b in pairs})
    width = 12
    half = {"count": np.zeros(n, np.int32), "partner": np.zeros((n, width), np.int32),
            "spring_t": np.zeros((n, width, 3)), "spring_r": np.zeros((n, width, 3))}
    for a, b in owned:
        k = half["count"][a]
        half["partner"][a, k] = b
        half["spring_t"][a, k] = rng.normal(size=3)
        half["spring_r"][a, k] = rng.normal(size=3)
        half["count"][a] += 1
    full = mirrored_rows(half)
    assert full["count"].sum() == 2 * len(owned)
    for i in range(n):
        row = full["partner"][i, : full["count"][i]]
        assert np.all(np.diff(row) > 0)
        for k, j in enumerate(row):
            back = list(full["partner"][j, : full["count"][j]]).index(i)
            assert np.array_equal(full["spring_t"][j, back], -full["spring_t"][i, k])
    again = owned_rows(full)
    assert np.array_equal(again["count"], half["count"])
    for i in range(n):
        c = half["count"][i]
        assert np.array_equal(again["partner"][i, :c], half["partner"][i, :c])
        for name in ("spring_t", "spring_r"):
            assert np.array_equal(again[name][i, :c], half[name][i, :c])


@pytest.mark.parametrize("layout", ["row", "column", "compact"])
def test_remap_carries_springs_in_place(device, layout):
    """The rebuild's in-place history remap against a dictionary: rows whose pairs move to earlier and to later
    slots at once (partners dropped and added on both sides of kept ones), every layout; kept pairs keep both
    springs exactly, new pairs start at zero, with keep-until-rebuild only overlapping pairs keep them."""
    import warp as wp
    from demwarp.kernels.grid import make_grid_kernels
    from demwarp.kernels.types import make_types

    rng = np.random.default_rng(7)
    n, width = 40, 12
    gid = rng.permutation(n).astype(np.int32)  # stable id of the grain at each index
    index_of = np.argsort(gid).astype(np.int32)
    old_rows, new_rows = [], []
    for i in range(n):
        ids = rng.choice(np.setdiff1d(np.arange(n), gid[i]), size=2 * width, replace=False)
        old = np.sort(rng.choice(ids, size=rng.integers(0, width + 1), replace=False))
        new = np.sort(rng.choice(ids, size=rng.integers(0, width + 1), replace=False))
        old_rows.append(old), new_rows.append(new)
    assert any(len(set(o) & set(nw)) > 1 and len(o) != len(nw) for o, nw in zip(old_rows, new_rows))

    if layout == "compact":  # rows as wide as the longer of the two, plus 0-2 slots (the rows' own widths)
        widths = [max(len(o), len(nw)) + int(rng.integers(0, 3)) for o, nw in zip(old_rows, new_rows)]
        start, stride = np.concatenate(([0], np.cumsum(widths))), 1
    else:
        start, stride = (np.arange(n + 1), n) if layout == "column" else (np.arange(n + 1) * width, 1)
    slots = int(start[-1]) if layout == "compact" else n * width

    def at(i, k):
        return start[i] + k * stride

    old_index = np.zeros(slots, np.int32)
    new_index = np.zeros(slots, np.int32)
    springs = rng.normal(size=(2, slots, 3)).astype(np.float32)
    for i in range(n):
        for k, p in enumerate(old_rows[i]):
            old_index[at(i, k)] = index_of[p]
        for k, p in enumerate(new_rows[i]):
            new_index[at(i, k)] = index_of[p]
    x = rng.uniform(0, 1, size=(n, 3)).astype(np.float32)
    radius = np.full(n, 0.25, np.float32)
    kernels = make_grid_kernels(wp.float32)
    no_bodies = make_types(wp.float32).Bodies()  # (no projectile: no partner index below −W = 0)
    no_bodies.count = 0
    for overlapping_only in (0, 1):
        arrays = [wp.array(a, dtype=wp.vec3, device=device) for a in springs]
        wp.launch(kernels.remap_history, dim=n,
                  inputs=[wp.array(old_index, device=device), wp.array([len(r) for r in old_rows], dtype=wp.int32,
                                                                      device=device),
                          wp.array(new_index, device=device), wp.array([len(r) for r in new_rows], dtype=wp.int32,
                                                                      device=device),
                          wp.array(start.astype(np.int32), device=device), stride, wp.array(gid, device=device), wp.array(x, dtype=wp.vec3, device=device),
                          wp.array(radius, device=device), overlapping_only, 0, no_bodies],
                  outputs=arrays, device=device)
        got = [a.numpy() for a in arrays]
        for i in range(n):
            before = {p: k for k, p in enumerate(old_rows[i])}
            for k, p in enumerate(new_rows[i]):
                touching = np.linalg.norm(x[i] - x[index_of[p]]) < 0.5
                keep = p in before and (not overlapping_only or touching)
                for s_got, s_old in zip(got, springs):
                    expected = s_old[at(i, before[p])] if keep else np.zeros(3, np.float32)
                    assert np.array_equal(s_got[at(i, k)], expected), (i, k, overlapping_only)


@pytest.mark.parametrize("pair_list", ["full", "half"])
def test_history_survives_rebuild_and_reorder(bed_simulation, random_bed, device, tmp_path, pair_list):
    """A pair's tangential and rolling springs are found again, by stable ids, after a rebuild and a reordering."""
    g = random_bed(125, spacing=1.0, speed=0.3)
    sim = bed_simulation(tmp_path, g, device, extra=[f"solver.pair_list={pair_list}"])
    sim.solver.advance(300)

    def springs():
        c, st = sim.contacts, sim.state
        ids = st.grain_id.numpy()
        counts = c.nbr_count.numpy()
        partner = c.partner_ids(st)
        st_t = c.host_rows(c.spring_t)
        st_r = c.host_rows(c.spring_r)
        out = {}
        for i in range(st.grain_count):
            for k in range(counts[i]):
                if np.any(st_t[i, k] != 0):
                    out[(int(ids[i]), int(partner[i, k]))] = (st_t[i, k].copy(), st_r[i, k].copy())
        return out

    before = springs()
    assert len(before) > 6
    sim.solver.reorder()
    after = springs()
    assert before.keys() == after.keys()
    for key, (t, r) in before.items():
        assert np.array_equal(after[key][0], t) and np.array_equal(after[key][1], r)
        if pair_list == "full":  # the partner's view is the opposite spring (docs/physics.md §7.2)
            back = after[(key[1], key[0])]
            np.testing.assert_allclose(back[0], -t, rtol=1e-9, atol=1e-18)
        else:  # one view per pair
            assert (key[1], key[0]) not in after


def test_rebuild_is_triggered_by_half_skin_displacement(bed_simulation, random_bed, device, tmp_path):
    """No rebuild while every grain moved less than skin/2; one as soon as a grain moved more."""
    g = random_bed(27, speed=0.0)
    sim = bed_simulation(tmp_path, g, device, gravity=0.0)
    sim.solver.setup()
    builds = sim.contacts.rebuilds
    sim.solver.advance(10)
    assert sim.contacts.rebuilds == builds
    x = sim.state.x.numpy()
    x[0, 0] += 0.51 * sim.model.skin
    sim.state.x.assign(x)
    sim.solver.advance(1)
    assert sim.contacts.rebuilds == builds + 1


def test_max_displacement_observable(bed_simulation, random_bed, device, tmp_path):
    """The max-displacement reduction reports the largest move since the last build."""
    g = random_bed(8, speed=0.0)
    sim = bed_simulation(tmp_path, g, device, gravity=0.0)
    sim.solver.setup()
    x = sim.state.x.numpy().copy()
    x[3, 1] += 0.2 * sim.model.skin
    sim.state.x.assign(x)
    assert sim.solver.observables().max_displacement == pytest.approx(0.2 * sim.model.skin, rel=1e-6)


@pytest.mark.parametrize("mode", ["zero_at_separation", "keep_until_rebuild"])
def test_pair_history_after_separation(build, scene, device, mode):
    """Default: a pair's spring is zeroed when it separates. keep_until_rebuild (LIGGGHTS' bookkeeping,
    docs/physics.md §7.2): the stale spring stays until the next rebuild, which drops it."""

    sc = scene("chung_test1_glass.yaml", "grains.inline.0.velocity=[10.0, 6.0, 0.0]", f"contact.pair_history={mode}",
               "solver.skin=0.02")
    sim = build(sc, device)
    sim.solver.advance(300)  # the spheres have met and parted (contact about 40 µs = 200 steps)
    x = sim.state.to_host(("x",))["x"]
    assert np.linalg.norm(x[0] - x[1]) > 0.02  # apart
    assert sim.contacts.rebuilds == 1  # no rebuild since the start (skin 20 mm)
    c = sim.contacts

    def spring():
        rows = c.history_rows(sim.state)  # (a full list's rows, whatever the list)
        assert rows["count"][0] == 1
        return np.abs(rows["spring_t"][0, 0]).max()

    if mode == "zero_at_separation":
        assert spring() == 0
    else:
        assert spring() > 0
    sim.solver.force_rebuild()
    assert spring() == 0


def test_walls_listed_within_reach_are_all_the_walls_that_act(bed_simulation, random_bed, device, tmp_path):
    """A row lists the walls within R_i + skin of its grain: grains hitting and leaving the box's walls follow the
    same trajectory, with the same wall springs, bit for bit, as a run whose skin lists every wall (and every pair) in
    every row. The full list sums in partner order and a wall listed apart adds nothing, so the skin changes no bit."""
    g = random_bed(343, speed=0.8, seed=3)
    box = "{shape: box, size: [0.011, 0.011], material: steel}"
    runs, listed, held = [], [], []
    for skin in (None, 0.012):  # (0.012 m: every wall and every grain within reach of every grain)
        extra = ["solver.pair_list=full"] + ([f"solver.skin={skin}"] if skin else [])
        sim = bed_simulation(tmp_path, g, device, precision="float32", container=box, extra=extra)
        s, c = sim.solver, sim.contacts
        s.setup()
        for step in range(30):
            s.advance(20)
            partner = c.partner_ids(sim.state)
            walls = [(partner == -1 - k).any(axis=1) for k in range(c.wall_count)]
            listed.append((skin, np.array(walls)))
            if skin is None:
                held.append(np.abs(c.history_rows(sim.state)["wall_spring_t"]).sum(axis=2).max(axis=0) > 0)
        runs.append({"x": sim.state.x.numpy()[sim.state.order()], "w": sim.state.w.numpy()[sim.state.order()],
                     **{k: v for k, v in c.history_rows(sim.state).items() if k.startswith("wall_")}})
    near = np.array([w for skin, w in listed if skin is None])  # (samples, walls, grains)
    assert not near.all(), "the default skin lists only the walls near a grain"
    assert near[:, 0].any() and near[:, 1:].any(), "grains must come near the floor and the sides"
    assert np.array([w for skin, w in listed if skin]).all(), "the wide skin lists every wall in every row"
    held = np.array(held)  # (samples, walls): a wall holding a spring somewhere
    assert held[:, 0].any() and held[:, 1:].any(), "grains must touch the floor and the sides"
    assert (held[:-1] & ~held[1:]).any(), "some wall contacts must end"
    for k in runs[0]:
        assert np.array_equal(runs[0][k], runs[1][k]), k
