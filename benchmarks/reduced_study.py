"""The study's claims at reduced scale, demwarp and LIGGGHTS 3.8 side by side on the CPU (issue 33).

One bed, both engines, the same cases, the same analysis:

    python -m demwarp.scenario scenarios/reduced/bed.yaml                 # the bed (demwarp's settle, trim, relax)
    python benchmarks/reduced_study.py bed-file                           # its last frame: benchmarks/data/reduced_bed.h5
    python -m demwarp.sweep scenarios/reduced/study_reduced.yaml --scheduler serial --max-time 3000 \\
        --skip-done docs/study/reduced/demwarp.csv                       # demwarp's impacts, in slots
    python benchmarks/reduced_study.py liggghts --max-time 3000           # LIGGGHTS' impacts, the same list, in slots
    python benchmarks/reduced_study.py table                              # both engines' runs measured alike
    python benchmarks/reduced_study.py claims                             # docs/study/reduced/claims.md (.json), figures

**The LIGGGHTS twin.** Each run of the sweep (its run id, its overrides) becomes one LIGGGHTS run of the deck
``benchmarks/liggghts/reduced/impact.in``: the bed's grains as they are in ``benchmarks/data/reduced_bed.h5`` (no
contact history, as demwarp's impact scene reads them), the projectile just above the surface at the point, with
V_p = sqrt(2 g h) and the spin the run asks, held while the bed relaxes as long as demwarp's relax stage, then the
impact window of demwarp's stage (a fixed 60 ms), the projectile dumped every as many steps as demwarp samples
it. What stays of a run: ``benchmarks/liggghts/reduced/runs/<run>/`` with the LIGGGHTS log (the thermo lines),
its measures (``run.json``, of the full series and the final grains) and the projectile's series every tenth
sample (``projectile.npz``).

**The analysis** (:func:`measure`), the same for both engines: the measures of
:func:`demwarp.analysis.projectile_metrics` (δ, rebound, the stopping times, the peak deceleration) from the
projectile's samples, the surface height of the bed file (:func:`demwarp.analysis.flat_surface_height`), the
crater diameter from the final grains (:func:`demwarp.analysis.crater_profile`: at the ejecta's crest and, since
2026-12-24, where the surface comes back to its height, :func:`demwarp.analysis.crater_level_diameter`), the instant the speed stays below
1 % of V_p, and the projectile's horizontal speed from 15 to 50 ms after contact (mean and largest).
Tables: ``docs/study/reduced/demwarp.csv`` and ``benchmarks/liggghts/reduced/results.csv``.
"""

from __future__ import annotations

import argparse
import csv
import datetime
import json
import math
import pathlib
import shutil
import subprocess
import sys
import time

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
ROOT = HERE.parent
try:
    import demwarp.kernels  # noqa: F401
except ImportError:
    sys.path.insert(0, str(ROOT))

SWEEP = ROOT / "scenarios" / "reduced" / "study_reduced.yaml"
BED = ROOT / "benchmarks" / "data" / "reduced_bed.h5"
LIG = ROOT / "benchmarks" / "liggghts" / "reduced"
DECK = LIG / "impact.in"
DOCS = ROOT / "docs" / "study" / "reduced"
DEMWARP_TABLE = DOCS / "demwarp.csv"
LIGGGHTS_TABLE = LIG / "results.csv"
#: the window of the projectile's horizontal speed, from the first contact [s]
LATERAL_WINDOW = (0.015, 0.05)
#: a LIGGGHTS run keeps its projectile series every this many samples (its measures come from the full series)
KEEP_EVERY = 10
#: LIGGGHTS atom types: grains, the projectile (walls are type 3 in the deck)
SAND, STEEL = 1, 2


# ------------------------------------------------------------------------------------------------ the cases
def cases(sweep_path=None):
    """The sweep's impact runs as dicts: ``run`` (the sweep's run id), ``overrides``, ``scene`` (validated)."""
    from demwarp.config import validate
    from demwarp.sweep import load_sweep, plan

    sweep_path = pathlib.Path(sweep_path or SWEEP)
    sweep = load_sweep(sweep_path)
    _beds, jobs = plan(sweep)
    out = []
    for job in jobs:
        if job.get("status") == "invalid":
            raise SystemExit(f"error: run {job['id']} of {sweep_path}: {job['error']}")
        scene = validate(job["scene"], source=str(sweep_path), base_dir=str(sweep_path.parent))
        out.append({"run": job["id"], "overrides": job["overrides"], "scene": scene, "dir": job["dir"]})
    return out


def _stage(scene, kind):
    return next(s for s in scene.stages if s.kind == kind)


def _friction(scene, a, b):
    pair = next(i for i in scene.interactions if set(i.between) == {a, b})
    return pair.friction, pair.rolling_friction


def describe(case) -> dict:
    """A case's columns for the tables: h, the point, the spin ratio, the grain-grain and grain-steel friction."""
    spec = _stage(case["scene"], "impact").projectile
    mu_gg, mur_gg = _friction(case["scene"], "sand", "sand")
    mu_gs, _ = _friction(case["scene"], "sand", "steel")
    return {"run": case["run"], "pair_history": case["scene"].contact.pair_history, "drop_height": spec.drop_height,
            "impact_x": spec.position[0],
            "impact_y": spec.position[1], "spin_ratio": spec.spin_ratio or 0.0, "friction_sand_sand": mu_gg,
            "rolling_friction_sand_sand": mur_gg, "friction_sand_steel": mu_gs}


def read_bed(path=BED) -> dict:
    """The bed's grains (the last frame of its result.h5): x, v, w (N, 3) [m, m/s, rad/s], radius (N,) [m],
    density [kg/m³], container, and its surface height [m] (:func:`surface_height`)."""
    from demwarp.results import open_result

    if not pathlib.Path(path).is_file():
        raise SystemExit(f"error: no bed at {path}: run python -m demwarp.scenario scenarios/reduced/bed.yaml first")
    with open_result(path) as r:
        f = r.frame(-1)
        bed = {"x": f["x"], "v": f["v"], "w": f["w"], "radius": f["radius"], "density": r.grain_density(),
               "container": r.container, "grains": len(f["radius"]),
               "packing_fraction": r.results.get("packing_fraction", math.nan),
               "packing_fraction_core": r.results.get("packing_fraction_core", math.nan)}
    bed["surface"] = surface_height(bed["x"], bed["radius"], bed["container"])
    return bed


def surface_height(x, radius, container) -> float:
    """z_s [m] of a bed, as demwarp's impact stage measures it on a bed without a trim."""
    from demwarp import analysis

    d_max = 2 * float(np.max(radius))
    return analysis.flat_surface_height(x, radius, container, 2 * d_max, d_max)


# ------------------------------------------------------------------------------------------------ the analysis
def measure(time, position, velocity, contact_force, *, surface, radius, mass, gravity, rest_speed,
            grains_x, grains_radius, container, centre) -> dict:
    """The reduced campaign's measures of one impact (SI), the same for both engines (the module's docstring)."""
    from demwarp import analysis

    time, position, velocity = (np.asarray(a, dtype=float) for a in (time, position, velocity))
    out = analysis.projectile_metrics(time, position, velocity, contact_force, surface_height=surface,
                                      radius=radius, mass=mass, gravity=gravity, rest_speed=rest_speed)
    k0 = int(np.nonzero(np.linalg.norm(contact_force, axis=1) > 0)[0][0])
    t, v = time[k0:] - time[k0], velocity[k0:]
    speed = np.linalg.norm(v, axis=1)
    fast = np.nonzero(speed >= analysis.STOP_FRACTION * speed[0])[0]
    out["slow_time"] = float(t[fast[-1] + 1]) if fast.size and fast[-1] + 1 < t.size else math.nan
    w = (t >= LATERAL_WINDOW[0]) & (t <= LATERAL_WINDOW[1])
    lateral = np.hypot(v[w, 0], v[w, 1])
    out["lateral_speed_mean"] = float(lateral.mean()) if lateral.size else math.nan
    out["lateral_speed_max"] = float(lateral.max()) if lateral.size else math.nan
    out["lateral_drift"] = float(np.hypot(*(position[-1, :2] - position[k0, :2])))
    d_max = 2 * float(np.max(grains_radius))
    profile = analysis.bed_crater_profile(grains_x, grains_radius, container, centre=centre, d_max=d_max)
    out["crater_diameter"] = analysis.crater_diameter(*profile)
    out["crater_diameter_level"] = analysis.crater_level_diameter(*profile, surface)
    out["surface_height"] = surface
    out["impact_speed"] = float(speed[0])
    out["window"] = float(time[-1] - time[k0])
    return out


def _write_table(path, rows):
    path.parent.mkdir(parents=True, exist_ok=True)
    keys = list(dict.fromkeys(k for row in rows for k in row))
    with open(path, "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=keys)
        w.writeheader()
        w.writerows(rows)


def read_table(path) -> list:
    if not pathlib.Path(path).is_file():
        return []
    with open(path, newline="") as fh:
        return list(csv.DictReader(fh))


# ------------------------------------------------------------------------------------------------ LIGGGHTS
def write_data(path, bed, proj):
    """A LIGGGHTS data file (atom_style granular) of the bed's grains and, last, the projectile ``proj`` (a dict:
    x (3,), v (3,), w (3,), diameter, density); the grains' density is ``bed["density"]``."""
    x, r = bed["x"], bed["radius"]
    rc = 0.5 * bed["container"].diameter
    top = float(np.max(x[:, 2] + r))
    n = len(r)
    def f(a):
        return " ".join(repr(float(c)) for c in a)

    lines = ["demwarp reduced bed and projectile", "", f"{n + 1} atoms", "3 atom types", "",
             f"{-rc - 0.001} {rc + 0.001} xlo xhi", f"{-rc - 0.001} {rc + 0.001} ylo yhi",
             f"-0.001 {2 * top + 0.05} zlo zhi", "", "Atoms", ""]
    lines += [f"{k + 1} {SAND} {float(2 * r[k])!r} {float(bed['density'])!r} {f(x[k])}" for k in range(n)]
    lines.append(f"{n + 1} {STEEL} {float(proj['diameter'])!r} {float(proj['density'])!r} {f(proj['x'])}")
    lines += ["", "Velocities", ""]
    lines += [f"{k + 1} {f(bed['v'][k])} {f(bed['w'][k])}" for k in range(n)]
    lines.append(f"{n + 1} {f(proj['v'])} {f(proj['w'])}")
    pathlib.Path(path).write_text("\n".join(lines) + "\n")


def liggghts_vars(case, bed) -> tuple:
    """The deck's variables for ``case`` and the projectile it places (demwarp's placement and spin)."""
    from demwarp import analysis
    from demwarp.pipeline.stages import clear_height

    scene = case["scene"]
    relax, impact = _stage(scene, "relax"), _stage(scene, "impact")
    spec = impact.projectile
    v_p, w = analysis.impact_velocity(spec, float(np.linalg.norm(scene.gravity)))
    x0, y0 = spec.position
    z_c = clear_height(bed["x"], bed["radius"], 0.5 * spec.diameter, x0, y0)
    proj = {"x": (x0, y0, z_c), "v": (0.0, 0.0, -v_p), "w": tuple(w), "diameter": spec.diameter,
            "density": scene.materials[spec.material].density}
    dt = scene.time_step.seconds
    if dt is None:
        raise SystemExit("error: the reduced campaign's scene must give time_step in seconds (LIGGGHTS' deck takes it)")
    mu = {k: _friction(scene, *pair) for k, pair in
          {"GG": ("sand", "sand"), "GS": ("sand", "steel"), "GW": ("sand", "wall"), "SW": ("steel", "wall")}.items()}
    var = {"DT": dt, "SKIN": scene.solver.skin, "RC": 0.5 * scene.container.diameter,
           "RELAX": int(round(relax.time / dt)), "IMPACT": int(round(impact.duration / dt)),
           "EVERY": scene.output.projectile_every}
    for k, (m, mr) in mu.items():
        var[f"MU_{k}"], var[f"MUR_{k}"] = m, mr
    return var, proj


def run_liggghts(case, bed, work) -> dict:
    """One LIGGGHTS run of ``case`` in the folder ``work``; keeps its log and series under LIG/runs/<run>/."""
    var, proj = liggghts_vars(case, bed)
    work.mkdir(parents=True, exist_ok=True)
    write_data(work / "run.data", bed, proj)
    var.update(DATA="run.data", DUMP="traj.dump", FINAL="final.dump")
    cmd = ["liggghts", "-in", str(DECK), "-log", "log.liggghts"]
    for k, v in var.items():
        cmd += ["-var", k, str(v)]
    t0 = time.perf_counter()
    r = subprocess.run(cmd, cwd=work, capture_output=True, text=True, check=False)
    wall = time.perf_counter() - t0
    if r.returncode != 0 or not (work / "final.dump").is_file():
        errors = [line for line in r.stdout.splitlines() if "ERROR" in line] or r.stdout.splitlines()[-5:]
        raise RuntimeError(f"LIGGGHTS failed (exit {r.returncode}): {' | '.join(errors)} (in {work})")
    series = read_dump(work / "traj.dump", var["DT"])
    grains = read_final(work / "final.dump")
    keep = LIG / "runs" / case["run"]
    keep.mkdir(parents=True, exist_ok=True)
    log = (work / "log.liggghts").read_text().splitlines()
    (keep / "log.liggghts").write_text("\n".join(line for line in log if "WARNING" not in line) + "\n")
    meta = {"run": case["run"], "overrides": case["overrides"], "variables": var, "projectile": proj,
            "wall_s": wall, "date": datetime.date.today().isoformat(), "engine": "LIGGGHTS 3.8 (Debian), 1 core"}
    keep_liggghts_run(case, keep, meta, series, grains, bed)
    return meta


def keep_liggghts_run(case, keep, meta, series, grains, bed):
    """What stays of a LIGGGHTS run (small enough for the repository): run.json with its measures (of the full
    series and the final grains, :func:`measure`) and the projectile's series every :data:`KEEP_EVERY` samples."""
    meta = {**meta, "measures": _liggghts_measure(case, meta, series, grains, bed)}
    (keep / "run.json").write_text(json.dumps(meta, indent=1, default=float))
    np.savez_compressed(keep / "projectile.npz", every=KEEP_EVERY, **{k: v[::KEEP_EVERY] for k, v in series.items()})
    (keep / "grains.npz").unlink(missing_ok=True)


def read_dump(path, dt) -> dict:
    """The projectile's series from the deck's dump: time from the relax's start [s] (demwarp's clock), x, v, f
    (gravity in), w."""
    steps, rows = [], []
    with open(path) as fh:
        lines = fh.read().split("ITEM: TIMESTEP\n")[1:]
    for block in lines:
        parts = block.split("\n")
        steps.append(int(parts[0]))
        k = next(i for i, p in enumerate(parts) if p.startswith("ITEM: ATOMS"))
        rows.append([float(c) for c in parts[k + 1].split()])
    a = np.asarray(rows)
    return {"time": np.asarray(steps) * dt, "position": a[:, 1:4], "velocity": a[:, 4:7],
            "force_total": a[:, 7:10], "angular_velocity": a[:, 10:13]}


def read_final(path) -> dict:
    """The grains (type 1) at the end: x (N, 3), radius (N,)."""
    rows = []
    with open(path) as fh:
        lines = fh.read().split("ITEM: ATOMS")[1].split("\n")[1:]
    rows = np.asarray([[float(c) for c in line.split()] for line in lines if line.strip()])
    sand = rows[:, 1] == SAND
    return {"x": rows[sand, 2:5], "radius": rows[sand, 5]}


def _liggghts_measure(case, meta, series, grains, bed) -> dict:
    """:func:`measure` of a LIGGGHTS run's full series and final grains (the bed file's surface height)."""
    proj = meta["projectile"]
    scene = case["scene"]
    gravity = float(np.linalg.norm(scene.gravity))
    mass = proj["density"] * math.pi / 6 * proj["diameter"] ** 3
    contact = series["force_total"] - mass * np.asarray(scene.gravity)
    contact[np.linalg.norm(contact, axis=1) < 1e-6 * mass * gravity] = 0.0
    impact = _stage(scene, "impact")
    return measure(series["time"], series["position"], series["velocity"], contact, surface=bed["surface"],
                   radius=0.5 * proj["diameter"], mass=mass, gravity=gravity, rest_speed=impact.rest_speed,
                   grains_x=np.asarray(grains["x"], dtype=float), grains_radius=grains["radius"],
                   container=scene.container, centre=impact.projectile.position)


def liggghts_measures(case, bed) -> dict:
    """The measures of a kept LIGGGHTS run (one kept whole by an older driver is measured and trimmed first)."""
    keep = LIG / "runs" / case["run"]
    meta = json.loads((keep / "run.json").read_text())
    if "measures" not in meta:
        with np.load(keep / "projectile.npz") as s, np.load(keep / "grains.npz") as g:
            series, grains = dict(s), dict(g)
        keep_liggghts_run(case, keep, meta, series, grains, bed)
        meta = json.loads((keep / "run.json").read_text())
    return {**meta["measures"], "wall_s": meta["wall_s"], "date": meta["date"]}


def demwarp_measures(case, bed) -> dict | None:
    """:func:`measure` of a finished demwarp run of the sweep (its result.h5), or None."""
    from demwarp.results import open_result

    path = pathlib.Path(case["dir"]) / "result.h5"
    if not path.is_file():
        return None
    with open_result(path) as r:
        if "final_depth" not in r.results:
            return None
        s = r.projectile_series()
        f = r.frame(-1)
        mass, gravity = r.projectile_mass(), r.gravity
        wall = sum(float(a.get("wall_seconds", math.nan)) for a in r.stages.values())
    scene = case["scene"]
    impact = _stage(scene, "impact")
    out = measure(s["time"], s["position"], s["velocity"], s["force"], surface=bed["surface"],
                  radius=0.5 * impact.projectile.diameter, mass=mass, gravity=gravity, rest_speed=impact.rest_speed,
                  grains_x=f["x"], grains_radius=f["radius"], container=scene.container,
                  centre=impact.projectile.position)
    out.update(wall_s=float(wall), date=datetime.date.fromtimestamp(path.stat().st_mtime).isoformat())
    return out


def _save_series(dest, s, every=10):
    """A decimated copy of a projectile series (every ``every`` samples) for the figures."""
    dest.parent.mkdir(parents=True, exist_ok=True)
    np.savez_compressed(dest, **{k: np.asarray(v)[::every] for k, v in s.items()})


# ------------------------------------------------------------------------------------------------ commands
def cmd_liggghts(args):
    """LIGGGHTS' runs of the sweep, in its order, the ones already kept left out, within ``--max-time`` s."""
    if shutil.which("liggghts") is None:
        raise SystemExit("error: no liggghts executable (Debian: apt-get install liggghts)")
    bed = read_bed(args.bed)
    # (demwarp's variants of its own bookkeeping are one LIGGGHTS run: LIGGGHTS has one)
    todo = [c for c in cases() if not (LIG / "runs" / c["run"] / "run.json").is_file()
            and not any(k.startswith("contact.") for k in c["overrides"])]
    if args.runs:
        todo = [c for c in todo if c["run"] in args.runs]
    t0 = time.perf_counter()
    print(f"LIGGGHTS: {len(todo)} run(s) to do on the bed {args.bed} ({bed['grains']} grains)", flush=True)
    for case in todo:
        left = args.max_time - (time.perf_counter() - t0) if args.max_time else None
        if left is not None and left < args.min_left:
            print(f"stopping: {left:.0f} s left of --max-time", flush=True)
            break
        work = pathlib.Path(args.work) / case["run"]
        try:
            meta = run_liggghts(case, bed, work)
        except RuntimeError as exc:  # (the scratch folder stays, for its log)
            print(f"  {case['run']} {case['overrides']}: failed: {exc}", flush=True)
            continue
        shutil.rmtree(work, ignore_errors=True)
        print(f"  {case['run']}: done in {meta['wall_s']:.0f} s  {case['overrides']}", flush=True)
    cmd_table(args)


def cmd_bed_file(args):
    """The bed for the repository: the last frame of a bed run's result.h5 (its grains as the impacts read them,
    its scene and /results) in a small result-format file, gzip-compressed (``benchmarks/data/reduced_bed.h5``)."""
    import h5py

    from demwarp.io import schema

    src, dest = pathlib.Path(args.source), pathlib.Path(args.bed)
    dest.parent.mkdir(parents=True, exist_ok=True)
    with h5py.File(src, "r") as f, h5py.File(dest, "w") as out:
        g, o = f[schema.particles(schema.GRAINS)], out.create_group(schema.particles(schema.GRAINS))
        for name in schema.FRAME_FIELDS:
            for part in ("value", "step", "time"):
                data = g[f"{name}/{part}"][-1:]
                ds = o.create_dataset(f"{name}/{part}", data=data, compression="gzip" if part == "value" else None)
                for k, v in g[f"{name}/{part}"].attrs.items():
                    ds.attrs[k] = v
        for name in ("radius", "species", "id"):
            ds = o.create_dataset(name, data=g[name][...], compression="gzip")
            for k, v in g[name].attrs.items():
                ds.attrs[k] = v
        for group in ("parameters", "results"):
            dst = out.create_group(group)
            for k, v in f[group].attrs.items():
                dst.attrs[k] = v
        out.attrs["source"] = f"the last frame of {src.name}, by benchmarks/reduced_study.py bed-file"
    print(f"{dest}: {dest.stat().st_size / 1e6:.2f} MB")


def cmd_table(args):
    """Both engines' finished runs measured alike: DEMWARP_TABLE and LIGGGHTS_TABLE, decimated series."""
    bed = read_bed(args.bed)
    rows = {"demwarp": [], "liggghts": []}
    # (a run measured before whose result.h5 is not on this machine, a fresh clone's case, keeps its row)
    kept = {row["run"]: row for row in read_table(DEMWARP_TABLE)}
    for case in cases():
        base = {**describe(case), "status": "ok", "grains": bed["grains"],
                "packing_fraction": bed["packing_fraction"], "packing_fraction_core": bed["packing_fraction_core"]}
        d = demwarp_measures(case, bed)
        if d is not None:
            rows["demwarp"].append({**base, **d})
        elif case["run"] in kept:
            rows["demwarp"].append(kept[case["run"]])
        if (LIG / "runs" / case["run"] / "run.json").is_file():
            rows["liggghts"].append({**base, "pair_history": "LIGGGHTS", **liggghts_measures(case, bed)})
    _write_table(DEMWARP_TABLE, rows["demwarp"])
    _write_table(LIGGGHTS_TABLE, rows["liggghts"])
    for case in cases():  # the demwarp series for the figures (LIGGGHTS' are kept whole under LIG/runs/)
        path = pathlib.Path(case["dir"]) / "result.h5"
        dest = DOCS / "traj" / f"{case['run']}.npz"
        if any(r["run"] == case["run"] for r in rows["demwarp"]) and not dest.is_file():
            from demwarp.results import open_result

            with open_result(path) as r:
                s = r.projectile_series()
            _save_series(dest, {k: s[k] for k in ("time", "position", "velocity", "force", "angular_velocity")})
    print(f"demwarp: {len(rows['demwarp'])} run(s) -> {DEMWARP_TABLE.name}; LIGGGHTS: "
          f"{len(rows['liggghts'])} -> {LIGGGHTS_TABLE.name}")


# ------------------------------------------------------------------------------------------------ the claims
ENGINES = ("demwarp", "LIGGGHTS")


def _num(row, key):
    try:
        return float(row[key])
    except (KeyError, TypeError, ValueError):
        return math.nan


def _group(rows, **match) -> list:
    """The rows whose case columns equal ``match`` (floats compared to 1e-9, strings exactly)."""
    return [r for r in rows if all((r.get(k) == v) if isinstance(v, str) else abs(_num(r, k) - v) < 1e-9
                                   for k, v in match.items())]


REFERENCE = {"friction_sand_sand": 0.52, "friction_sand_steel": 0.5, "spin_ratio": 0.0}


def _stat(rows, key, scale=1.0) -> tuple:
    """(mean, sd, n) of ``key`` over ``rows`` (finite values), times ``scale``; sd NaN below two values."""
    v = np.array([_num(r, key) for r in rows]) * scale
    v = v[np.isfinite(v)]
    if v.size == 0:
        return math.nan, math.nan, 0
    return float(v.mean()), float(v.std(ddof=1)) if v.size > 1 else math.nan, int(v.size)


def _fmt(stat, digits=3) -> str:
    m, sd, n = stat
    if n == 0:
        return "not run yet"
    return f"{m:.{digits}g} ± {sd:.2g} (n = {n})" if n > 1 else f"{m:.{digits}g} (n = 1)"


def _exponent(rows, key) -> tuple:
    """The exponent b of ``key`` ∝ H^b, H = h + δ (the study's total drop), fitted over every reference run, with its
    standard error, and the number of heights."""
    ref = _group(rows, **REFERENCE)
    h = np.array([_num(r, "drop_height") + _num(r, "penetration_depth") for r in ref])
    y = np.array([_num(r, key) for r in ref])
    ok = np.isfinite(h) & np.isfinite(y) & (y > 0)
    heights = len({round(_num(r, "drop_height"), 6) for r, k in zip(ref, ok) if k})
    if heights < 2:
        return math.nan, math.nan, heights
    x, y = np.log(h[ok]), np.log(y[ok])
    b, a = np.polyfit(x, y, 1)
    resid = y - (a + b * x)
    se = math.sqrt(resid @ resid / max(len(x) - 2, 1) / ((x - x.mean()) @ (x - x.mean())))
    return float(b), se, heights


def _ratio(rows, num, den, key) -> tuple:
    """mean(key over ``num`` rows) / mean(over ``den`` rows), with the sd propagated, and the counts."""
    a, sa, na = _stat(_group(rows, **num), key)
    b, sb, nb = _stat(_group(rows, **den), key)
    if not (na and nb):
        return math.nan, math.nan, (na, nb)
    r = a / b
    rel = math.sqrt((sa / a if na > 1 else 0) ** 2 + (sb / b if nb > 1 else 0) ** 2)
    return r, r * rel, (na, nb)


#: the friction-off cases at h = 0.05 m (the claims' names: every friction zero, grain-grain only)
FRICTION_OFF = {"mu0": {"friction_sand_sand": 0.0, "friction_sand_steel": 0.0},
                "mugg0": {"friction_sand_sand": 0.0, "friction_sand_steel": 0.5}}
#: the spin cases at h = 0.1 m (K_ω/K_v about y)
SPINS = {"spin0.5": 0.5, "spin2": 2.0}


def claim_numbers(tables) -> dict:
    """The claims' numbers, per engine: the exponents of D_c and δ against H ((b, standard error, heights)), the
    reference runs' (h [m], t_c [s]) and rebounds [m], and the friction-off and spin ratios of δ and D_c ((ratio, sd,
    (runs, base runs))); ``t_o`` [s], the 5 mm sphere's impact time. What :func:`claim_rows` formats, and what
    ``claims.json`` holds for ``tools/study_campaign.py figures`` (which judges the full-scale claims)."""
    from demwarp import analysis

    out = {"t_o": analysis.goldman_time(7865.0, 2600.0, 0.005)}
    for e in ENGINES:
        rows = tables[e]
        ref = _group(rows, **REFERENCE)
        n = {"crater_exponent": _exponent(rows, "crater_diameter"),
             "depth_exponent": _exponent(rows, "penetration_depth"),
             "final_stop_time": [(_num(r, "drop_height"), _num(r, "final_stop_time")) for r in ref
                                 if math.isfinite(_num(r, "final_stop_time"))],
             "rebound": [v for v in (_num(r, "rebound") for r in ref) if math.isfinite(v)]}
        cases = {name: ({**REFERENCE, "drop_height": 0.05, **case}, {**REFERENCE, "drop_height": 0.05})
                 for name, case in FRICTION_OFF.items()}
        cases.update({name: ({**REFERENCE, "drop_height": 0.1, "spin_ratio": k}, {**REFERENCE, "drop_height": 0.1})
                      for name, k in SPINS.items()})
        for name, (case, base) in cases.items():
            n[f"{name}_depth_ratio"] = _ratio(rows, case, base, "penetration_depth")
            n[f"{name}_diameter_ratio"] = _ratio(rows, case, base, "crater_diameter")
        out[e] = n
    return out


def claim_rows(numbers) -> list:
    """The claims table: (claim, the study's value, demwarp's, LIGGGHTS') in the rows of docs/study/claims.md,
    from :func:`claim_numbers`."""
    t_o = numbers["t_o"]
    out = []
    for key, claim, study in (("crater_exponent", "D_c ∝ H^{1/4}", "exponent 1/4"),
                              ("depth_exponent", "δ grows with h", "δ ∝ H^{1/3} (Uehara); grows with h")):
        cells = []
        for e in ENGINES:
            b, se, nh = numbers[e][key]
            cells.append(f"exponent {b:.3f} ± {se:.3f} ({nh} heights)" if nh >= 2 else "too few heights yet")
        out.append((claim, study, *cells))
    cells = []
    for e in ENGINES:
        m, sd, n = _stat([{"t": t} for _h, t in numbers[e]["final_stop_time"]], "t", 1e3)
        cells.append(f"t_c {m:.1f} ± {sd:.1f} ms over every h (n = {n}); t_c/t_o {m / (1e3 * t_o):.2f}" if n
                     else "not run yet")
    out.append(("t_c ≈ t_o, independent of V_p", f"t_o = {1e3 * t_o:.1f} ms for a 5 mm steel sphere", *cells))
    cells = []
    for e in ENGINES:
        reb = np.array(numbers[e]["rebound"]) * 1e6
        cells.append(f"rebound > 0 in {int(np.sum(reb > 0))} of {reb.size} runs, {np.min(reb):.2g}-"
                     f"{np.max(reb):.3g} µm" if reb.size else "not run yet")
    out.append(("the projectile rebounds before it stops", "a rebound at every h", *cells))
    for name, label in (("mu0", "μ = 0"), ("mugg0", "μ_gg = 0")):
        cells = []
        for e in ENGINES:
            rd, rc = numbers[e][f"{name}_depth_ratio"], numbers[e][f"{name}_diameter_ratio"]
            cells.append(f"δ ×{rd[0]:.2f} ± {rd[1]:.2f}, D_c ×{rc[0]:.2f} ± {rc[1]:.2f} (n = {rd[2][0]})"
                         if np.isfinite(rd[0]) else "not run yet")
        out.append((f"friction off ({label}): δ ×4, D_c ×1.5 (h = 0.05 m)", "≈ 4, ≈ 1.5", *cells))
    for name, ratio in SPINS.items():
        cells = []
        for e in ENGINES:
            rd, rc = numbers[e][f"{name}_depth_ratio"], numbers[e][f"{name}_diameter_ratio"]
            cells.append(f"δ {100 * (rd[0] - 1):+.0f} ± {100 * rd[1]:.0f} %, D_c {100 * (rc[0] - 1):+.0f} ± "
                         f"{100 * rc[1]:.0f} % (n = {rd[2][0]})" if np.isfinite(rd[0]) else "not run yet")
        out.append((f"spin K_ω/K_v = {ratio:g} (h = 0.1 m): δ +40 %, D_c +20 % at 2", "+40 %, +20 % at K = 2",
                    *cells))
    return out


def _json_ready(obj):
    """``obj`` with NaN as None and tuples as lists (standard JSON)."""
    if isinstance(obj, dict):
        return {k: _json_ready(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_json_ready(v) for v in obj]
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    return obj


def late_rows(tables) -> list:
    """The late-time table: per engine and h (0.05, 0.2 m), the spread of t_c both ways, the rebound, the lateral
    speed from 15 to 50 ms."""
    out = []
    for h in (0.05, 0.2):
        for e in (ENGINES[0], "demwarp, keep_until_rebuild", ENGINES[1]):
            rows = _group(tables[e], **REFERENCE, drop_height=h)
            out.append((f"{h:g}", e, len(rows), _fmt(_stat(rows, "final_stop_time", 1e3)),
                        _fmt(_stat(rows, "slow_time", 1e3)), _fmt(_stat(rows, "rebound", 1e6)),
                        _fmt(_stat(rows, "lateral_speed_mean", 1e3)), _fmt(_stat(rows, "lateral_speed_max", 1e3))))
    return out


#: the dense bed's campaign (scenarios/reduced/study_reduced_dense.yaml): demwarp's table, LIGGGHTS' table
DENSE_TABLES = (ROOT / "docs" / "study" / "reduced" / "dense" / "demwarp.csv",
                ROOT / "benchmarks" / "liggghts" / "reduced_dense" / "results.csv")


def phi_rows(beds) -> list:
    """D_c against φ at reduced scale: for each drop height both beds have, each engine's D_c on the loose and
    the dense bed (mean ± sd over the points, mm), their ratio, the level diameter on the dense bed and δ on
    each. ``beds``: {"loose"/"dense": {engine: rows}} of the plain runs (friction on, no spin, the default
    bookkeeping)."""
    out = []
    heights = sorted({_num(r, "drop_height") for e in ENGINES for r in beds["dense"][e]})
    for h in heights:
        for e in ENGINES:
            lo, de = (_group(beds[b][e], drop_height=h) for b in ("loose", "dense"))
            (a, _, na), (b, _, nb) = _stat(lo, "crater_diameter"), _stat(de, "crater_diameter")
            ratio = f"{b / a:.2f}" if na and nb else "–"
            out.append((f"{h:g}", e, _fmt(_stat(lo, "crater_diameter", 1e3)), _fmt(_stat(de, "crater_diameter", 1e3)),
                        ratio, _fmt(_stat(de, "crater_diameter_level", 1e3)), _fmt(_stat(lo, "penetration_depth", 1e3)),
                        _fmt(_stat(de, "penetration_depth", 1e3))))
    return out


def phi_spread(beds) -> dict:
    """Per engine, the full-scale rule's numbers for "D_c independent of φ" (``tools/study_campaign.py``'s
    :func:`phi_prefactors`): each bed's mean D_c/H^{1/4} [m^{3/4}] (H = h + δ) over the heights both beds have,
    and their spread (max − min)/mean; no entry where a bed has no run yet. What ``tools/study_campaign.py
    figures`` judges (``phi.json``)."""
    if str(ROOT / "tools") not in sys.path:
        sys.path.insert(0, str(ROOT / "tools"))
    from study_campaign import phi_prefactors

    keys = ("drop_height", "penetration_depth", "crater_diameter")
    out = {}
    for e in ENGINES:
        numeric = {b: [{k: _num(r, k) for k in keys} for r in beds[b][e]] for b in ("loose", "dense")}
        pref, spread, heights = phi_prefactors(numeric)
        if len(pref) == 2:
            out[e] = {"prefactor": pref, "spread": spread, "heights": heights}
    return out


def cmd_phi(args):
    """docs/study/reduced/phi.md: the crater's diameter on the loose and the dense reduced bed, in both engines,
    at the heights the dense bed has (issue 35: is "D_c independent of φ" a property of the model?)."""
    loose = {"demwarp": read_table(DOCS / "demwarp.csv"), "LIGGGHTS": read_table(LIG / "results.csv")}
    dense = {e: read_table(path) for e, path in zip(ENGINES, DENSE_TABLES)}
    beds = {}
    for name, tables in (("loose", loose), ("dense", dense)):
        beds[name] = {e: _group([r for r in rows if r.get("pair_history", "zero_at_separation") != "keep_until_rebuild"],
                                **REFERENCE) for e, rows in tables.items()}
    phi = {name: _stat(beds[name]["demwarp"] or beds[name]["LIGGGHTS"], "packing_fraction")[0] for name in beds}
    core = {name: _stat(beds[name]["demwarp"] or beds[name]["LIGGGHTS"], "packing_fraction_core")[0] for name in beds}
    lines = ["# D_c against the packing fraction at reduced scale, demwarp and LIGGGHTS 3.8", "",
             ("Drawn by `python benchmarks/reduced_study.py phi` from the loose bed's tables ([demwarp.csv](demwarp.csv), "
             "LIGGGHTS' `benchmarks/liggghts/reduced/results.csv`) and the dense bed's "
             "([dense/demwarp.csv](dense/demwarp.csv), `benchmarks/liggghts/reduced_dense/results.csv`)."), "",
             (f"The beds: loose `scenarios/reduced/bed.yaml` (settled at μ = 1.0, μ_r = 0.8; φ bulk {phi['loose']:.3f}, "
             f"core {core['loose']:.3f}) and dense `scenarios/reduced/bed_dense.yaml` (μ = μ_r = 0.05; φ bulk "
             f"{phi['dense']:.3f}, core {core['dense']:.3f}), the same grains, a 5 mm steel sphere, friction on, no "
             "spin, points within 3 mm of the axis. D_c is the rim's (the ejecta's crest), the level diameter where "
             "the surface comes back to its height (dense bed only: the loose runs were measured before it existed). "
             "Values in mm, mean ± sd over the points."), "",
             "| h [m] | engine | D_c loose | D_c dense | dense / loose | level diameter, dense | δ loose | δ dense |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    lines += ["| " + " | ".join(row) + " |" for row in phi_rows(beds)]
    spread = phi_spread(beds)
    lines += ["", "The full scale's rule (D_c/H^{1/4} of each bed over the heights both have, their spread within 10 %): "
              + "; ".join(f"{e} {v['prefactor']['loose'] * 1e3:.1f} and {v['prefactor']['dense'] * 1e3:.1f} "
                          f"mm·m^-1/4, spread {100 * v['spread']:.0f} %" for e, v in spread.items()) + "."]
    (DOCS / "phi.md").write_text("\n".join(lines) + "\n")
    (DOCS / "phi.json").write_text(json.dumps(spread, indent=1) + "\n")
    print(f"{DOCS / 'phi.md'}: {sum(len(v) for v in beds['dense'].values())} dense-bed runs")


def cmd_claims(args):
    """docs/study/reduced/claims.md and its figures, from the two tables (demwarp's claims from its default
    bookkeeping; the late-time table has its keep_until_rebuild runs beside)."""
    dw = read_table(DEMWARP_TABLE)
    tables = {"demwarp": _group(dw, pair_history="zero_at_separation"), "LIGGGHTS": read_table(LIGGGHTS_TABLE),
              "demwarp, keep_until_rebuild": _group(dw, pair_history="keep_until_rebuild")}
    bed = read_bed(args.bed)
    DOCS.mkdir(parents=True, exist_ok=True)
    figures = draw_figures(tables)
    lines = ["# The study's claims at reduced scale: demwarp and LIGGGHTS 3.8 side by side", "",
             (f"Drawn by `python benchmarks/reduced_study.py claims` from [demwarp.csv](demwarp.csv) "
             f"({len(tables['demwarp'])} runs) and [LIGGGHTS' results.csv]"
             f"(../../../benchmarks/liggghts/reduced/results.csv) "
             f"({len(tables['LIGGGHTS'])} runs), measured alike (`benchmarks/reduced_study.py`: the module's "
             "docstring)."), "",
             (f"The bed (`scenarios/reduced/bed.yaml`, demwarp's settle, trim and relax): {bed['grains']} grains of "
             f"the study's sizes in a {1e3 * bed['container'].diameter:.0f} mm steel cylinder, surface at {1e3 * bed['surface']:.2f} mm, φ bulk "
             f"{bed['packing_fraction']:.3f}, core {bed['packing_fraction_core']:.3f}. The impacts: a 5 mm steel "
             "sphere, a 60 ms window after a 5 ms relax, Δt = 8·10⁻⁷ s, at points within 3 mm of the axis "
             "(`scenarios/reduced/study_reduced.yaml`). Values are mean ± sd over the points."), "",
             "| the study's claim | the study's value | demwarp | LIGGGHTS 3.8 |", "| --- | --- | --- | --- |"]
    numbers = claim_numbers(tables)
    (DOCS / "claims.json").write_text(json.dumps(_json_ready(numbers), indent=1) + "\n")
    lines += [f"| {' | '.join(row)} |" for row in claim_rows(numbers)]
    lines += ["", "## The late-time question", "",
              ("t_c (the study's `final_stop_time`: V_z's last zero once the speed stays below 1 % of V_p), the "
              "instant the speed stays below 1 % of V_p (`slow_time`), the rebound, and the projectile's horizontal "
              "speed from 15 to 50 ms after contact (mean and largest), over the impact points:"), "",
              ("| h [m] | engine | runs | t_c [ms] | below 1 % V_p [ms] | rebound [µm] | lateral speed, mean [mm/s] | "
              "lateral speed, largest [mm/s] |"), "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    lines += [f"| {' | '.join(str(c) for c in row)} |" for row in late_rows(tables)]
    lines += ["", "Figures: " + ", ".join(f"[{f}]({f})" for f in figures), ""]
    (DOCS / "claims.md").write_text("\n".join(lines))
    print(f"{DOCS / 'claims.md'}: {len(tables['demwarp'])} demwarp and {len(tables['LIGGGHTS'])} LIGGGHTS runs")


def _series(engine, run):
    """A run's projectile series (time from contact [s], position (S, 3) [m], v (S, 3) [m/s]) for the figures, or
    None."""
    if engine == "demwarp":
        path = DOCS / "traj" / f"{run}.npz"
        if not path.is_file():
            return None
        s = np.load(path)
        force = s["force"]
    else:
        path = LIG / "runs" / run / "projectile.npz"
        if not path.is_file():
            return None
        s = np.load(path)
        force = s["force_total"] - s["force_total"][0]  # (the first sample is before contact: gravity alone)
    touching = np.nonzero(np.linalg.norm(force, axis=1) > 1e-9)[0]
    if touching.size == 0:
        return None
    k0 = int(touching[0])
    return s["time"][k0:] - s["time"][k0], s["position"][k0:], s["velocity"][k0:]


def draw_figures(tables) -> list:
    """fig_depth_diameter.png (δ and D_c against H, both engines), fig_late_time.png (V_z and the lateral speed
    at h = 0.05 and 0.2 m, every point, both engines) and fig_friction_spin.png (:func:`_draw_cases`); returns
    their names."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    colours = {"demwarp": "tab:blue", "LIGGGHTS": "tab:red"}
    fig, axes = plt.subplots(1, 2, figsize=(10, 4))
    for e in ENGINES:
        ref = _group(tables[e], **REFERENCE)
        for ax, key, label in ((axes[0], "penetration_depth", "δ [mm]"), (axes[1], "crater_diameter", "D_c [mm]")):
            hs = sorted({round(_num(r, "drop_height"), 6) for r in ref})
            st = [_stat(_group(ref, drop_height=h), key, 1e3) for h in hs]
            H = [h + 1e-3 * _stat(_group(ref, drop_height=h), "penetration_depth", 1e3)[0] for h in hs]
            ax.errorbar(H, [m for m, _, _ in st], yerr=[0 if n < 2 else sd for _, sd, n in st], fmt="o",
                        color=colours[e], label=e, capsize=3)
            ax.set_xlabel("H = h + δ [m]"), ax.set_ylabel(label)
            if hs:
                ax.set_xscale("log"), ax.set_yscale("log")
    axes[0].legend()
    fig.tight_layout()
    fig.savefig(DOCS / "fig_depth_diameter.png", dpi=120)
    plt.close(fig)
    fig, axes = plt.subplots(2, 2, figsize=(11, 7), sharex=True)
    for col, h in enumerate((0.05, 0.2)):
        for e in ENGINES:
            for k, r in enumerate(_group(tables[e], **REFERENCE, drop_height=h)):
                got = _series(e, r["run"])
                if got is None:
                    continue
                t, _x, v = got
                kw = {"color": colours[e], "lw": 0.8, "alpha": 0.7, "label": e if k == 0 else None}
                axes[0, col].plot(1e3 * t, v[:, 2], **kw)
                axes[1, col].plot(1e3 * t, 1e3 * np.hypot(v[:, 0], v[:, 1]), **kw)
        axes[0, col].set_title(f"h = {h:g} m"), axes[0, col].set_ylabel("V_z [m/s]")
        axes[1, col].set_ylabel("horizontal speed [mm/s]"), axes[1, col].set_xlabel("t after contact [ms]")
        if axes[1, col].lines:
            axes[1, col].set_yscale("log")
        axes[1, col].axvspan(1e3 * LATERAL_WINDOW[0], 1e3 * LATERAL_WINDOW[1],
                                                             color="0.9")
        if axes[0, col].lines:
            axes[0, col].legend()
    fig.tight_layout()
    fig.savefig(DOCS / "fig_late_time.png", dpi=120)
    plt.close(fig)
    _draw_cases(tables, plt)
    return ["fig_depth_diameter.png", "fig_late_time.png", "fig_friction_spin.png"]


def _draw_cases(tables, plt):
    """fig_friction_spin.png: the projectile's depth below its height at contact against time, with friction and
    without (h = 0.05 m), and without spin and with (h = 0.1 m), every point, both engines (solid: demwarp, dashed:
    LIGGGHTS)."""
    panels = ((0.05, "friction (h = 0.05 m)",
               {"all frictions": {"spin_ratio": 0.0, **{k: REFERENCE[k] for k in FRICTION_OFF["mu0"]}},
                "μ = 0": {"spin_ratio": 0.0, **FRICTION_OFF["mu0"]},
                "μ_gg = 0": {"spin_ratio": 0.0, **FRICTION_OFF["mugg0"]}}),
              (0.1, "spin about y (h = 0.1 m)",
               {"K_ω/K_v = 0": dict(REFERENCE), **{f"K_ω/K_v = {k:g}": {**REFERENCE, "spin_ratio": k}
                                                    for k in SPINS.values()}}))
    fig, axes = plt.subplots(1, 2, figsize=(11, 4.2))
    for ax, (h, title, cases) in zip(axes, panels):
        for colour, (label, case) in zip(("tab:blue", "tab:orange", "tab:green"), cases.items()):
            for style, e in (("-", "demwarp"), ("--", "LIGGGHTS")):
                for k, r in enumerate(_group(tables[e], drop_height=h, **case)):
                    got = _series(e, r["run"])
                    if got is None:
                        continue
                    t, x, _v = got
                    ax.plot(1e3 * t, 1e3 * (x[0, 2] - x[:, 2]), style, color=colour, lw=0.9, alpha=0.8,
                            label=f"{label}, {e}" if k == 0 else None)
        ax.set_title(title), ax.set_xlabel("t after contact [ms]"), ax.set_ylabel("depth below contact [mm]")
        ax.invert_yaxis()
        if ax.lines:
            ax.legend(fontsize="small")
    fig.tight_layout()
    fig.savefig(DOCS / "fig_friction_spin.png", dpi=120)
    plt.close(fig)


def main(argv=None):
    global SWEEP, LIG, DOCS, DEMWARP_TABLE, LIGGGHTS_TABLE
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bed", default=str(BED), help="the bed (default: benchmarks/data/reduced_bed.h5)")
    ap.add_argument("--sweep", default=str(SWEEP), help="the sweep (default: scenarios/reduced/study_reduced.yaml)")
    ap.add_argument("--keep", default=str(LIG), help="where LIGGGHTS' runs and table go (default: "
                                                     "benchmarks/liggghts/reduced)")
    ap.add_argument("--docs", default=str(DOCS), help="where demwarp's table and the claims go (default: "
                                                      "docs/study/reduced)")
    sub = ap.add_subparsers(dest="command", required=True)
    p = sub.add_parser("liggghts", help="LIGGGHTS' runs of the sweep, in slots")
    p.add_argument("--max-time", type=float, help="start no run after this many seconds")
    p.add_argument("--min-left", type=float, default=900.0,
                   help="start no run with fewer seconds left of --max-time (default 900: a run's length)")
    p.add_argument("--runs", nargs="*", help="only these run ids")
    p.add_argument("--work", default="/tmp/demwarp_reduced_liggghts", help="scratch folder (data, dumps)")
    p.set_defaults(func=cmd_liggghts)
    p = sub.add_parser("bed-file", help="the bed's last frame into --bed (benchmarks/data/reduced_bed.h5)")
    p.add_argument("source", nargs="?", default=str(ROOT / "runs" / "reduced" / "bed" / "result.h5"))
    p.set_defaults(func=cmd_bed_file)
    p = sub.add_parser("table", help="both engines' runs measured alike")
    p.set_defaults(func=cmd_table)
    p = sub.add_parser("claims", help="the claims table and figures (docs/study/reduced/)")
    p.set_defaults(func=cmd_claims)
    p = sub.add_parser("phi", help="D_c on the loose and the dense bed, both engines (docs/study/reduced/phi.md)")
    p.set_defaults(func=cmd_phi)
    args = ap.parse_args(argv)
    SWEEP, LIG, DOCS = (pathlib.Path(p).resolve() for p in (args.sweep, args.keep, args.docs))
    DEMWARP_TABLE, LIGGGHTS_TABLE = DOCS / "demwarp.csv", LIG / "results.csv"
    args.func(args)


if __name__ == "__main__":
    main()
