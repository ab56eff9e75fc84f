"""demwarp against LIGGGHTS 3.8 step by step on a few bodies (issue 33, the late-time question): where the two
engines can be matched exactly, do they follow each other, and where does a difference start?

The case: a 5 mm steel sphere resting on three 1 mm sand grains that lie on a steel floor (a triangle, 1.05 mm
apart), the reduced campaign's materials and contact law (Hertz + tangential history + EPSD2 rolling friction,
restitution 0.6, friction 0.5/0.52, rolling friction 0.05/0.3), Δt = 8e-7 s, gravity. The sphere starts at rest
on the grains with a horizontal velocity and a spin, so it slides, rolls and presses the grains apart: the
regime of the projectile's late slide. Both engines start from the same state (no contact history) and run
STEPS steps; every body's position, velocity and spin is compared every EVERY steps.

``--as grain``: the sphere is a grain of demwarp (the grain-grain path); ``--as projectile``: demwarp's
projectile (an impact stage from a drop height of 1 nm, its spin and sideways speed set before the first step:
the grain-projectile path, its atomics and its own integration). LIGGGHTS has one path for both.

    python benchmarks/few_body_vs_liggghts.py [--as grain|projectile] [--precision float64|mixed] [--steps 25000]
        [--spin 200] [--speed 0.02] [--json out.json]

Prints the largest difference of each body's position [m], velocity [m/s] and spin [rad/s] over the run and
when it first exceeds 1e-9 m, and writes JSON.
"""

from __future__ import annotations

import argparse
import json
import math
import pathlib
import subprocess
import sys
import tempfile
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
try:
    import demwarp.kernels  # noqa: F401
except ImportError:
    sys.path.insert(0, str(HERE.parent))

DECK = HERE / "liggghts" / "few_body.in"
R_GRAIN, R_SPHERE, GAP = 0.5e-3, 2.5e-3, 1.05e-3
DENSITY = {"sand": 2600.0, "steel": 7865.0}
FRICTION = {"GG": (0.52, 0.3), "GS": (0.5, 0.05), "GW": (0.5, 0.05), "SW": (0.5, 0.05)}

SCENE = """
name: few-body
precision: {precision}
seed: 1
gravity: [0.0, 0.0, -9.81]
time_step: {dt}
materials:
  sand:  {{youngs_modulus: 1.0e8,  poisson_ratio: 0.3, density: 2600}}
  steel: {{youngs_modulus: 2.0e10, poisson_ratio: 0.3, density: 7865}}
  wall:  {{youngs_modulus: 2.0e11, poisson_ratio: 0.3, density: 7865}}
interactions:
  - {{between: [sand, sand],  restitution: 0.6, friction: {mu_gg}, rolling_friction: {mur_gg}}}
  - {{between: [sand, steel], restitution: 0.6, friction: {mu_gs}, rolling_friction: {mur_gs}}}
  - {{between: [sand, wall],  restitution: 0.6, friction: {mu_gw}, rolling_friction: {mur_gw}}}
  - {{between: [steel, wall], restitution: 0.6, friction: {mu_sw}, rolling_friction: {mur_sw}}}
  - {{between: [steel, steel], restitution: 0.6, friction: {mu_sw}, rolling_friction: {mur_sw}}}
contact: {{rolling_model: epsd2, pair_history: {pair_history}}}
container: {{shape: floor, material: wall}}
grains: {{file: grains.csv}}
solver: {{skin: 0.0003, block_steps: {every}}}
stages:
  - run: {{steps: {steps}}}
output: {{observables_every: {every}, snapshot_every: 0, vtk: false}}
"""


def bodies(speed, spin):
    """The start: three grains on the floor (a triangle round the axis) and the sphere resting on them."""
    ring = GAP / math.sqrt(3.0)
    grains = [(ring * math.cos(a), ring * math.sin(a), R_GRAIN) for a in (0.0, 2 * math.pi / 3, 4 * math.pi / 3)]
    z = R_GRAIN + math.sqrt((R_GRAIN + R_SPHERE) ** 2 - ring**2) - 1e-7  # (just touching: 0.1 µm overlap)
    sphere = {"x": (0.0, 0.0, z), "v": (speed, 0.0, 0.0), "w": (0.0, spin, 0.0)}
    return grains, sphere


def run_liggghts(grains, sphere, dt, steps, every, work) -> dict:
    """LIGGGHTS' trajectory: time [s] (F,), x, v, w (F, B, 3), the bodies in the order grains then sphere."""
    lines = ["few bodies", "", f"{len(grains) + 1} atoms", "3 atom types", "", "-0.02 0.02 xlo xhi",
             "-0.02 0.02 ylo yhi", "-0.001 0.02 zlo zhi", "", "Atoms", ""]
    lines += [f"{k + 1} 1 {2 * R_GRAIN!r} {DENSITY['sand']!r} {x!r} {y!r} {z!r}" for k, (x, y, z) in enumerate(grains)]
    lines.append(f"{len(grains) + 1} 2 {2 * R_SPHERE!r} {DENSITY['steel']!r} " + " ".join(repr(c) for c in sphere["x"]))
    lines += ["", "Velocities", ""] + [f"{k + 1} 0 0 0 0 0 0" for k in range(len(grains))]
    lines.append(f"{len(grains) + 1} " + " ".join(repr(c) for c in (*sphere["v"], *sphere["w"])))
    (work / "bodies.data").write_text("\n".join(lines) + "\n")
    var = {"DATA": "bodies.data", "DT": dt, "SKIN": 3e-4, "STEPS": steps, "EVERY": every, "DUMP": "traj.dump"}
    for k, (m, mr) in FRICTION.items():
        var[f"MU_{k}"], var[f"MUR_{k}"] = m, mr
    cmd = ["liggghts", "-in", str(DECK), "-log", "log.liggghts"] + [a for k, v in var.items() for a in ("-var", k, str(v))]
    r = subprocess.run(cmd, cwd=work, capture_output=True, text=True, check=False)
    if r.returncode != 0:
        raise SystemExit(f"LIGGGHTS failed: {[x for x in r.stdout.splitlines() if 'ERROR' in x]}")
    frames, times = [], []
    for block in (work / "traj.dump").read_text().split("ITEM: TIMESTEP\n")[1:]:
        parts = block.split("\n")
        times.append(int(parts[0]) * dt)
        k = next(i for i, p in enumerate(parts) if p.startswith("ITEM: ATOMS"))
        frames.append([[float(c) for c in line.split()] for line in parts[k + 1:] if line.strip()])
    a = np.asarray(frames)[1:]  # (F, B, 10), sorted by id; (the first frame is step 0, the start)
    return {"time": np.asarray(times[1:]), "x": a[:, :, 1:4], "v": a[:, :, 4:7], "w": a[:, :, 7:10]}


def run_demwarp(grains, sphere, dt, steps, every, precision, as_projectile, work,
                pair_history="zero_at_separation") -> dict:
    """demwarp's trajectory, laid out as :func:`run_liggghts`'s (every ``every`` steps, from step ``every``)."""
    from demwarp.config import load_scene_text
    from demwarp.core.projectile import Projectiles
    from demwarp.core.simulation import Simulation

    rows = ["x,y,z,radius,material,vx,vy,vz,wx,wy,wz"]
    rows += [f"{x!r},{y!r},{z!r},{R_GRAIN!r},sand,0,0,0,0,0,0" for x, y, z in grains]
    if not as_projectile:
        rows.append(",".join(repr(float(c)) for c in sphere["x"]) + f",{R_SPHERE!r},steel,"
                    + ",".join(repr(float(c)) for c in (*sphere["v"], *sphere["w"])))
    (work / "grains.csv").write_text("\n".join(rows) + "\n")
    mu = {f"{'mur' if r else 'mu'}_{k.lower()}": v[r] for k, v in FRICTION.items() for r in (0, 1)}
    scene = load_scene_text(SCENE.format(precision=precision, dt=dt, steps=steps, every=every,
                                         pair_history=pair_history, **mu),
                            base_dir=str(work))
    sim = Simulation.from_scene(scene, device="cpu")
    solver = sim.solver
    if as_projectile:
        pj = Projectiles([sphere["x"]], [sphere["v"]], [sphere["w"]], [R_SPHERE], [sim.model.material_names.index(
            "steel")], [DENSITY["steel"]], len(sim.model.walls), sim.state.scalar, sim.device,
            compensated=sim.state.compensated)
        solver.add_projectiles(pj, sample_every=every)
    out = {"time": [], "x": [], "v": [], "w": []}
    for _ in range(steps // every):
        solver.advance(every)
        h = sim.state.to_host(("x", "v", "w"))
        order = np.argsort(sim.state.grain_id.numpy())
        x, v, w = (h[k][order].astype(np.float64) for k in ("x", "v", "w"))
        if sim.state.x_lo is not None:
            x = x + sim.state.x_lo.numpy()[order].astype(np.float64)
        if as_projectile:
            p = solver.projectiles
            px = p.x.numpy().astype(np.float64) + (p.x_lo.numpy() if p.x_lo is not None else 0.0)
            x, v, w = (np.vstack([a, b]) for a, b in ((x, px), (v, p.v.numpy().astype(np.float64)),
                                                       (w, p.w.numpy().astype(np.float64))))
        out["time"].append(solver.time)
        for k, a in (("x", x), ("v", v), ("w", w)):
            out[k].append(a)
    return {k: np.asarray(v) for k, v in out.items()}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--as", dest="as_", default="grain", choices=("grain", "projectile"))
    ap.add_argument("--precision", default="float64", choices=("float64", "mixed", "float32"))
    ap.add_argument("--steps", type=int, default=25000)
    ap.add_argument("--every", type=int, default=100)
    ap.add_argument("--spin", type=float, default=200.0, help="the sphere's spin about y [rad/s]")
    ap.add_argument("--speed", type=float, default=0.02, help="its speed along x [m/s]")
    ap.add_argument("--friction", type=float, default=1.0, help="every μ times this (0: frictionless)")
    ap.add_argument("--rolling-friction", type=float, default=1.0, help="every μ_r times this (0: no rolling friction)")
    ap.add_argument("--pair-history", default="zero_at_separation", choices=("zero_at_separation", "keep_until_rebuild"),
                    help="demwarp's contact.pair_history")
    ap.add_argument("--json")
    a = ap.parse_args(argv)
    for k, (m, mr) in list(FRICTION.items()):
        FRICTION[k] = (m * a.friction, mr * a.rolling_friction)
    dt = 8e-7
    grains, sphere = bodies(a.speed, a.spin)
    with tempfile.TemporaryDirectory() as tmp:
        work = pathlib.Path(tmp)
        t0 = time.perf_counter()
        lig = run_liggghts(grains, sphere, dt, a.steps, a.every, work)
        dw = run_demwarp(grains, sphere, dt, a.steps, a.every, a.precision, a.as_ == "projectile", work,
                         a.pair_history)
        wall = time.perf_counter() - t0
    n = min(len(lig["time"]), len(dw["time"]))
    report = {"case": a.as_, "precision": a.precision, "pair_history": a.pair_history, "steps": a.steps, "every": a.every, "spin": a.spin,
              "speed": a.speed, "time_step": dt, "wall_s": wall, "date": time.strftime("%Y-%m-%d"), "bodies": {}}
    names = ["grain 1", "grain 2", "grain 3", "sphere"]
    for b, name in enumerate(names):
        dx = np.linalg.norm(dw["x"][:n, b] - lig["x"][:n, b], axis=1)
        dv = np.linalg.norm(dw["v"][:n, b] - lig["v"][:n, b], axis=1)
        dwv = np.linalg.norm(dw["w"][:n, b] - lig["w"][:n, b], axis=1)
        over = np.nonzero(dx > 1e-9)[0]
        report["bodies"][name] = {"max_dx": float(dx.max()), "max_dv": float(dv.max()), "max_dw": float(dwv.max()),
                                  "first_dx_above_1nm_s": float(dw["time"][over[0]]) if over.size else None,
                                  "end_x_liggghts": lig["x"][n - 1, b].tolist(), "end_x_demwarp": dw["x"][n - 1, b].tolist()}
        r = report["bodies"][name]
        print(f"{name:8s} max |Δx| {r['max_dx']:.3g} m  |Δv| {r['max_dv']:.3g} m/s  |Δω| {r['max_dw']:.3g} rad/s  "
              f"|Δx| > 1 nm from t = {r['first_dx_above_1nm_s']}")
    s = report["bodies"]["sphere"]
    print(f"sphere moved {np.linalg.norm(np.subtract(s['end_x_liggghts'], sphere['x'])):.3g} m in LIGGGHTS")
    if a.json:
        pathlib.Path(a.json).write_text(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
