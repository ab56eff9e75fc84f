"""demwarp's CPU path against LIGGGHTS 3.8 on the same settled bed, one core each (issue 5, CPU target).

The scene: the settled bed of a demwarp run (default: the default crater scene's, ``runs/impact-small``;
made first if missing), with the default scene's materials and contact model (Hertz + tangential
history + EPSD2, primitive floor and cylinder walls, gravity, nve/sphere) and time step. Both codes run
WARM steps to warm up (demwarp also compiles its kernels), then STEPS timed steps, REPEAT times,
interleaved; LIGGGHTS' time is its "Loop time" of the timed run, demwarp's the wall time of
``Solver.advance``. Prints the medians, the grain-steps per second and the ratio, and writes JSON.

    python benchmarks/cpu_vs_liggghts.py [--bed runs/impact-small/result.h5] [--steps 2000] [--repeat 3]
        [--precision mixed|float32|float64] [--pair-list auto|full|half] [--json out.json]

Needs the ``liggghts`` executable (Debian: ``apt-get install liggghts``). Timings on shared machines are
noisy: compare the ratio, measured in one run.
"""

from __future__ import annotations

import argparse
import json
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
DECK = ROOT / "benchmarks" / "liggghts" / "bed.in"


def write_data(path, grains, density, rc):
    """A LIGGGHTS data file (atom_style granular: id type diameter density x y z; Velocities)."""
    n = grains.count
    x = grains.position
    top = float(np.max(x[:, 2] + grains.radius))
    lines = ["demwarp bed", "", f"{n} atoms", "2 atom types", "",
             f"{-rc - 0.001} {rc + 0.001} xlo xhi", f"{-rc - 0.001} {rc + 0.001} ylo yhi",
             f"-0.001 {2 * top + 0.01} zlo zhi", "", "Atoms", ""]
    def f(a):
        return " ".join(repr(float(c)) for c in a)

    for k in range(n):
        lines.append(f"{k + 1} 1 {f([2 * grains.radius[k], density])} {f(x[k])}")
    lines += ["", "Velocities", ""]
    for k in range(n):
        lines.append(f"{k + 1} {f(grains.velocity[k])} {f(grains.angular_velocity[k])}")
    Path(path).write_text("\n".join(lines) + "\n")


def run_liggghts(data, dt, skin, rc, steps, warm):
    exe = "liggghts"
    cmd = [exe, "-in", str(DECK), "-var", "DATA", str(data), "-var", "DT", repr(dt), "-var", "SKIN", repr(skin),
           "-var", "RC", repr(rc), "-var", "STEPS", str(steps), "-var", "WARM", str(warm), "-echo", "screen",
           "-log", "none"]
    env = dict(os.environ, OMP_NUM_THREADS="1")
    r = subprocess.run(cmd, capture_output=True, text=True, cwd=Path(data).parent, env=env, check=False)
    loops = re.findall(r"Loop time of ([0-9.eE+-]+) on (\d+) procs for (\d+) steps", r.stdout)
    if r.returncode != 0 or len(loops) < 2:
        sys.exit(f"LIGGGHTS failed (exit {r.returncode}):\n{r.stdout[-3000:]}\n{r.stderr[-2000:]}")
    return float(loops[-1][0]), r.stdout


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bed", default=str(ROOT / "runs" / "impact-small" / "result.h5"))
    ap.add_argument("--steps", type=int, default=2000)
    ap.add_argument("--warm", type=int, default=200)
    ap.add_argument("--precision", default="mixed", choices=("mixed", "float32", "float64"),
                    help="demwarp's precision (default: mixed, the scenes' default)")
    ap.add_argument("--repeat", type=int, default=3, help="interleaved timed runs of each code (medians reported)")
    ap.add_argument("--pair-list", default="auto", choices=("auto", "full", "half"), help="demwarp's solver.pair_list")
    ap.add_argument("--json", default=None)
    args = ap.parse_args(argv)

    from demwarp.config import load_scene
    from demwarp.core.grains import read_grain_h5
    from demwarp.core.simulation import Simulation

    bed = Path(args.bed)
    if not bed.exists():
        print(f"{bed} is missing: running scenarios/impact.yaml up to its relax stage first", flush=True)
        subprocess.run([sys.executable, "-m", "demwarp.scenario", str(ROOT / "scenarios" / "impact.yaml"), "--quiet",
                        "--device", "cpu", "--out", str(bed.parent), "--set", "output.vtk=false"], check=True)
    scene = load_scene(ROOT / "scenarios" / "impact.yaml",
                       [f"precision={args.precision}", "output.vtk=false", "stages=[{run: {steps: 1}}]",
                        f"solver.pair_list={args.pair_list}"])
    grains = read_grain_h5(bed, tuple(scene.materials), "--bed")
    sim = Simulation.from_scene(scene, device="cpu", grains=grains)
    dt, skin, rc = sim.model.time_step, sim.model.skin, 0.5 * scene.container.diameter
    sim.solver.advance(args.warm)
    times_demwarp, times_liggghts = [], []
    with tempfile.TemporaryDirectory() as tmp:
        data = Path(tmp) / "bed.data"
        write_data(data, grains, scene.materials["sand"].density, rc)
        for _ in range(args.repeat):  # interleaved, so that a slow spell of the machine hits both codes
            t = time.perf_counter()
            sim.solver.advance(args.steps)
            times_demwarp.append(time.perf_counter() - t)
            times_liggghts.append(run_liggghts(data, dt, skin, rc, args.steps, args.warm)[0])
    contacts = sim.solver.observables().contacts
    t_demwarp, t_liggghts = float(np.median(times_demwarp)), float(np.median(times_liggghts))
    pair_ratios = [b / a for a, b in zip(times_demwarp, times_liggghts)]

    n = grains.count
    out = {
        "date": time.strftime("%Y-%m-%d"), "grains": n, "contacts_at_end": contacts, "steps": args.steps,
        "time_step": dt, "skin": skin, "precision": args.precision, "device": "cpu (one core each)",
        "demwarp_seconds": t_demwarp, "liggghts_seconds": t_liggghts,
        "demwarp_grain_steps_per_s": n * args.steps / t_demwarp,
        "liggghts_grain_steps_per_s": n * args.steps / t_liggghts,
        "ratio_liggghts_over_demwarp": t_liggghts / t_demwarp,
        "pair_list": "half" if sim.contacts.half else "full",
        "repeat": args.repeat, "demwarp_runs_s": times_demwarp, "liggghts_runs_s": times_liggghts,
        "ratio_per_pair": pair_ratios,
    }
    print(f"{n} grains, {contacts} contacts, {args.steps} steps of {dt:.3g} s, skin {skin:.3g} m, demwarp {args.precision}"
          f" ({out['pair_list']} list); median of {args.repeat} interleaved runs each")
    print(f"demwarp  (Warp CPU, 1 core): {t_demwarp:8.2f} s  {out['demwarp_grain_steps_per_s']:.3g} grain-steps/s")
    print(f"LIGGGHTS 3.8 (serial):       {t_liggghts:8.2f} s  {out['liggghts_grain_steps_per_s']:.3g} grain-steps/s")
    print(f"ratio LIGGGHTS time / demwarp time: {out['ratio_liggghts_over_demwarp']:.2f} "
          f"({'demwarp faster' if t_demwarp < t_liggghts else 'LIGGGHTS faster'}); run by run: "
          + " ".join(f"{r:.2f}" for r in pair_ratios))
    if args.json:
        Path(args.json).write_text(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
