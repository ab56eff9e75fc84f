"""Throughput of demwarp on the study's bed with the projectile ploughing through it (issue 5).

A settled, trimmed tile of ~1000 study grains (Table I sizes, Tables II-III materials, made by
``benchmarks/make_tile.py``) is copied side by side, mirrored, into beds of 10^4-10^6 grains one tile
(13 mm) deep in a square steel box (copies stacked in height would not rest on each other: the flat bottom
of the upper one falls freely onto the rough top of the lower one and its grains lose their contacts); a 15 mm
steel sphere starts at the surface with the speed of a 0.5 m drop (V_p = 3.13 m/s), so the contact
counts are those of a settled bed under impact. Full physics: Hertz-Mindlin with tangential history,
EPSD2 rolling friction, walls, dt = 8e-7 s, projectile sampled every step.

For each case it reports grain-steps per second and ms per step (warm: graphs captured, modules
loaded), neighbour rebuilds per 1000 steps, the share of each phase of a step (timed launch by
launch, outside the graph: integration, grain-grain forces, walls, projectile, the rebuild over its interval,
and output — the projectile's sample on every step and the copy of one frame to the host per snapshot
interval of the study's scenes), the bytes a step must move at the least (the roofline estimate) and the
device memory per grain. Run by hand, never as a test:

    python benchmarks/throughput.py --device cuda:0 --sizes 1e4 1e5 1e6
    python benchmarks/throughput.py --device cpu --sizes 1e4 --steps 200

JSON goes to ``benchmarks/results/throughput_<device>_<date>.json``.
"""

from __future__ import annotations

import argparse
import datetime
import functools
import itertools
import json
import math
import pathlib
import platform
import sys
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
try:
    import demwarp.kernels  # noqa: F401  (installed, or on PYTHONPATH with its kernels)
except ImportError:  # a plain checkout: the package from the repository
    sys.path.insert(0, str(HERE.parent))

SCENE = """
name: throughput
precision: {precision}
seed: 1
gravity: [0.0, 0.0, -9.81]
time_step: 8.0e-7
materials:
  sand:  {{youngs_modulus: 1.0e8,  poisson_ratio: 0.3, density: 2600}}
  steel: {{youngs_modulus: 2.0e10, poisson_ratio: 0.3, density: 7865}}
  wall:  {{youngs_modulus: 2.0e11, poisson_ratio: 0.3, density: 7865}}
interactions:
  - {{between: [sand, sand],  restitution: 0.6, friction: {mu_ss}, rolling_friction: {mur_ss}}}
  - {{between: [sand, steel], restitution: 0.6, friction: {mu}, rolling_friction: {mur}}}
  - {{between: [sand, wall],  restitution: 0.6, friction: {mu}, rolling_friction: {mur}}}
  - {{between: [steel, wall], restitution: 0.6, friction: {mu}, rolling_friction: {mur}}}
contact: {{rolling_model: epsd2}}
container: {{shape: box, size: [{width}, {width}], material: wall}}
grains: {{count: 1, diameters: [0.001], material: sand}}
solver: {{skin: {skin}, block_steps: {block}, pair_list: {pair_list}, slot_layout: {slot_layout},
          contact_positions: {contact_positions}, body_contacts: {body_contacts}}}
stages:
  - run: {{steps: 1}}
"""
DROP_HEIGHT = 0.5  # m
PROJECTILE_DIAMETER = 0.015  # m
SNAPSHOT_STEPS = 12500  # the study scenes' snapshot interval (scenarios/paper: snapshot_every 0.01 s at dt = 8e-7 s)


def tile_copies(x, r, side, height, nx, nz):
    """nx × nx × nz copies of a tile (grains at ``x`` [m], radii ``r`` [m], settled in a square box of ``side``
    [m] centred on the z axis, ``height`` [m] high), side by side and on top of each other, centred on the z
    axis. Every other copy is mirrored across x and across y, so that two neighbouring copies meet at their
    common mirror plane: a grain that leant on the tile's wall leans on its mirror image, and the bed keeps the
    tile's confinement (plain copies meet with gaps, and the bed slumps at the seams, losing half its contacts
    within a millisecond). Returns (positions (M, 3), radii (M,))."""
    parts = []
    for k in range(nz):
        for j in range(nx):
            for i in range(nx):
                flip = np.array([-1.0 if i % 2 else 1.0, -1.0 if j % 2 else 1.0, 1.0])
                shift = np.array([(i - (nx - 1) / 2) * side, (j - (nx - 1) / 2) * side, k * height])
                parts.append(x * flip + shift)
    return np.concatenate(parts), np.tile(r, nx * nx * nz)


def stacked_bed(n_target: int, tile_path: pathlib.Path):
    """Mirrored copies of the tile side by side in one layer (see :func:`tile_copies`): about ``n_target`` grains
    in a settled bed one tile deep. Returns (GrainSet, box width [m], surface height [m])."""
    from demwarp.core.grains import GrainSet

    tile = np.load(tile_path)
    x, r, side, height = tile["x"], tile["radius"], float(tile["side"]), float(tile["height"])
    per_tile = len(r)
    tiles = max(1, math.ceil(n_target / per_tile))
    nz = 1
    nx = max(1, math.ceil(math.sqrt(tiles)))
    pos, rad = tile_copies(x, r, side, height, nx, nz)
    n = len(rad)
    rng = np.random.default_rng(0)
    grains = GrainSet(position=pos, radius=rad, material=np.zeros(n, dtype=np.int32),
                      velocity=rng.normal(0.0, 1e-4, (n, 3)), angular_velocity=np.zeros((n, 3)))
    return grains, nx * side, nz * height


def build(n_target, device, precision, friction, skin, block, graph, tile_path, pair_list="auto",
          slot_layout="auto", body_contacts="auto"):
    """A Simulation of the stacked bed with the projectile placed on its surface, moving down."""
    from demwarp.config import load_scene_text
    from demwarp.core.projectile import Projectiles
    from demwarp.core.simulation import Simulation

    grains, width, _ = stacked_bed(n_target, tile_path)
    mu, mur, mu_ss, mur_ss = (0.5, 0.05, 0.52, 0.3) if friction else (0.0, 0.0, 0.0, 0.0)
    # "mixed-rounded": the mixed precision with contact distances from the rounded float32 positions
    base, _, rounded = precision.partition("-")
    text = SCENE.format(precision=base, mu=mu, mur=mur, mu_ss=mu_ss, mur_ss=mur_ss, width=width + 1e-5,
                        skin=skin, block=block, pair_list=pair_list, slot_layout=slot_layout, body_contacts=body_contacts,
                        contact_positions="rounded" if rounded else "compensated")
    scene = load_scene_text(text, source="<throughput>")
    sim = Simulation.from_scene(scene, device=device, grains=grains)
    sim.solver.use_graph = graph if graph is not None else sim.solver.use_graph
    x, r = grains.position, grains.radius
    r_p = 0.5 * PROJECTILE_DIAMETER
    rho = np.hypot(x[:, 0], x[:, 1])
    under = rho < r_p + r
    z_c = float(np.max(x[under, 2] + np.sqrt((r_p + r[under]) ** 2 - rho[under] ** 2))) - 0.2 * float(r.min())
    v_p = math.sqrt(2 * 9.81 * DROP_HEIGHT)
    steel = sim.model.material_names.index("steel")
    pj = Projectiles([[0.0, 0.0, z_c]], [[0.0, 0.0, -v_p]], [[0.0, 0.0, 0.0]], [r_p], [steel], [7865.0],
                     len(sim.model.walls), sim.state.scalar, sim.device,
                     compensated=sim.state.compensated)
    sim.solver.add_projectiles(pj, sample_every=1)
    return sim


def step_bytes(sim, contacts_listed: float, touching: float, walls_listed: float = 0.0) -> dict:
    """The least a step must move through device memory [bytes per grain], counted kernel by kernel:
    {"integration": …, "forces": …} (their sum is the step's).

    ``contacts_listed`` is the mean row length of the list in use (``walls_listed`` of its slots are walls: an
    index read, no partner gathered), ``touching`` the touching pairs (and wall contacts) per grain, each counted
    once. Integration (two kicks, a drift and the skin check in one
    pass): x, v, w, f, t, 1/m, 1/I and x_at_build read, x, v, w written (and x_lo read and written in the mixed
    precision); the force kernel reads the grain's own data, every
    listed partner's index, position, velocity, spin, radius and material (gathers, counted in full, no cache
    reuse), reads and writes both springs of every touching slot (a touching pair has two slots in the full
    list, one in the half list), writes zeros to the springs of the listed slots that do not touch, and writes
    f, t; the half list also zeroes f, t before the forces and adds each touching pair's reaction to the
    partner's f, t (a read and a write of both). A rebuild amortised over its interval is left out (reported
    apart).
    """
    s = 8 if sim.state.scalar.__name__ == "float64" else 4
    vec = 3 * s
    half = sim.contacts.half
    integrate = 6 * vec + 2 * s + 3 * vec  # read x, v, w, f, t, x_at_build, 1/m, 1/I; write x, v, w
    if sim.state.x_lo is not None:
        integrate += 2 * vec  # the mixed precision: the positions' residuals read and written
    own = 3 * vec + 2 * s + 4 + 4  # x, v, w, radius, mass, material, count
    partner = 4 + 3 * vec + s + 4  # index, x, v, w, radius, material
    touching_slots = min(contacts_listed, touching if half else 2 * touching)
    springs = 2 * 2 * vec * touching_slots + 2 * vec * (contacts_listed - touching_slots)
    scatter = (2 * vec + 2 * 2 * vec * touching) if half else 0.0  # zero f, t; partner's f, t read and written
    forces = own + (contacts_listed - walls_listed) * partner + 4 * walls_listed + springs + 2 * vec + scatter
    return {"integration": integrate, "forces": forces}


def copy_bandwidth(device, megabytes=None, repeat=None) -> float:
    """The device's copy bandwidth [bytes/s], bytes read plus bytes written, of a Warp kernel copying one array
    of 16-byte vectors into another (``megabytes`` each: 512 on CUDA, well past its caches; 64 on the CPU), timed
    over ``repeat`` launches: the roofline a step's least bytes (:func:`step_bytes`) are set against."""
    import warp as wp

    dev = wp.get_device(device)
    megabytes = megabytes or (512 if dev.is_cuda else 64)
    repeat = repeat or (20 if dev.is_cuda else 3)
    n = megabytes * 2**20 // 16
    src = wp.ones(n, dtype=wp.vec4, device=dev)
    dst = wp.zeros(n, dtype=wp.vec4, device=dev)
    kernel = _copy_kernel()
    seconds = timed(lambda: wp.launch(kernel, dim=n, inputs=[src], outputs=[dst], device=dev), dev, repeat)
    return 2 * n * 16 / seconds


@functools.cache
def _copy_kernel():
    """dst[i] = src[i] over 16-byte vectors (one compile per process)."""
    import warp as wp

    @wp.kernel(module="unique", enable_backward=False)
    def copy_vec4(src: wp.array(dtype=wp.vec4), dst: wp.array(dtype=wp.vec4)):
        i = wp.tid()
        dst[i] = src[i]

    return copy_vec4


def timed(fn, device, repeat):
    """Seconds per call of ``fn`` (synchronised before and after ``repeat`` calls)."""
    import warp as wp

    fn()
    wp.synchronize_device(device)
    t = time.perf_counter()
    for _ in range(repeat):
        fn()
    wp.synchronize_device(device)
    return (time.perf_counter() - t) / repeat


def phases(sim, repeat):
    """Seconds per launch of each phase of a step, launched one by one (outside any graph)."""
    import warp as wp
    from demwarp.kernels.forces import make_force_kernels

    s, st, c, m = sim.solver, sim.state, sim.contacts, sim.model
    dev = s.device
    pj = s.projectiles

    def integrate():  # what a step within a block launches: the kicks, the drift, the skin check, the forces zeroed
        wp.launch(s.integrate_between, dim=st.grain_count,
                  inputs=[st.f, st.t, st.inv_mass, st.inv_inertia, s.dt, s.max_speed_sq, c.x_at_build,
                          c.displacement_limit_sq, int(c.half)],
                  outputs=[st.x, st.x_lo, st.v, st.w, s.error, c.flag], device=dev)

    no_projectile = type(pj).empty(s.scalar, dev)

    def with_kernel(kernels, projectiles_on):
        def run():
            saved = s.force_kernels, s.projectiles
            s.force_kernels = kernels
            s.projectiles = pj if projectiles_on else no_projectile
            s.evaluate_forces()
            s.force_kernels, s.projectiles = saved
        return run

    rm, fr, apart = int(m.rolling_model), m.friction, s.bodies_apart
    bare = make_force_kernels(s.scalar, rm, fr, False, False, c.half, m.residual_contacts, apart)
    walls = make_force_kernels(s.scalar, rm, fr, True, False, c.half, m.residual_contacts, apart)
    for k in (*bare, *walls):
        k.module.load(dev)
    out = {
        "integration": timed(integrate, dev, repeat),
        "grain_grain": timed(with_kernel(bare, False), dev, repeat),
        "grain_grain+walls": timed(with_kernel(walls, False), dev, repeat),
        "all_forces": timed(with_kernel(s.force_kernels, True), dev, repeat),
        "rebuild": timed(lambda: c.refresh(st, s.error, overlapping_only=m.keep_separated), dev, max(2, repeat // 4)),
        "frame_to_host": timed(lambda: st.to_host(("x", "v", "w")), dev, 2),
        "sample": timed(lambda: s.sampler.record(0), dev, repeat),  # the projectile's sample, every step here
    }
    s.error.zero_()
    return out


def run_case(n, device, precision, friction, steps, skin, block, graph, tile_path, pair_list="auto",
             slot_layout="auto", copy_bps=float("nan"), body_contacts="auto"):
    """One case's record (see the module docstring); ``copy_bps``: the run's :func:`copy_bandwidth` [bytes/s].
    Each stage before the timed steps prints a progress line (so a run stopped by a time limit shows where)."""
    import warp as wp

    t0 = time.perf_counter()

    def progress(what):
        print(f"  [{n:.3g} {precision}] {what} at {time.perf_counter() - t0:.1f} s", flush=True)

    sim = build(n, device, precision, friction, skin, block, graph, tile_path, pair_list, slot_layout, body_contacts)
    progress(f"built on the host and copied to the device ({sim.state.grain_count} grains)")
    s = sim.solver
    s.advance(2 * block)  # setup, module loads, the graph of a block captured and replayed once
    wp.synchronize_device(s.device)
    progress("setup and the first two blocks")
    for _ in range(8):  # warm: until a block replays its graph (rows that grew are a new layout, captured anew)
        if not s.use_graph or s.block_log[-1][1]:
            break
        s.advance(block)
        wp.synchronize_device(s.device)
        progress("a warm-up block")
    s.samples.clear()
    wp.synchronize_device(s.device)
    built = time.perf_counter() - t0
    rebuilds0 = sim.contacts.rebuilds
    t = time.perf_counter()
    s.advance(steps)
    wp.synchronize_device(s.device)
    wall = time.perf_counter() - t
    rebuilds = sim.contacts.rebuilds - rebuilds0
    progress(f"{steps} timed steps")
    timed_blocks = s.block_log[-min(len(s.block_log), -(-steps // block)):]
    replayed = sum(1 for _, r in timed_blocks if r)
    obs = s.observables()
    counts = sim.contacts.nbr_count.numpy()
    n_act = sim.state.grain_count
    touching = obs.contacts / n_act
    listed = float(counts.mean())
    walls_listed = listed - float(sim.contacts.pair_counts().mean())
    ph = phases(sim, repeat=20 if n_act <= 2e5 else 10)
    per_step = {
        "integration": ph["integration"],  # with the skin check (one kernel)
        "grain_grain": ph["grain_grain"],
        "walls": max(0.0, ph["grain_grain+walls"] - ph["grain_grain"]),
        "projectile": max(0.0, ph["all_forces"] - ph["grain_grain+walls"]),
        "rebuild": ph["rebuild"] * rebuilds / steps,
        "output": ph["sample"] + ph["frame_to_host"] / SNAPSHOT_STEPS,  # sample per step, a frame per snapshot
    }
    total = sum(per_step.values())
    s.reorder()  # (a run reorders every few thousand steps: its buffers count in the census)
    memory = sim.device_memory()
    pool = memory.pop("device_pool", None)  # (CUDA: Warp's own buffers too; the census is demwarp's arrays)
    by_kernel = step_bytes(sim, listed, touching, walls_listed)
    bytes_step = sum(by_kernel.values())
    ms = wall / steps * 1e3
    record = {
        "grains": n_act, "device": str(s.device), "precision": precision, "friction": friction, "graph": s.use_graph,
        "pair_list": "half" if sim.contacts.half else "full", "slot_layout": sim.contacts.layout,
        "body_contacts": sim.resolved["solver"]["body_contacts"],
        "steps": steps, "blocks_timed": len(timed_blocks), "blocks_replayed": replayed,
        "wall_s": wall, "ms_per_step": ms, "grain_steps_per_s": n_act * steps / wall,
        "rebuilds_per_1000_steps": 1000 * rebuilds / steps, "listed_per_grain": listed,
        "walls_listed_per_grain": walls_listed,
        "contacts_per_grain": touching, "capacity": sim.contacts.capacity,
        "phase_ms_per_step": {k: v * 1e3 for k, v in per_step.items()},
        "phase_share": {k: v / total for k, v in per_step.items()},
        "rebuild_ms": ph["rebuild"] * 1e3, "frame_to_host_ms": ph["frame_to_host"] * 1e3,
        "min_bytes_per_grain_step": bytes_step,
        "min_bytes_per_grain_step_by_kernel": by_kernel,
        "achieved_GB_per_s": bytes_step * n_act / (wall / steps) / 1e9,
        "kernel_GB_per_s": {"integration": by_kernel["integration"] * n_act / ph["integration"] / 1e9,
                            "forces": by_kernel["forces"] * n_act / ph["all_forces"] / 1e9},  # (as a step runs it)
        "copy_GB_per_s": copy_bps / 1e9,
        "roofline_ms_per_step": bytes_step * n_act / copy_bps * 1e3,
        "roofline_fraction": bytes_step * n_act / copy_bps * 1e3 / ms,
        "memory_bytes": memory, "memory_bytes_per_grain": memory["total"] / n_act,
        "device_pool_bytes_per_grain": pool / n_act if pool is not None else None,
        "build_and_warmup_s": built,
        "projectile_depth_m": float(s.projectiles.positions()[0, 2]),
    }
    del sim
    return record


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--device", default="cuda:0")
    p.add_argument("--sizes", nargs="+", type=float, default=[1e4, 1e5, 1e6])
    p.add_argument("--precision", nargs="+", default=["mixed"], choices=["mixed", "mixed-rounded", "float32", "float64"],
                   help="mixed-rounded: mixed with solver.contact_positions: rounded")
    p.add_argument("--friction", nargs="+", default=["on"], choices=["on", "off"])
    p.add_argument("--graph", choices=["auto", "on", "off"], default="auto")
    p.add_argument("--pair-list", nargs="+", default=["auto"], choices=["auto", "full", "half"],
                   help="solver.pair_list (auto: half)")
    p.add_argument("--slot-layout", nargs="+", default=["auto"], choices=["auto", "row", "column", "compact"],
                   help="solver.slot_layout (auto: row on the CPU, column on CUDA)")
    p.add_argument("--body-contacts", nargs="+", default=["auto"], choices=["auto", "inline", "apart"],
                   help="solver.body_contacts (auto: apart on CUDA, inline on the CPU); repeat for alternating "
                        "rounds of an A/B, e.g. inline apart inline apart")
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--block", type=int, default=500, help="solver.block_steps")
    p.add_argument("--skin", type=float, default=0.0003, help="solver.skin [m]")
    p.add_argument("--tile", default=str(HERE / "data" / "tile.npz"))
    p.add_argument("--out", default=str(HERE / "results"))
    p.add_argument("--tag", default="")
    a = p.parse_args(argv)
    from demwarp.core.simulation import init_warp

    wp = init_warp()
    graph = {"auto": None, "on": True, "off": False}[a.graph]
    dev = wp.get_device(a.device)
    records = []
    copy_bps = copy_bandwidth(a.device)
    print(f"copy bandwidth {copy_bps / 1e9:.0f} GB/s (read + write, {dev.name})", flush=True)
    for prec, fr, n, pl, lay, bc in itertools.product(a.precision, a.friction, a.sizes, a.pair_list, a.slot_layout,
                                                      a.body_contacts):
        r = run_case(int(n), a.device, prec, fr == "on", a.steps, a.skin, a.block, graph, a.tile, pl, lay, copy_bps,
                     bc)
        records.append(r)
        print(f"N={r['grains']:>8} {prec} friction={fr:3} graph={r['graph']!s:5} list={r['pair_list']} slots={r['slot_layout']} "
              f"bodies={r['body_contacts']} "
              f"{r['ms_per_step']:8.3f} ms/step {r['grain_steps_per_s']:.3g} grain-steps/s "
              f"replayed={r['blocks_replayed']}/{r['blocks_timed']} "
              f"rebuilds/1000={r['rebuilds_per_1000_steps']:.1f} listed={r['listed_per_grain']:.1f} "
              f"touching={r['contacts_per_grain']:.2f} mem={r['memory_bytes_per_grain']:.0f} B/grain "
              f"{r['achieved_GB_per_s']:.0f} GB/s(min) roofline={r['roofline_ms_per_step']:.3f} ms "
              f"({r['roofline_fraction']:.0%} of it) shares="
              + " ".join(f"{k}:{v:.0%}" for k, v in r["phase_share"].items()), flush=True)
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    date = datetime.date.today().isoformat()
    name = "cuda" if dev.is_cuda else "cpu"
    path = out / f"throughput_{name}{a.tag}_{date}.json"
    meta = {"date": date, "device_name": dev.name, "warp": wp.config.version, "python": platform.python_version(),
            "command": " ".join(["python", "benchmarks/throughput.py", *(argv or sys.argv[1:])])}
    path.write_text(json.dumps({"meta": meta, "records": records}, indent=1))
    print(f"wrote {path}")
    for r in records:
        per_grain = r["memory_bytes_per_grain"]
        pool = r.get("device_pool_bytes_per_grain")
        print(f"N={r['grains']} {r['precision']} {r['pair_list']} list: {per_grain:.0f} B/grain -> "
              f"{per_grain * 1e6 / 1e9:.2f} GB per 10^6 grains; an 80 GB GPU holds about "
              f"{80e9 / per_grain / 1e6:.0f}·10^6 grains"
              + (f"; the device pool held {pool:.0f} B/grain" if pool is not None else ""))
    if len({r["grains"] for r in records}) > 1:
        plot_scaling(records, meta, out / f"throughput_{name}{a.tag}_{date}.png")


def plot_scaling(records, meta, path):
    """ms per step against N on log-log axes, one line per (precision, friction, list), with the line through the
    smallest case's cost per grain (linear scaling) for comparison."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.0, 4.2), constrained_layout=True)
    groups = {}
    for r in records:
        groups.setdefault((r["precision"], r["friction"], r["pair_list"], r.get("slot_layout", "row"),
                           r.get("body_contacts", "inline")), []).append(r)
    for (prec, fr, pl, lay, bc), rs in sorted(groups.items()):
        rs = sorted(rs, key=lambda r: r["grains"])
        n = np.array([r["grains"] for r in rs], dtype=float)
        ms = np.array([r["ms_per_step"] for r in rs])
        line, = ax.loglog(n, ms, "o-", label=f"{prec}, friction {'on' if fr else 'off'}, {pl} list, {lay} slots, "
                                                 f"bodies {bc}")
        ax.loglog(n, ms[0] * n / n[0], ":", color=line.get_color(), lw=1)
    ax.set_xlabel("grains N")
    ax.set_ylabel("ms per step")
    ax.set_title(f"demwarp throughput on {meta['device_name']} ({meta['date']}); dotted: linear in N", fontsize=9)
    ax.legend(fontsize=8)
    fig.savefig(path, dpi=120)
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
