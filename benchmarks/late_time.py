"""Late time: the projectile's approach to rest and a bed's settle in each precision (issue 18), run by hand:

    python benchmarks/late_time.py --device cuda:0                 # the standard case (~3e4 grains, 0.1 s)
    python benchmarks/late_time.py --device cpu --quick            # a smaller bed and window (a CPU smoke run)

**Impact.** Mirrored copies of the benchmarks' settled tile (``throughput.stacked_bed``: study grains, Table I
sizes, 13 mm deep; about 3.2e4 grains in a 50 mm steel box), relaxed 5 ms, struck by a 5 mm steel sphere from
h = 5 cm (V_p = 0.99 m/s), Hertz + history + EPSD2, Δt = 8e-7 s, for 0.1 s: the sphere stops within about 30 ms
and then rests (or, where the precision cannot represent slow motion, hovers). The stage does not end at rest
(``rest_time`` longer than the window), so every run covers the same window. Each precision runs R realisations:
the same bed with one grain moved by 1 nm (none in the first), so that float64's own spread sets the tolerance.

Measured per run: δ, the final depth, the rebound z(end) − min z, t_c three ways (``first_stop_time``: the first
V_z ≥ 0; ``final_stop_time``: V_z's zero once the speed stays below 1 % of V_p; ``stopping_time``: until the speed
stays below 1 mm/s), the instant the speed stays below 1 % of V_p, and the projectile's
position-velocity consistency over the second half of the window: Δz against ∫V_z dt (trapezoids of the
recorded samples). A precision that loses slow motion moves less than its velocity says.

**Settle.** A generated bed (2e4 grains, Table I sizes, the study's friction) in a 30 mm steel cylinder settles
until its kinetic energy per grain is below 1e-12 J (r.m.s. speed about 1 mm/s; the study's scenes stop at 1e-10 J)
or for 0.4 s, and is trimmed: the settle's steps, its final kinetic energy
per grain, and the bulk and core packing fractions, per precision and seed.

Writes ``benchmarks/results/late_time_<device>_<date>.json`` (or ``--out DIR``).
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

MATERIALS = """
materials:
  sand:  {{youngs_modulus: 1.0e8,  poisson_ratio: 0.3, density: 2600}}
  steel: {{youngs_modulus: 2.0e10, poisson_ratio: 0.3, density: 7865}}
  wall:  {{youngs_modulus: 2.0e11, poisson_ratio: 0.3, density: 7865}}
interactions:
  - {{between: [sand, sand],  restitution: 0.6, friction: 0.52, rolling_friction: 0.3}}
  - {{between: [sand, steel], restitution: 0.6, friction: 0.5,  rolling_friction: 0.05}}
  - {{between: [sand, wall],  restitution: 0.6, friction: 0.5,  rolling_friction: 0.05}}
  - {{between: [steel, wall], restitution: 0.6, friction: 0.5,  rolling_friction: 0.05}}
contact: {{rolling_model: epsd2}}
"""
IMPACT_SCENE = """
name: late-time
precision: float64
seed: 1
gravity: [0.0, 0.0, -9.81]
time_step: 8.0e-7
""" + MATERIALS + """
container: {{shape: box, size: [{width}, {width}], material: wall}}
grains: {{file: {bed}, material: sand}}
solver: {{skin: 0.0003}}
stages:
  - relax: {{time: 0.005}}
  - impact:
      projectile: {{material: steel, diameter: {diameter}, drop_height: {drop_height}}}
      duration: {duration}
      rest_time: 10.0
output: {{observables_every: 5000, projectile_every: 25, snapshot_every: 0, vtk: false}}
"""
SETTLE_SCENE = """
name: late-time-settle
precision: float64
seed: 1
gravity: [0.0, 0.0, -9.81]
time_step: 8.0e-7
""" + MATERIALS + """
container: {{shape: cylinder, diameter: {diameter}, material: wall}}
grains:
  material: sand
  count: {count}
  diameters: [0.0006, 0.0008, 0.0010, 0.0012, 0.0014]
  weights:   [21524, 128125, 643002, 128053, 21421]
solver: {{skin: 0.0003}}
stages:
  - settle: {{max_time: {max_time}, kinetic_energy_per_grain: {kinetic_energy}, check_every: 0.005}}
  - trim: {{}}
output: {{observables_every: 5000, snapshot_every: 0, vtk: false}}
"""
#: the variants compared, by label: their scene overrides
VARIANTS = {"float64": ["precision=float64"], "mixed": ["precision=mixed"],
            "mixed-rounded": ["precision=mixed", "solver.contact_positions=rounded"], "float32": ["precision=float32"]}
PRECISIONS = ("float64", "mixed", "mixed-rounded", "float32")
REST_SPEED = 1e-3  # m/s, the impact stage's default
STANDARD = {"grains": 30000, "diameter": 0.005, "drop_height": 0.05, "duration": 0.1, "realisations": 3,
            "settle_grains": 20000, "settle_diameter": 0.03, "settle_max_time": 0.4, "settle_kinetic_energy": 1e-12,
            "settle_seeds": 2}
QUICK = {"grains": 2500, "diameter": 0.004, "drop_height": 0.05, "duration": 0.06, "realisations": 2,
         "settle_grains": 1500, "settle_diameter": 0.02, "settle_max_time": 0.15, "settle_seeds": 1}


def write_beds(work, n_target, realisations):
    """The tile bed as CSV files: realisation 0 as it is, realisation k with grain 97 k moved by 1 nm in x.
    Returns (file names, box width [m], grain count)."""
    from throughput import stacked_bed

    from demwarp.core.grains import GrainSet, write_grain_csv

    bed, width, _ = stacked_bed(n_target, HERE / "data" / "tile.npz")
    n = bed.count
    names = []
    for k in range(realisations):
        x = bed.position.copy()
        if k:
            x[(97 * k) % n, 0] += 1e-9
        name = f"bed_{k}.csv"
        write_grain_csv(work / name, GrainSet(position=x, radius=bed.radius, material=np.zeros(n, dtype=np.int32),
                                              velocity=np.zeros((n, 3)), angular_velocity=np.zeros((n, 3))),
                        ("sand",))
        names.append(name)
    return names, width, n


def late_measures(time_s, position, velocity, v_p, t_contact) -> dict:
    """t_c at 1 % of V_p and the second half's position-velocity consistency, from the projectile's samples."""
    t, z, vz = np.asarray(time_s), np.asarray(position)[:, 2], np.asarray(velocity)[:, 2]
    speed = np.linalg.norm(velocity, axis=1)
    after = t >= t_contact
    fast = np.nonzero(after & (speed >= 0.01 * v_p))[0]
    t_c1 = float(t[fast[-1] + 1] - t_contact) if fast.size and fast[-1] + 1 < len(t) else float("nan")
    half = t >= 0.5 * (t_contact + t[-1])
    th, zh, vh = t[half], z[half], vz[half]
    moved = float(zh[-1] - zh[0])
    integral = float(np.sum(0.5 * (vh[1:] + vh[:-1]) * np.diff(th)))
    return {"stopping_time_1pc": t_c1, "late_dz_m": moved, "late_int_vz_dt_m": integral,
            "late_mean_vz_m_s": float(np.mean(vh)), "late_window_s": float(th[-1] - th[0])}


def run_impact(precision, bed, width, cfg, device, work):
    from demwarp.config import load_scene_text
    from demwarp.results import open_result
    from demwarp.scenario import run_scene

    out = work / f"impact_{precision}_{pathlib.Path(bed).stem}"
    text = IMPACT_SCENE.format(width=width + 1e-5, bed=bed, diameter=cfg["diameter"], drop_height=cfg["drop_height"],
                               duration=cfg["duration"])
    scene = load_scene_text(text, overrides=[*VARIANTS[precision], f"output.directory={out}"],
                            source=str(work / "late_time.yaml"), base_dir=str(work))
    t0 = time.perf_counter()
    run_scene(scene, device=device, quiet=True)
    wall = time.perf_counter() - t0
    with open_result(out) as r:
        res = dict(r.results)
        series = r.projectile_series()
    v_p = float(np.sqrt(2 * 9.81 * cfg["drop_height"]))
    late = late_measures(series["time"], series["position"], series["velocity"], v_p,
                         res["t_contact"])
    keys = ("penetration_depth", "final_depth", "rebound", "first_stop_time", "final_stop_time", "stopping_time",
            "peak_deceleration")
    return {"precision": precision, "bed": bed, "wall_s": wall, **{k: float(res.get(k, np.nan)) for k in keys}, **late}


def run_settle(precision, seed, cfg, device, work):
    from demwarp.config import load_scene_text
    from demwarp.results import open_result
    from demwarp.scenario import run_scene

    out = work / f"settle_{precision}_{seed}"
    text = SETTLE_SCENE.format(diameter=cfg["settle_diameter"], count=cfg["settle_grains"],
                               max_time=cfg["settle_max_time"], kinetic_energy=cfg["settle_kinetic_energy"])
    scene = load_scene_text(text, overrides=[*VARIANTS[precision], f"seed={seed}", f"output.directory={out}"],
                            source=str(work / "settle.yaml"), base_dir=str(work))
    t0 = time.perf_counter()
    run_scene(scene, device=device, quiet=True)
    wall = time.perf_counter() - t0
    with open_result(out) as r:
        stages = {k: dict(v) for k, v in r.stages.items()}
    settle = next(v for k, v in stages.items() if k.endswith("settle"))
    trim = next(v for k, v in stages.items() if k.endswith("trim"))
    pick = ("steps", "kinetic_energy_per_grain", "settled", "surface_height", "packing_fraction",
            "packing_fraction_core", "removed")
    row = {"precision": precision, "seed": seed, "wall_s": wall, "steps": int(settle["steps"])}
    for src in (settle, trim):
        row.update({k: _plain(v) for k, v in src.items() if k in pick and k != "steps"})
    return row


def _plain(v):
    v = np.asarray(v)
    return v.item() if v.size == 1 else v.tolist()


def spread(rows, key):
    """(min, max) of a measure over a precision's realisations."""
    vals = np.array([r[key] for r in rows], dtype=float)
    return float(np.nanmin(vals)) if np.isfinite(vals).any() else float("nan"), \
        float(np.nanmax(vals)) if np.isfinite(vals).any() else float("nan")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--device", default="cuda:0")
    p.add_argument("--quick", action="store_true", help="a smaller bed, window and settle (a CPU smoke run)")
    p.add_argument("--precision", nargs="+", default=list(PRECISIONS), choices=PRECISIONS)
    p.add_argument("--parts", nargs="+", default=["impact", "settle"], choices=["impact", "settle"])
    p.add_argument("--realisations", type=int, help="beds per precision (default 3; --quick 2)")
    p.add_argument("--first", type=int, default=0, help="the first realisation to run (more beds for the spread)")
    p.add_argument("--out", default=str(HERE / "results"))
    a = p.parse_args(argv)
    cfg = dict(QUICK if a.quick else STANDARD)
    if a.realisations:
        cfg["realisations"] = a.realisations
    from demwarp.core.simulation import init_warp

    wp = init_warp()
    sys.path.insert(0, str(HERE))
    work = pathlib.Path(tempfile.mkdtemp(prefix="demwarp-late-"))
    dev = wp.get_device(a.device)
    date = datetime.date.today().isoformat()
    meta = {"date": date, "device_name": dev.name, "device": a.device, "config": cfg,
            "command": " ".join(["python", "benchmarks/late_time.py", *(argv if argv is not None else sys.argv[1:])])}
    result = {"meta": meta, "impact": [], "settle": []}
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    tag = ("_quick" if a.quick else "") + (f"_from{a.first}" if a.first else "") + \
        ("" if a.precision == list(PRECISIONS) else "_" + "_".join(a.precision))
    path = out / f"late_time_{'cuda' if dev.is_cuda else 'cpu'}_{date}{tag}.json"

    def save():
        path.write_text(json.dumps(result, indent=1))

    if "impact" in a.parts:
        beds, width, n = write_beds(work, cfg["grains"], cfg["realisations"])
        meta["impact_grains"] = n
        for bed in beds[a.first:]:  # realisation by realisation, so that an interrupted run has every precision of a bed
            for prec in a.precision:
                r = run_impact(prec, bed, width, cfg, a.device, work)
                result["impact"].append(r)
                save()
                print(f"impact {prec:8s} {bed}: {r['wall_s']:6.1f} s  δ {r['penetration_depth'] * 1e3:.4f} mm  final "
                      f"{r['final_depth'] * 1e3:.4f} mm  rebound {r['rebound'] * 1e6:8.3f} µm  t_first "
                      f"{r['first_stop_time'] * 1e3:.2f} ms  t_c(final) {r['final_stop_time'] * 1e3:.2f} ms  t_c(1 mm/s) {r['stopping_time'] * 1e3:.2f} ms  "
                      f"t_c(1 %) {r['stopping_time_1pc'] * 1e3:.2f} ms  late Δz {r['late_dz_m'] * 1e6:9.3f} µm  "
                      f"∫v dt {r['late_int_vz_dt_m'] * 1e6:9.3f} µm", flush=True)
    if "settle" in a.parts:
        for seed in range(1, cfg["settle_seeds"] + 1):
            for prec in a.precision:
                r = run_settle(prec, seed, cfg, a.device, work)
                result["settle"].append(r)
                save()
                print(f"settle {prec:8s} seed {seed}: {r['wall_s']:6.1f} s  {r.get('steps')} steps  KE/grain "
                      f"{r.get('kinetic_energy_per_grain', float('nan')):.3e} J  settled {r.get('settled')}  φ "
                      f"{r.get('packing_fraction', float('nan')):.4f} (core {r.get('packing_fraction_core', 0):.4f})  "
                      f"surface {r.get('surface_height', float('nan')) * 1e3:.3f} mm", flush=True)
    summary = {}
    for prec in a.precision:
        rows = [r for r in result["impact"] if r["precision"] == prec]
        if rows:
            summary[prec] = {k: spread(rows, k) for k in ("penetration_depth", "final_depth", "rebound",
                                                           "first_stop_time", "final_stop_time", "stopping_time",
                                                           "stopping_time_1pc",
                                                           "late_dz_m", "late_int_vz_dt_m")}
    result["summary"] = summary
    save()
    for prec, s in summary.items():
        print(prec, {k: [f"{x:.4g}" for x in v] for k, v in s.items()})
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
