"""Run time against error (issue 6), run by hand:

    python benchmarks/accuracy.py [--device cpu] [--quick]

The standard impact: four copies of the benchmarks' settled tile side by side (5176 study grains, Table I sizes,
Tables II-III materials, in a 20 mm steel box, 13 mm deep) struck by a 6 mm steel sphere from h = 10 cm
(V_p = 1.40 m/s); relax 2 ms, then 12 ms of impact. The reference is float64 at Δt = 0.0125 T_R; the convergence runs (0.025, 0.05 T_R) show that halving
the step changes nothing measurable there. Each variant is timed (wall time of the whole run, warm kernel cache)
and compared with the reference on the penetration depth δ, the slow-down time t_20 (from contact until the
speed is below 20 % of V_p: the projectile then sinks slowly on, so the rest time t_c lies beyond the window and
t_20 stands for it), the peak deceleration, the rebound, the crater diameter D_c and the trajectory z_p(t)
(relative L2 over the impact). Variants: time step
0.05-0.3 T_R, float32, softened grains (E/10, E/100, the step following T_R), the neighbour skin, the reordering
policy, and the rolling model. A run whose only change is one grain moved by 1 nm measures the noise floor of
the measures (granular dynamics amplify any difference: below that floor a variant's error means nothing).

Writes ``benchmarks/results/accuracy_<device>_<date>.json`` and ``docs/accuracy_pareto.png``.
"""

from __future__ import annotations

import argparse
import datetime
import json
import pathlib
import sys
import tempfile
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
try:
    import demwarp.kernels  # noqa: F401  (installed, or on PYTHONPATH with its kernels)
except ImportError:
    sys.path.insert(0, str(HERE.parent))

SCENE = """
name: accuracy
precision: float64
seed: 1
gravity: [0.0, 0.0, -9.81]
time_step: {rayleigh_fraction: 0.1}
materials:
  sand:  {youngs_modulus: 1.0e8,  poisson_ratio: 0.3, density: 2600}
  steel: {youngs_modulus: 2.0e10, poisson_ratio: 0.3, density: 7865}
  wall:  {youngs_modulus: 2.0e11, poisson_ratio: 0.3, density: 7865}
interactions:
  - {between: [sand, sand],  restitution: 0.6, friction: 0.52, rolling_friction: 0.3}
  - {between: [sand, steel], restitution: 0.6, friction: 0.5,  rolling_friction: 0.05}
  - {between: [sand, wall],  restitution: 0.6, friction: 0.5,  rolling_friction: 0.05}
  - {between: [steel, wall], restitution: 0.6, friction: 0.5,  rolling_friction: 0.05}
contact: {rolling_model: epsd2}
container: {shape: box, size: [0.02001, 0.02001], material: wall}
grains: {file: tile.csv, material: sand}
solver: {skin: 0.0003}
stages:
  - relax: {time: 0.002}
  - impact:
      projectile: {material: steel, diameter: 0.006, drop_height: 0.1}
      duration: 0.012
output: {observables_every: 1000, projectile_every: 5, vtk: false}
"""

REFERENCE = ("reference (f64, 0.0125 T_R)", ["time_step={rayleigh_fraction: 0.0125}"])
CONVERGENCE = [("0.025 T_R", ["time_step={rayleigh_fraction: 0.025}"]),
               ("0.05 T_R", ["time_step={rayleigh_fraction: 0.05}"])]
VARIANTS = [
    ("0.1 T_R (default)", []),
    ("0.2 T_R", ["time_step={rayleigh_fraction: 0.2}"]),
    ("0.3 T_R", ["time_step={rayleigh_fraction: 0.3}"]),
    ("float32, 0.1 T_R", ["precision=float32"]),
    ("float32, 0.2 T_R", ["precision=float32", "time_step={rayleigh_fraction: 0.2}"]),
    ("E/10, 0.1 T_R", ["materials.sand.youngs_modulus=1.0e7"]),
    ("E/100, 0.1 T_R", ["materials.sand.youngs_modulus=1.0e6"]),
    ("E/10, float32, 0.2 T_R", ["materials.sand.youngs_modulus=1.0e7", "precision=float32",
                                "time_step={rayleigh_fraction: 0.2}"]),
    ("one grain moved 1 nm", ["grains.file=tile_perturbed.csv"]),
    ("skin 0.1 mm", ["solver.skin=0.0001"]),
    ("skin 0.6 mm", ["solver.skin=0.0006"]),
    ("no reordering", ["solver.reorder_every=0"]),
    ("full pair list", ["solver.pair_list=full"]),
    ("half pair list", ["solver.pair_list=half"]),
    ("rolling CDT", ["contact.rolling_model=cdt"]),
    ("no rolling resistance", ["contact.rolling_model=none"]),
]
MEASURES = ("penetration_depth", "stopping_time", "first_stop_time", "peak_deceleration", "rebound", "crater_diameter")
RELATIVE = ("penetration_depth", "slowdown_time", "peak_deceleration", "crater_diameter")


def run(label, overrides, device, workdir):
    from demwarp.config import load_scene_text
    from demwarp.results import open_result
    from demwarp.scenario import run_scene

    out = workdir / label.replace(" ", "_").replace("/", "_").replace(",", "").replace("(", "").replace(")", "")
    scene = load_scene_text(SCENE, overrides=[*overrides, f"output.directory={out}"],
                            source=str(workdir / "accuracy.yaml"), base_dir=str(workdir))
    t = time.perf_counter()
    run_scene(scene, device=device, quiet=True)
    wall = time.perf_counter() - t
    with open_result(out) as r:
        res = r.results
        tr = r.trajectory()
        steps = sum(int(st.get("steps", 0)) for st in r.stages.values())
    return {"label": label, "overrides": overrides, "wall_s": wall, "steps": steps,
            **{k: float(res.get(k, np.nan)) for k in MEASURES},
            "slowdown_time": _slowdown_time(tr.time, tr.velocity_y),
            "traj_t": tr.time, "traj_z": tr.position[:, 2]}


def _slowdown_time(t, vy, fraction=0.2):
    """Time [s] from the first contact until the projectile is slower than ``fraction`` of its impact speed (a
    stopping time the 12 ms window always contains: the projectile then sinks slowly, t_c lies beyond it)."""
    slow = np.nonzero(np.abs(vy) < fraction * abs(vy[0]))[0]
    return float(t[slow[0]]) if slow.size else float("nan")


def compare(ref, r):
    err = {}
    for k in RELATIVE:
        a, b = ref[k], r[k]
        err[k] = abs(b - a) / abs(a) if np.isfinite(a) and np.isfinite(b) and a != 0 else float("nan")
    err["rebound_abs_m"] = abs(r["rebound"] - ref["rebound"])  # (the reference's rebound may be 0)
    t_end = min(ref["traj_t"][-1], r["traj_t"][-1])
    t = ref["traj_t"][ref["traj_t"] <= t_end]
    z_ref = ref["traj_z"][: len(t)]
    z = np.interp(t, r["traj_t"], r["traj_z"])
    depth = z_ref[0] - z_ref  # displacement from the contact point
    err["trajectory_L2"] = float(np.linalg.norm(z - z_ref) / np.linalg.norm(depth)) if np.any(depth) else float("nan")
    return err


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--device", default="cpu")
    p.add_argument("--quick", action="store_true", help="reference at 0.025 T_R and fewer variants (a smoke run)")
    p.add_argument("--out", default=str(HERE / "results"))
    p.add_argument("--plot", default=str(HERE.parent / "docs" / "accuracy_pareto.png"))
    p.add_argument("--replot", metavar="JSON", help="only redraw the plot from an earlier run's JSON")
    a = p.parse_args(argv)
    if a.replot:
        replot(a.replot, a.plot)
        return
    from demwarp.core.grains import GrainSet, write_grain_csv
    from demwarp.core.simulation import init_warp

    wp = init_warp()
    work = pathlib.Path(tempfile.mkdtemp(prefix="demwarp-accuracy-"))
    sys.path.insert(0, str(HERE))
    from throughput import stacked_bed

    bed, width, _ = stacked_bed(4 * 1294, HERE / "data" / "tile.npz")
    assert abs(width - 0.020) < 1e-9, width
    n = bed.count
    for name, shift in (("tile.csv", 0.0), ("tile_perturbed.csv", 1e-9)):
        x = bed.position.copy()
        x[0, 0] += shift
        write_grain_csv(work / name, GrainSet(position=x, radius=bed.radius, material=np.zeros(n, dtype=np.int32),
                                              velocity=np.zeros((n, 3)), angular_velocity=np.zeros((n, 3))), ("sand",))
    reference, convergence, variants = REFERENCE, CONVERGENCE, VARIANTS
    if a.quick:
        reference, convergence, variants = CONVERGENCE[0], [], VARIANTS[:2]
    run("warm-up", ["stages.impact.duration=0.0005", "stages.relax.time=0.0001"], a.device, work)  # compile
    ref = run(reference[0], reference[1], a.device, work)
    rows = []
    for label, ov in [*convergence, *variants]:
        r = run(label, ov, a.device, work)
        r["error"] = compare(ref, r)
        r["speedup"] = ref["wall_s"] / r["wall_s"]
        rows.append(r)
        e = r["error"]
        print(f"{label:>28}: {r['wall_s']:7.1f} s  δ {e['penetration_depth']:.2e}  t_20 {e['slowdown_time']:.2e}  "
              f"a_peak {e['peak_deceleration']:.2e}  rebound ±{e['rebound_abs_m'] * 1e6:.1f} µm  "
              f"D_c {e['crater_diameter']:.2e}  z(t) L2 {e['trajectory_L2']:.2e}", flush=True)
    print(f"reference: {ref['wall_s']:.1f} s, δ = {ref['penetration_depth'] * 1e3:.4f} mm (at 12 ms), t_20 "
          f"{ref['slowdown_time'] * 1e3:.3f} ms, a_peak {ref['peak_deceleration']:.1f} m/s², rebound "
          f"{ref['rebound'] * 1e6:.1f} µm, D_c {ref['crater_diameter'] * 1e3:.2f} mm")
    date = datetime.date.today().isoformat()
    dev = wp.get_device(a.device)
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)

    def clean(r):
        return {k: v for k, v in r.items() if not k.startswith("traj_")}

    path = out / f"accuracy_{'cuda' if dev.is_cuda else 'cpu'}_{date}.json"
    path.write_text(json.dumps({"meta": {"date": date, "device_name": dev.name, "grains": n,
                                         "command": " ".join(["python", "benchmarks/accuracy.py", *sys.argv[1:]])},
                                "reference": clean(ref), "runs": [clean(r) for r in rows]}, indent=1))
    print(f"wrote {path}")
    plot_pareto(clean(ref), [clean(r) for r in rows], n, dev.name, a.plot)


def plot_pareto(ref, rows, grains, device_name, path):
    """Run time against the trajectory error, one point per variant; the 1 nm run marks the noise floor."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.8, 4.6), constrained_layout=True)
    for r in rows:
        err = max(r["error"]["trajectory_L2"], 1e-7)
        ax.plot(r["wall_s"], err, "o")
        ax.annotate(r["label"], (r["wall_s"], err), fontsize=7, xytext=(4, 2), textcoords="offset points")
    floor = [r["error"]["trajectory_L2"] for r in rows if "1 nm" in r["label"]]
    if floor:
        ax.axhline(floor[0], color="0.5", ls="--", lw=0.8, label="noise floor (one grain moved 1 nm)")
    ax.axvline(ref["wall_s"], color="0.6", ls=":", label="reference run time")
    ax.set(xscale="log", yscale="log", xlabel=f"run time (s, {device_name})",
           ylabel="projectile trajectory error (relative L2)", title=f"run time against error ({grains} grains)")
    ax.legend(fontsize="small", loc="upper right")
    pathlib.Path(path).parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=140)
    print(f"wrote {path}")


def replot(json_path, path):
    """Redraw the plot from a JSON this script wrote (``--replot``)."""
    data = json.loads(pathlib.Path(json_path).read_text())
    plot_pareto(data["reference"], data["runs"], data["meta"].get("grains", 5176), data["meta"]["device_name"], path)


if __name__ == "__main__":
    main()
