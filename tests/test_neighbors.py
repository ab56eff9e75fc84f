"""Neighbour search and contact history: brute-force equality, rebuild and reordering invariance (§7, DESIGN §4)."""

import numpy as np
import pytest

from conftest import bed_simulation, random_bed


def _pairs_from_list(sim):
    c, st = sim.contacts, sim.state
    ids = st.grain_id.numpy()
    counts = c.nbr_count.numpy()
    partner = c.nbr_partner.numpy().reshape(-1, c.capacity)
    pairs = set()
    for i in range(st.grain_count):
        row = partner[i, : counts[i]]
        assert np.all(np.diff(row) > 0), "rows must be sorted by stable id"
        pairs.update((int(ids[i]), int(j)) for j in row)
    return pairs


def _pairs_brute_force(grains, skin):
    x, r = grains.position, grains.radius
    d = np.linalg.norm(x[:, None, :] - x[None, :, :], axis=-1)
    cut = r[:, None] + r[None, :] + skin
    i, j = np.nonzero((d <= cut) & ~np.eye(len(r), dtype=bool))
    return set(zip(i.tolist(), j.tolist()))


@pytest.mark.parametrize("d_min,d_max", [(0.6e-3, 1.4e-3), (0.2e-3, 3.0e-3)])
def test_neighbor_list_equals_brute_force(device, tmp_path, d_min, d_max):
    """The list holds exactly the pairs with |x_i − x_j| ≤ R_i + R_j + skin, in both rows, for polydisperse sets."""
    g = random_bed(300, d_min=d_min, d_max=d_max, spacing=0.8)  # dense: many candidates, some overlaps
    sim = bed_simulation(tmp_path, g, device, gravity=0.0)
    sim.contacts.rebuild(sim.state)
    expected = _pairs_brute_force(g, sim.model.skin)
    assert len(expected) > 300
    assert _pairs_from_list(sim) == expected
    sim.solver.reorder()
    assert _pairs_from_list(sim) == expected


def _final_positions(sim):
    return sim.state.to_host(("x", "v", "w"))


def test_rebuilds_and_reordering_do_not_change_the_trajectory(device, tmp_path):
    """Forced rebuilds and reorderings every 7 steps give the same trajectory as a plain run (bit-identical)."""
    g = random_bed(216, d_min=1.2e-3, spacing=1.0, speed=0.5)
    plain = bed_simulation(tmp_path, g, device)
    plain.solver.advance(700)
    shuffled = bed_simulation(tmp_path, g, device)
    shuffled.solver.setup()
    for _ in range(100):
        shuffled.solver.advance(7)
        shuffled.solver.reorder()
    a, b = _final_positions(plain), _final_positions(shuffled)
    assert plain.solver.observables().contacts > 5  # the springs were exercised
    assert plain.contacts.rebuilds > 3
    assert not np.array_equal(shuffled.state.grain_id.numpy(), np.arange(216))  # really reordered
    for k in ("x", "v", "w"):
        assert np.array_equal(a[k], b[k]), k


def test_history_survives_rebuild_and_reorder(device, tmp_path):
    """A pair's tangential and rolling springs are found again, by stable ids, after a rebuild and a reordering."""
    g = random_bed(125, spacing=1.0, speed=0.3)
    sim = bed_simulation(tmp_path, g, device)
    sim.solver.advance(300)

    def springs():
        c, st = sim.contacts, sim.state
        ids = st.grain_id.numpy()
        counts = c.nbr_count.numpy()
        partner = c.nbr_partner.numpy().reshape(-1, c.capacity)
        st_t = c.spring_t.numpy().reshape(-1, c.capacity, 3)
        st_r = c.spring_r.numpy().reshape(-1, c.capacity, 3)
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
        # the partner's view is the opposite spring (physics.md §7.2)
        back = after[(key[1], key[0])]
        np.testing.assert_allclose(back[0], -t, rtol=1e-9, atol=1e-18)


def test_rebuild_is_triggered_by_half_skin_displacement(device, tmp_path):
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


def test_max_displacement_observable(device, tmp_path):
    """The max-displacement reduction reports the largest move since the last build."""
    g = random_bed(8, speed=0.0)
    sim = bed_simulation(tmp_path, g, device, gravity=0.0)
    sim.solver.setup()
    x = sim.state.x.numpy().copy()
    x[3, 1] += 0.2 * sim.model.skin
    sim.state.x.assign(x)
    assert sim.solver.observables().max_displacement == pytest.approx(0.2 * sim.model.skin, rel=1e-6)


@pytest.mark.parametrize("mode", ["zero_at_separation", "keep_until_rebuild"])
def test_pair_history_after_separation(device, mode):
    """Default: a pair's spring is zeroed when it separates. keep_until_rebuild (LIGGGHTS' bookkeeping,
    physics.md §7.2): the stale spring stays until the next rebuild, which drops it."""
    from conftest import build, scene

    sc = scene("chung_test1_glass.yaml", "grains.inline.0.velocity=[10.0, 6.0, 0.0]", f"contact.pair_history={mode}",
               "solver.skin=0.02")
    sim = build(sc, device)
    sim.solver.advance(300)  # the spheres have met and parted (contact about 40 µs = 200 steps)
    x = sim.state.to_host(("x",))["x"]
    assert np.linalg.norm(x[0] - x[1]) > 0.02  # apart
    assert sim.contacts.rebuilds == 1  # no rebuild since the start (skin 20 mm)
    c = sim.contacts
    spring = np.abs(c.spring_t.numpy().reshape(-1, c.capacity, 3)[0, : c.nbr_count.numpy()[0]]).max()
    if mode == "zero_at_separation":
        assert spring == 0
    else:
        assert spring > 0
    sim.solver.force_rebuild()
    assert np.abs(c.spring_t.numpy().reshape(-1, c.capacity, 3)[0, : c.nbr_count.numpy()[0]]).max() == 0
