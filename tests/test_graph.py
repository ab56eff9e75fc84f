"""Step blocks replayed as captured graphs give the eager launches' result bit for bit (docs/design.md §4).

Warp captures graphs on the CPU too (recorded and replayed), so the CUDA path's logic — rebuilds
under a conditional node, in-place reordering at block boundaries, rows that outgrow their slots
and send the block back to its start, projectile samples — is tested here on every device. The
projectile's reaction is summed with atomics, whose order on a GPU varies from run to run: on CUDA the
comparisons use a projectile of enormous density, which falls freely whatever the grains do (its contacts
are computed, their reaction cannot move it), so the grains' trajectories must match bit for bit; the
projectile that the grains slow down is compared on the CPU.
"""

import numpy as np
import pytest

from demwarp.core.projectile import Projectiles


def _moving(device):
    """Whether the test projectile moves: on the CPU only, where its reaction (an atomic sum) adds up in one order."""
    return str(device).startswith("cpu")


def _assert_same(x, y, exact, name):
    """Bit for bit if ``exact``; else to 1e-9 of the largest value (a half list on CUDA: the partners' reactions are
    added with atomics, in an order that varies from run to run)."""
    if exact:
        assert np.array_equal(x, y), name
    else:
        np.testing.assert_allclose(y, x, rtol=0, atol=1e-9 * max(np.abs(x).max(), 1e-30), err_msg=name)


@pytest.fixture
def impact(tmp_path, random_bed, bed_simulation):
    """Factory: a loose, fast cloud collapsing under gravity (and squeezed towards its centre [1/s]) with a projectile
    falling into it: the list is rebuilt often."""
    return lambda *args, **kwargs: _impact(tmp_path, random_bed, bed_simulation, *args, **kwargs)


def _impact(tmp_path, random_bed, bed_simulation, device, graph, squeeze=0.0, pair_list="auto", slot_layout="auto",
            block_steps=50, reorder_every=3, body_contacts="auto", fall_speed=None):
    g = random_bed(343, d_min=1.0e-3, d_max=1.4e-3, spacing=1.3, speed=0.4)
    g.velocity[:] -= squeeze * (g.position - g.position.mean(axis=0))
    sim = bed_simulation(tmp_path, g, device, reorder_every=reorder_every,
                         extra=[f"solver.block_steps={block_steps}", f"solver.pair_list={pair_list}",
                                f"solver.slot_layout={slot_layout}", f"solver.body_contacts={body_contacts}"])
    sim.solver.use_graph = graph
    top = float((g.position[:, 2] + g.radius).max())
    moving = _moving(device)
    if fall_speed is None:  # [m/s] (on CUDA the projectile that cannot be moved sits just above the cloud)
        fall_speed = 2.0 if moving else 0.0
    pj = Projectiles([[0.0, 0.0, top + (0.004 if moving else 0.0031)]], [[0.0, 0.0, -fall_speed]],
                     [[0.0, 30.0 if moving else 0.0, 0.0]], [0.003], [1], [7865.0 if moving else 1.0e30],
                     len(sim.model.walls), sim.state.scalar, sim.device)
    sim.solver.add_projectiles(pj, sample_every=3)
    return sim


@pytest.mark.parametrize("pair_list", ["full", "half"])
def test_graph_replay_equals_eager_launches(impact, device, pair_list):
    eager, graph = (impact(device, g, pair_list=pair_list) for g in (False, True))
    for sim in (eager, graph):
        sim.solver.advance(1000)
        sim.solver.drain_samples()
    s = graph.solver
    assert any(replayed for _, replayed in s.block_log)  # graphs were captured once and replayed
    assert graph.contacts.rebuilds == eager.contacts.rebuilds > 5
    assert graph.solver.rebuilds_at_reorder > 0  # reordered at block boundaries
    assert [step for step, _, _ in s.samples] == [step for step, _, _ in eager.solver.samples] == list(
        range(3, 1001, 3))
    if _moving(device):
        assert np.array_equal(np.array([d for _, _, d in s.samples]),
                              np.array([d for _, _, d in eager.solver.samples]))
    a, b = eager.state.to_host(("x", "v", "w")), graph.state.to_host(("x", "v", "w"))
    for k in a:
        assert np.array_equal(a[k], b[k]), k
    assert graph.solver.observables().contacts > 10
    assert np.abs(np.array([d for _, _, d in s.samples])[:, 0, 3]).max() > 0  # the projectile hit grains


@pytest.mark.parametrize("slot_layout", ["column", "compact"])
@pytest.mark.parametrize("pair_list", ["full", "half"])
def test_rows_that_outgrow_their_slots_rerun_the_block(impact, device, pair_list, slot_layout, monkeypatch):
    """A neighbour row longer than its slots is caught on the device; the block runs again with wider rows (compact
    rows: that row as wide as the partners found) and the trajectory equals that of a run whose rows were wide
    from the start."""
    monkeypatch.setattr("demwarp.core.history_rows.MIN_CAPACITY", 2)  # rows as tight as the first build allows
    monkeypatch.setattr("demwarp.core.history_rows.ROW_SLACK", 0)  # compact rows: no room for a partner a block adds
    wide = impact(device, True, squeeze=150.0, pair_list=pair_list, slot_layout="column")
    narrow = impact(device, True, squeeze=150.0, pair_list=pair_list, slot_layout=slot_layout)
    wide.solver.setup()
    wide.contacts.grow(64)
    narrow.solver.setup()
    narrow.solver.grow_fill = float("inf")  # no growth ahead of a block: the overflow path itself is tested
    start = narrow.contacts.capacity
    for sim in (wide, narrow):
        sim.solver.advance(1000)
    assert narrow.contacts.capacity > start or narrow.contacts.compact  # grew on the way
    assert narrow.solver.reruns >= 1
    assert narrow.contacts.row_slack == (min(narrow.solver.reruns * 2, 10) if narrow.contacts.compact else 0)
    assert wide.contacts.capacity == 64
    a, b = wide.state.to_host(("x", "v", "w")), narrow.state.to_host(("x", "v", "w"))
    for k in a:
        _assert_same(a[k], b[k], pair_list == "full" or _moving(device), k)


@pytest.mark.parametrize("pair_list", ["full", "half"])
def test_walls_and_projectiles_apart_give_the_same_run(impact, device, pair_list):
    """``solver.body_contacts: apart`` (the walls' and projectiles' contacts in a kernel after the pairs') sums in
    the one kernel's order: with a full list the run is the same bit for bit, with grains on the floor and the
    projectile in the bed; with a half list the partners' atomic reactions come before the walls' instead of
    after, which moves the last bits (and on CUDA the atomics' order moves them anyway). On CUDA the projectile
    that cannot be moved is driven into the squeezed cloud at 2 m/s (left still, it never reached the grains: the
    H200 run of 2026-12-24)."""
    runs = {mode: impact(device, True, squeeze=150.0, pair_list=pair_list, body_contacts=mode, fall_speed=2.0)
            for mode in ("inline", "apart")}
    assert [len(runs[m].solver.force_kernels) for m in ("inline", "apart")] == [1, 2]
    assert runs["apart"].resolved["solver"]["body_contacts"] == "apart"
    for sim in runs.values():
        sim.solver.advance(600)
        sim.solver.drain_samples()
    a, b = (runs[m].state.to_host(("x", "v", "w")) for m in ("inline", "apart"))
    for k in a:
        _assert_same(a[k], b[k], pair_list == "full" and not device.startswith("cuda"), k)
    samples = [np.array([d for _, _, d in runs[m].solver.samples]) for m in ("inline", "apart")]
    assert np.abs(samples[0][:, 0, 3]).max() > 0  # the projectile hit grains
    _assert_same(samples[0], samples[1], pair_list == "full" and not device.startswith("cuda"), "projectile")
    walls = runs["inline"].contacts.nbr_count.numpy() - runs["inline"].contacts.pair_counts()
    assert walls.max() > 0  # grains listed a wall


def test_body_contacts_auto_is_apart_on_cuda_and_inline_on_the_cpu(impact, device):
    """``solver.body_contacts: auto`` takes the layout each device ran faster (benchmarks/NOTES.md §34): the walls'
    and projectiles' kernel apart on CUDA, inline in the grain force kernel on the CPU; the resolved scene says
    which."""
    sim = impact(device, True)
    apart = str(device).startswith("cuda")
    assert sim.resolved["solver"]["body_contacts"] == ("apart" if apart else "inline")
    assert len(sim.solver.force_kernels) == (2 if apart else 1)


def test_a_reordering_keeps_a_captured_blocks_key(impact, device):
    """The buffers a reordering permutes through are not the step's scratch, so a reordering that allocates one
    does not make the next block a new graph (at 10⁵ grains it did, before 2026-12-24: half the timed blocks of an
    H200 run were captured again, not replayed)."""
    sim = impact(device, True, pair_list="half")
    sim.solver.advance(100)
    key, capacity = sim.solver._layout_key(), sim.contacts.capacity
    for _ in range(3):
        sim.solver.reorder(rebuild=False)
    assert sim.contacts.capacity == capacity
    assert sim.solver._layout_key() == key


def test_compact_rows_first_build_lists_every_partner(impact, device, monkeypatch):
    """The setup's build lays compact rows out from the counts before it (none yet): a row the first fill cut gets
    its true length, and one it did not cut but whose lay-out left it too narrow is filled again, not cut silently
    (it was, before 2026-12-22: the projectile ploughed through a bed with half its partners missing)."""
    monkeypatch.setattr("demwarp.core.history_rows.MIN_CAPACITY", 1)  # the first fill cuts the rows of 2
    monkeypatch.setattr("demwarp.core.history_rows.ROW_SLACK", 0)  # and lays those of 1 out 0 wide
    runs = {layout: impact(device, True, pair_list="half", slot_layout=layout) for layout in ("column", "compact")}
    for sim in runs.values():
        sim.solver.setup()
    column, compact = (runs[layout].contacts.history_rows(runs[layout].state) for layout in ("column", "compact"))
    assert column["count"].sum() > 0 and np.array_equal(column["count"], compact["count"])
    assert not runs["compact"].contacts._build_error.numpy().any()


@pytest.mark.parametrize("pair_list", ["full", "half"])
def test_slot_layouts_give_the_same_run(impact, device, pair_list, monkeypatch):
    """Row slots (a grain's row side by side), column slots (slot k of every grain side by side) and compact rows
    (each as wide as its count plus a slack, laid out anew before every block) change the addresses only: with
    rebuilds, reorderings, rows outgrowing their slots and a history taken out and put back (a checkpoint's path),
    the runs are the same bit for bit (half list on CUDA: to the last bits, its partner sums use atomics)."""
    monkeypatch.setattr("demwarp.core.history_rows.MIN_CAPACITY", 2)  # the rows grow on the way
    layouts = ("row", "column", "compact")
    runs = {layout: impact(device, True, squeeze=150.0, pair_list=pair_list, slot_layout=layout)
            for layout in layouts}
    assert [runs[layout].contacts.layout for layout in layouts] == list(layouts)
    assert runs["column"].contacts.slot_stride == runs["column"].state.grain_count
    for sim in runs.values():
        sim.solver.setup()
        sim.solver.grow_fill = float("inf")  # rows grow through the overflow path (the block runs again)
        sim.solver.advance(500)
        c, st = sim.contacts, sim.state
        rows = c.history_rows(st)  # out and back in, as a checkpoint and a resume do
        c.load_history(st, rows, x_at_build=c.x_at_build.numpy()[st.order()], rebuilds=c.rebuilds)
        sim.solver.advance(500)
    row = runs["row"]
    assert row.solver.reruns >= 1 and runs["column"].contacts.capacity == row.contacts.capacity > 2
    compact = runs["compact"].contacts
    assert compact.slots < 0.8 * row.contacts.slots  # (the point of compact rows)
    exact = pair_list == "full" or _moving(device)
    ha = row.contacts.history_rows(row.state)
    a = row.state.to_host(("x", "v", "w"))
    assert np.abs(ha["spring_t"]).max() > 0
    for layout in layouts[1:]:
        other = runs[layout]
        assert other.contacts.rebuilds == row.contacts.rebuilds > 5 and other.solver.rebuilds_at_reorder > 0
        assert np.array_equal(row.state.grain_id.numpy(), other.state.grain_id.numpy())  # the same memory order
        b = other.state.to_host(("x", "v", "w"))
        hb = other.contacts.history_rows(other.state)
        width = min(ha["partner"].shape[1], hb["partner"].shape[1])
        longest = int(ha["count"].max())
        assert width >= longest and not ha["partner"][:, width:].any() and not hb["partner"][:, width:].any()
        assert np.array_equal(ha["count"], hb["count"]) and np.array_equal(ha["partner"][:, :width],
                                                                           hb["partner"][:, :width])
        for k, x, y in [*((k, a[k], b[k]) for k in a),
                        *((k, ha[k][:, :width], hb[k][:, :width]) for k in ("spring_t", "spring_r"))]:
            _assert_same(x, y, exact, (layout, k))


def test_block_length_does_not_change_the_run(impact, device):
    """Within a block, a step's second kick, the next step's first kick and drift and its neighbour check run as
    one kernel; a block of one step runs them as separate launches. Same arithmetic: the same run bit for bit
    (without reordering, which happens between blocks and so at other steps)."""
    runs = {steps: impact(device, True, pair_list="full", block_steps=steps, reorder_every=0)
            for steps in (1, 50)}
    for sim in runs.values():
        sim.solver.advance(400)
        sim.solver.drain_samples()
    one, fifty = runs[1], runs[50]
    assert one.solver.block_log[-1][0] == 1 and fifty.solver.block_log[-1][0] == 50
    assert one.contacts.rebuilds == fifty.contacts.rebuilds > 3
    a, b = one.state.to_host(("x", "v", "w")), fifty.state.to_host(("x", "v", "w"))
    for k in a:
        assert np.array_equal(a[k], b[k]), k
    if _moving(device):
        assert np.array_equal(np.array([d for _, _, d in one.solver.samples]),
                              np.array([d for _, _, d in fifty.solver.samples]))
        assert np.array_equal(one.solver.projectiles.v.numpy(), fifty.solver.projectiles.v.numpy())


def test_a_graph_that_will_not_launch_falls_back_to_eager_steps(impact, monkeypatch, caplog):
    """A driver that refuses to instantiate a captured block (as an H100 refused Warp's hash-grid build inside a
    conditional node) costs the graphs, not the run: the block runs eagerly, with a warning, and the run is the
    eager run bit for bit."""
    import logging

    import warp as wp

    eager, graph = (impact("cpu", g, pair_list="full") for g in (False, True))
    eager.solver.advance(1000)
    refused = []

    def refuse(*args, **kwargs):
        refused.append(1)
        raise RuntimeError("Graph creation error: invalid argument")

    monkeypatch.setattr(wp, "capture_launch", refuse)
    with caplog.at_level(logging.WARNING, logger="demwarp.core.solver"):
        graph.solver.advance(1000)
    assert len(refused) == 1 and not graph.solver.use_graph
    assert "stepping without graphs" in caplog.text
    a, b = eager.state.to_host(("x", "v", "w")), graph.state.to_host(("x", "v", "w"))
    for k in a:
        assert np.array_equal(a[k], b[k]), k


@pytest.mark.parametrize("pair_list", ["full", "half"])
def test_a_step_within_a_block_is_few_graph_nodes(impact, device, pair_list, monkeypatch):
    """A step that is neither a block's first nor its last launches the fused kicks and the force kernel, and for
    the projectile its kicks and walls: no memset (the kicks zero the forces they read) and no separate skin test.
    Each launch, memset and conditional is a node of the captured graph, whose count sets the small scenes' cost."""
    import warp as wp

    sim = impact(device, False, pair_list=pair_list)
    s = sim.solver
    s.advance(10)
    nodes = []
    launch, zero = wp.launch, wp.array.zero_
    monkeypatch.setattr(wp, "launch", lambda kernel, *a, **k: (nodes.append(kernel.key), launch(kernel, *a, **k)))
    monkeypatch.setattr(wp.array, "zero_", lambda self: (nodes.append("memset"), zero(self)))
    monkeypatch.setattr(wp, "capture_if", lambda *a, **k: nodes.append("conditional"))  # (the rebuild left out)
    s._launch_step(measure=False, first=False, last=False)
    assert "memset" not in nodes
    grains = [k for k in nodes if k.endswith(("integrate_between", "conditional", "grain_forces"))]
    assert len(grains) == 3, nodes
    assert len(nodes) == 6, nodes  # and the projectile's first kick, walls and gravity, second kick
