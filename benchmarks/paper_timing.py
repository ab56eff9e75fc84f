"""The study's trim, relax and impact at full scale on a pre-packed bed: wall time per stage (issue 5).

The settle of ~9.4·10^5 grains from a generated cloud takes 0.3-1.5 s of simulated time (10^5-10^6 steps), so
this benchmark starts instead from a dense bed: copies of the benchmarks' settled tile of study grains
(``benchmarks/data/tile.npz``, Table I sizes) mirrored side by side, stacked on top of each other and cut to the
study's 125 mm steel cylinder, as many grains as the scene asks for. The scene's own stages then run from
``trim`` on — relax 0.02 s and the 0.15 s impact of the study at full length unless shortened — through the
scene command's own code path (the grains go in as a CSV file), and the summary gives each stage's steps and
wall time. The time a settle takes per step is measured apart by ``benchmarks/throughput.py`` on the same
kind of bed; the number of steps a settle needs depends on the bed and is not estimated here.

    python benchmarks/paper_timing.py --device cuda                        # full-length relax and impact
    python benchmarks/paper_timing.py --device cuda --relax-time 0.005 --impact-duration 0.02   # shortened
    python benchmarks/paper_timing.py --device cuda --set solver.pair_list=half                 # a scene override
"""

from __future__ import annotations

import argparse
import math
import pathlib
import sys
import time

import numpy as np
import yaml

HERE = pathlib.Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
from throughput import tile_copies

try:
    import demwarp.kernels  # noqa: F401  (installed, or on PYTHONPATH with its kernels)
except ImportError:  # a plain checkout: the package from the repository
    sys.path.insert(0, str(HERE.parent))


def packed_cylinder(count: int, diameter: float, tile_path, margin: float = 1e-4):
    """About ``count`` grains of stacked tiles inside a cylinder of ``diameter`` [m] on z = 0 (a grain is kept
    when it lies ``margin`` [m] inside the wall). Returns (positions (N, 3) [m], radii (N,) [m])."""
    tile = np.load(tile_path)
    x, r, side, height = tile["x"], tile["radius"], float(tile["side"]), float(tile["height"])
    big_r = 0.5 * diameter
    nx = math.ceil(diameter / side) + 1
    layer_count = len(r) * math.pi * big_r**2 / side**2  # grains per tile layer inside the cylinder, about
    nz = math.ceil(count / layer_count) + 1  # a layer to spare (grains at the wall are cut), then the lowest kept
    pos, rad = tile_copies(x, r, side, height, nx, nz)  # mirrored side by side, stacked in height
    inside = np.hypot(pos[:, 0], pos[:, 1]) + rad <= big_r - margin
    pos, rad = pos[inside], rad[inside]
    keep = np.argsort(pos[:, 2], kind="stable")[: min(count, len(rad))]  # the lowest ``count`` grains
    return pos[keep], rad[keep]


def write_csv(path, pos, rad, material):
    """The grains as a scene's ``grains.file`` (columns x, y, z, radius, material)."""
    with open(path, "w") as fh:
        fh.write("x,y,z,radius,material\n")
        np.savetxt(fh, np.column_stack([pos, rad]), fmt="%.17g", delimiter=",",
                   footer="", comments="", newline=f",{material}\n")


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--scene", default=str(HERE.parent / "scenarios" / "paper" / "impact_phi0554.yaml"))
    p.add_argument("--device", default="cuda")
    p.add_argument("--out", default="/tmp/demwarp_paper_timing")
    p.add_argument("--count", type=int, default=None, help="grains (default: the scene's grains.count)")
    p.add_argument("--diameter", type=float, default=None,
                   help="container diameter [m] (default: the scene's; smaller for a quick check on a CPU)")
    p.add_argument("--relax-time", type=float, default=None, help="relax stage [s] (default: the scene's)")
    p.add_argument("--impact-duration", type=float, default=None, help="impact stage [s] (default: the scene's)")
    p.add_argument("--tile", default=str(HERE / "data" / "tile.npz"))
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="a scene override passed on to the scene command (e.g. solver.pair_list=half)")
    a = p.parse_args(argv)
    from demwarp.scenario import main as scenario_main

    scene = yaml.safe_load(pathlib.Path(a.scene).read_text())
    grains = scene["grains"]
    count = a.count or int(grains["count"])
    if a.diameter is not None:
        scene["container"]["diameter"] = a.diameter
    diameter = float(scene["container"]["diameter"])
    t0 = time.perf_counter()
    pos, rad = packed_cylinder(count, diameter, a.tile)
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    write_csv(out / "packed_bed.csv", pos, rad, grains["material"])
    print(f"packed bed: {len(rad)} grains, {pos[:, 2].max() + rad.max():.4f} m deep, written in "
          f"{time.perf_counter() - t0:.1f} s", flush=True)
    scene["grains"] = {"file": str(out / "packed_bed.csv"), "material": grains["material"]}
    stages = [s for s in scene["stages"] if next(iter(s)) != "settle"]
    for s in stages:
        kind, body = next(iter(s.items()))
        if kind == "relax" and a.relax_time is not None:
            body["time"] = a.relax_time
        if kind == "impact" and a.impact_duration is not None:
            body["duration"] = a.impact_duration
    scene["stages"] = stages
    scene["output"] = {**scene.get("output", {}), "vtk": False, "snapshot_every": 0, "checkpoint_every": 0}
    scene["name"] = f"{scene['name']}-timing"
    path = out / "scene.yaml"
    path.write_text(yaml.safe_dump(scene, sort_keys=False))
    overrides = [arg for kv in a.set for arg in ("--set", kv)]
    return scenario_main([str(path), "--device", a.device, "--out", str(out / "run"), "--quiet", *overrides])


if __name__ == "__main__":
    sys.exit(main())
