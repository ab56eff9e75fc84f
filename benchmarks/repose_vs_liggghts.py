"""The angle of repose in demwarp and in LIGGGHTS 3.8 on the same protocol (issue 34; docs/validation.md).

    python -m demwarp.scenario scenarios/validation/angle_of_repose.yaml --device cpu    # demwarp's heap
    python benchmarks/repose_vs_liggghts.py liggghts        # LIGGGHTS' twin from demwarp's glued bed, and the table
    python benchmarks/repose_vs_liggghts.py calibration     # the calibration sweep's figure

demwarp's run glues the base, settles the column in the cylinder and writes that bed as a frame as the lift starts;
LIGGGHTS (``benchmarks/liggghts/repose/repose.in``) starts from exactly that frame: the same grains, the same glued base, the
cylinder (a 128-gon mesh of the same radius and height) lifted at the same speed for the same time and taken away,
the heap left to settle for as long as demwarp's settle ran, the same Δt. Both heaps are measured by the same
function (:func:`demwarp.analysis.angle_of_repose`, the scene's ``heap`` stage settings). What stays:
``benchmarks/liggghts/repose/`` (the deck, ``log.liggghts``, ``result.json`` with both engines' measures and
commands, and the heap's grains, ``final.npz``).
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
ROOT = HERE.parent
if str(ROOT) not in sys.path:
    sys.path.insert(0, str(ROOT))

SCENE = ROOT / "scenarios" / "validation" / "angle_of_repose.yaml"
RUN = ROOT / "runs" / "angle-of-repose"
LIG = ROOT / "benchmarks" / "liggghts" / "repose"
DECK = LIG / "repose.in"
SEGMENTS = 128  # the mesh cylinder's sides (its flats sit R(1 − cos(π/128)) = 3e-4 R inside the circle)


def _stage(scene, kind, nth=0):
    return [s for s in scene.stages if s.kind == kind][nth]


def _friction(scene, a, b):
    for it in scene.interactions:
        if set(it.between) == {a, b}:
            return it.friction, it.rolling_friction
    raise SystemExit(f"error: the scene has no interaction between {a} and {b}")


def cylinder_stl(path, radius, height, bottom=0.0, segments=SEGMENTS, layers=3):
    """An open tube (ASCII STL [m]) from z = ``bottom`` up ``height``: ``segments`` flat sides of ``layers`` rows of
    two triangles each."""
    phi = np.linspace(0.0, 2 * math.pi, segments + 1)
    z = np.linspace(bottom, bottom + height, layers + 1)
    out = ["solid cylinder"]

    def facet(a, b, c):
        n = np.cross(np.subtract(b, a), np.subtract(c, a))
        n = n / np.linalg.norm(n)
        out.append(f"facet normal {n[0]:.9e} {n[1]:.9e} {n[2]:.9e}\n outer loop")
        out.extend(f"  vertex {p[0]:.9e} {p[1]:.9e} {p[2]:.9e}" for p in (a, b, c))
        out.append(" endloop\nendfacet")

    for k in range(segments):
        for m in range(layers):
            p = [(radius * math.cos(phi[k + i]), radius * math.sin(phi[k + i]), z[m + j]) for j in (0, 1)
                 for i in (0, 1)]
            facet(p[0], p[1], p[3])
            facet(p[0], p[3], p[2])
    out.append("endsolid cylinder")
    pathlib.Path(path).write_text("\n".join(out) + "\n")


def glued_bed(run_dir):
    """demwarp's run: the grains as its lift starts (the move_wall stage's first frame: settled on the glued base),
    its scene, the stages' records and its heap's measures."""
    from demwarp.results import open_result

    path = pathlib.Path(run_dir) / "result.h5"
    if not path.is_file():
        raise SystemExit(f"error: no run at {path}: python -m demwarp.scenario {SCENE.relative_to(ROOT)} first")
    with open_result(path) as r:
        stages = r.stages
        lift = [v for k, v in stages.items() if k.endswith("_move_wall")]
        if not lift:
            raise SystemExit(f"error: {path} has no move_wall stage (finished)")
        frame = r.frame_near(float(lift[0]["t_start"]))
        final = r.frame(-1)
        return {"scene": r.scene, "stages": stages, "frame": frame, "final": final, "results": r.results,
                "density": r.grain_density()}


def write_data(path, frame, density, half_width, top):
    """The LIGGGHTS data file of the grains (type 1) of ``frame``, in a box ``half_width`` [m] wide about the axis."""
    x, v, w, r = frame["x"], frame["v"], frame["w"], frame["radius"]

    def f(a):
        return " ".join(repr(float(c)) for c in a)

    lines = ["demwarp glued bed for the heap", "", f"{len(r)} atoms", "2 atom types", "",
             f"{-half_width} {half_width} xlo xhi", f"{-half_width} {half_width} ylo yhi", f"-0.001 {top} zlo zhi",
             "", "Atoms", ""]
    lines += [f"{k + 1} 1 {float(2 * r[k])!r} {float(density)!r} {f(x[k])}" for k in range(len(r))]
    lines += ["", "Velocities", ""]
    lines += [f"{k + 1} {f(v[k])} {f(w[k])}" for k in range(len(r))]
    pathlib.Path(path).write_text("\n".join(lines) + "\n")


def read_dump(path):
    """x (N, 3) [m] and radius (N,) [m] of a write_dump custom file (id type x y z radius vx vy vz), by id."""
    rows = []
    lines = pathlib.Path(path).read_text().splitlines()
    start = next(k for k, line in enumerate(lines) if line.startswith("ITEM: ATOMS")) + 1
    for line in lines[start:]:
        if line.strip():
            rows.append([float(c) for c in line.split()])
    a = np.array(rows)
    a = a[np.argsort(a[:, 0])]
    return a[:, 2:5], a[:, 5], a[:, 6:9]


def heap_measures(x, radius, heap):
    """:func:`demwarp.analysis.angle_of_repose` with the scene's heap stage settings (on the floor)."""
    from demwarp import analysis
    from demwarp.config.scene import Container

    cell = heap.cell if heap.cell is not None else 2 * float(np.max(radius))
    return analysis.angle_of_repose(x, radius, Container(shape="floor", material="-"), cell=cell, sectors=heap.sectors,
                                    low=heap.low, high=heap.high)


def cmd_liggghts(args):
    run = glued_bed(args.run)
    scene = run["scene"]
    move = _stage(scene, "move_wall")
    settle = [v for k, v in run["stages"].items() if k.endswith("_settle")][-1]
    c, dt = scene.container, scene.time_step.seconds
    if dt is None or c.shape != "cylinder" or c.height is None:
        raise SystemExit("error: the twin needs time_step in seconds and a cylinder container with a height")
    mu_gg, mur_gg = _friction(scene, "sand", "sand")
    mu_gw, mur_gw = _friction(scene, "sand", "wall")
    glue = _stage(scene, "glue")
    var = {"DT": dt, "SKIN": scene.solver.skin, "GLUE": glue.below, "VLIFT": move.velocity[2],
           "LIFT": int(round(move.time / dt)), "SETTLE": int(settle["steps"]),
           "MU_GG": mu_gg, "MUR_GG": mur_gg, "MU_GW": mu_gw, "MUR_GW": mur_gw}
    with tempfile.TemporaryDirectory() as tmp:
        work = pathlib.Path(tmp)
        write_data(work / "heap.data", run["frame"], run["density"], half_width=0.06, top=2 * c.height + 0.05)
        cylinder_stl(work / "cylinder.stl", 0.5 * c.diameter, c.height, c.bottom)
        var.update({"DATA": "heap.data", "STL": "cylinder.stl", "FINAL": "final.dump"})
        cmd = ["liggghts", "-in", str(DECK), "-log", "log.liggghts"]
        for k, v in var.items():
            cmd += ["-var", k, repr(v) if isinstance(v, float) else str(v)]
        print("LIGGGHTS:", " ".join(cmd[:5]), f"({var['LIFT']} + {var['SETTLE']} steps)", flush=True)
        t0 = time.perf_counter()
        r = subprocess.run(cmd, cwd=work, capture_output=True, text=True, check=False)
        wall = time.perf_counter() - t0
        log = (work / "log.liggghts").read_text() if (work / "log.liggghts").is_file() else r.stdout
        (LIG / "log.liggghts").write_text("\n".join(line for line in log.splitlines() if "WARNING" not in line)
                                          + "\n")
        if r.returncode != 0 or not (work / "final.dump").is_file():
            raise SystemExit(f"error: LIGGGHTS failed ({r.returncode}): {r.stdout[-800:]}{r.stderr[-400:]}")
        x, radius, v = read_dump(work / "final.dump")
    np.savez_compressed(LIG / "final.npz", x=x, radius=radius, v=v)
    protocol = {k: var[k] for k in ("DT", "GLUE", "VLIFT", "LIFT", "SETTLE")}
    write_measures(run, {"wall_seconds": wall, "steps": var["LIFT"] + var["SETTLE"], "protocol": protocol})


def write_measures(run, liggghts_run):
    """Both heaps measured alike (the final frame of demwarp's run, LIGGGHTS' kept ``final.npz``) into
    ``result.json``, and printed; ``liggghts_run``: LIGGGHTS' wall time, steps and protocol."""
    heap = _stage(run["scene"], "heap")
    kept = np.load(LIG / "final.npz")
    x, radius, v = kept["x"], kept["radius"], kept["v"]
    ours = heap_measures(run["final"]["x"], run["final"]["radius"], heap)
    theirs = heap_measures(x, radius, heap)
    out = {"date": time.strftime("%Y-%m-%d"), "machine": "this project's 2-core CPU machine, one core each",
           "demwarp": {**ours, "command": f"python -m demwarp.scenario {SCENE.relative_to(ROOT)} --device cpu",
                       "results_h5": run["results"].get("angle_of_repose")},
           "liggghts": {**theirs, "command": "python benchmarks/repose_vs_liggghts.py liggghts",
                        "wall_seconds": liggghts_run["wall_seconds"], "steps": liggghts_run["steps"],
                        "translational_speed_max": float(np.max(np.linalg.norm(v, axis=1)))},
           "protocol": liggghts_run["protocol"], "grains": int(len(radius))}
    (LIG / "result.json").write_text(json.dumps(out, indent=1) + "\n")
    for name in ("demwarp", "liggghts"):
        m = out[name]
        print(f"{name:9s} angle of repose {m['angle_of_repose']:.2f} ± {m['angle_of_repose_sd']:.2f}°, atan(H/R) "
              f"{m['angle_height_ratio']:.2f}°, H {1e3 * m['heap_height']:.2f} mm, R {1e3 * m['heap_radius']:.2f} mm")
    print(f"wrote {LIG / 'result.json'} (LIGGGHTS {liggghts_run['wall_seconds']:.0f} s)")


def cmd_measure(args):
    """Both heaps measured again (after a change of the analysis) from the kept LIGGGHTS heap, without its run."""
    old = json.loads((LIG / "result.json").read_text())
    write_measures(glued_bed(args.run), {"wall_seconds": old["liggghts"]["wall_seconds"],
                                         "steps": old["liggghts"]["steps"], "protocol": old["protocol"]})


def cmd_calibration(args):
    """The calibration sweep's angles against μ and μ_r (its table.csv), the study's choice marked."""
    import csv

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    table = pathlib.Path(args.table)
    if not table.is_file():
        raise SystemExit(f"error: no sweep table at {table}: python -m demwarp.sweep "
                         f"scenarios/validation/sweep_repose_calibration.yaml first")
    rows = [r for r in csv.DictReader(table.open()) if r.get("status") == "ok" and r.get("angle_of_repose")]
    if not rows:
        raise SystemExit(f"error: {table} holds no finished run yet")
    mu = np.array([float(r["set:interactions.0.friction"]) for r in rows])
    mur = np.array([float(r["set:interactions.0.rolling_friction"]) for r in rows])
    angle = np.array([float(r["angle_of_repose"]) for r in rows])
    spread = np.array([float(r.get("angle_of_repose_sd") or "nan") for r in rows])
    fig, ax = plt.subplots(figsize=(5.5, 4))
    for value in sorted(set(mur)):
        sel = mur == value
        order = np.argsort(mu[sel])
        ax.errorbar(mu[sel][order], angle[sel][order], yerr=spread[sel][order], marker="o", capsize=3,
                    label=f"μ_r = {value:g}")
    study = (mu == 0.52) & (mur == 0.3)
    if study.any():
        ax.plot(mu[study], angle[study], "k*", ms=14, label="the study's choice (μ 0.52, μ_r 0.3)")
    ax.set_xlabel("sand-sand sliding friction μ")
    ax.set_ylabel("angle of repose [°] (flank fit; bars: spread over sectors)")
    ax.legend(fontsize=8)
    ax.set_title(f"lifted-cylinder heap, {len(rows)} of 9 runs", fontsize=9)
    out = pathlib.Path(args.figure)
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.tight_layout()
    fig.savefig(out, dpi=130)
    for a, b, c, s in sorted(zip(mu, mur, angle, spread)):
        print(f"mu {a:g}  mu_r {b:g}  angle {c:.2f} ± {s:.2f}°")
    print(f"wrote {out}")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    sub = ap.add_subparsers(dest="cmd", required=True)
    p = sub.add_parser("liggghts", help="LIGGGHTS' heap from demwarp's glued bed, and both engines' measures")
    p.add_argument("--run", default=str(RUN), help="demwarp's run folder (default runs/angle-of-repose)")
    p = sub.add_parser("measure", help="both heaps measured again from the kept LIGGGHTS heap (no LIGGGHTS run)")
    p.add_argument("--run", default=str(RUN), help="demwarp's run folder (default runs/angle-of-repose)")
    p = sub.add_parser("calibration", help="the calibration sweep's figure (the angle against mu and mu_r)")
    p.add_argument("--table", default=str(ROOT / "runs" / "repose-calibration" / "table.csv"))
    p.add_argument("--figure", default=str(ROOT / "docs" / "figures" / "repose_calibration.png"))
    args = ap.parse_args(argv)
    {"liggghts": cmd_liggghts, "measure": cmd_measure, "calibration": cmd_calibration}[args.cmd](args)


if __name__ == "__main__":
    main()
