"""The packing fraction a bed preparation gives, against its control (issue 17), run by hand on a GPU:

    python benchmarks/bed_packing.py --controls 0.52:0.3 1.0:0.5 0.1:0.3 --set container.diameter=0.05 \\
        grains.count=150000                                  # a narrow calibration column, the study's height
    python benchmarks/bed_packing.py --controls 0.52:0.3      # full scale: the study's scene as it is

Each control ``MU:MU_R`` is the sliding and rolling friction of every pair during the settle (the study's way to
set φ: ``stages.settle.friction`` / ``rolling_friction``); the friction is the scene's own again afterwards. The
scene (default ``scenarios/paper/impact_phi0554.yaml``) runs its stages up to and including the trim: the cloud
falls and settles until the kinetic energy per grain is below the scene's threshold, then the surface is trimmed
flat. Recorded per control: grains left, surface height (the study's beds: 67.0-76.5 mm), bulk and core packing
fractions, the settle's simulated time, steps and final kinetic energy, and the wall time of each stage.

Rows go to ``OUT/bed_packing_<device>_<date>.csv`` (and ``.json``), appended as each bed finishes.
"""

from __future__ import annotations

import argparse
import csv
import datetime
import json
import pathlib
import sys
import tempfile

import yaml

HERE = pathlib.Path(__file__).resolve().parent
try:
    import demwarp.kernels  # noqa: F401  (installed, or on PYTHONPATH with its kernels)
except ImportError:
    sys.path.insert(0, str(HERE.parent))

COLUMNS = ("scene", "friction", "rolling_friction", "overrides", "precision", "container_diameter_m", "grains_generated",
           "grains", "surface_height_m", "packing_fraction", "packing_fraction_core", "settle_time_s", "settle_steps",
           "settle_kinetic_energy_per_grain_J", "settled", "settle_wall_s", "trim_wall_s", "device", "date")


def bed_scene_text(path: pathlib.Path) -> str:
    """The scene's YAML with its stages cut after the (first) trim."""
    raw = yaml.safe_load(path.read_text())
    stages = []
    for stage in raw["stages"]:
        stages.append(stage)
        if "trim" in stage:
            break
    raw["stages"] = stages
    return yaml.safe_dump(raw, sort_keys=False)


def run_bed(scene_path, friction, rolling_friction, overrides, device, work):
    from demwarp.config import load_scene_text
    from demwarp.results import open_result
    from demwarp.scenario import run_scene

    out = work / f"bed_{friction:g}_{rolling_friction:g}"
    sets = [f"stages.settle.friction={friction}", f"stages.settle.rolling_friction={rolling_friction}",
            *overrides, f"output.directory={out}", "output.vtk=false", "output.snapshot_every=0"]
    scene = load_scene_text(bed_scene_text(scene_path), overrides=sets, source=str(scene_path),
                            base_dir=str(scene_path.parent))
    run_scene(scene, device=device, quiet=True)
    with open_result(out) as r:
        stages = r.stages
        res = r.results
    settle = next(v for k, v in stages.items() if k.endswith("settle"))
    trim = next(v for k, v in stages.items() if k.endswith("trim"))
    return {
        "scene": scene_path.name, "friction": friction, "rolling_friction": rolling_friction,
        "overrides": " ".join(overrides), "precision": scene.precision,
        "container_diameter_m": scene.container.diameter, "grains_generated": scene.grains.count,
        "grains": int(trim["grain_count"]), "surface_height_m": float(res["surface_height"]),
        "packing_fraction": float(res["packing_fraction"]),
        "packing_fraction_core": float(res.get("packing_fraction_core", float("nan"))),
        "settle_time_s": float(settle["t_end"] - settle["t_start"]), "settle_steps": int(settle["steps"]),
        "settle_kinetic_energy_per_grain_J": float(settle["kinetic_energy_per_grain"]),
        "settled": bool(settle["settled"]), "settle_wall_s": float(settle["wall_seconds"]),
        "trim_wall_s": float(trim["wall_seconds"]),
    }


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--scene", default=str(HERE.parent / "scenarios" / "paper" / "impact_phi0554.yaml"))
    p.add_argument("--controls", nargs="+", default=["0.52:0.3"], help="MU:MU_R of the settle, one bed each")
    p.add_argument("--set", nargs="*", default=[], dest="overrides", help="scene overrides for every bed")
    p.add_argument("--device", default="cuda:0")
    p.add_argument("--out", default=str(HERE / "results"))
    p.add_argument("--tag", default="")
    a = p.parse_args(argv)
    from demwarp.core.simulation import init_warp

    wp = init_warp()
    dev = wp.get_device(a.device)
    date = datetime.date.today().isoformat()
    out = pathlib.Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    stem = out / f"bed_packing_{'cuda' if dev.is_cuda else 'cpu'}{a.tag}_{date}"
    work = pathlib.Path(tempfile.mkdtemp(prefix="demwarp-beds-"))
    rows = []
    for control in a.controls:
        mu, mu_r = (float(x) for x in control.split(":"))
        row = run_bed(pathlib.Path(a.scene), mu, mu_r, a.overrides, a.device, work)
        row.update(device=dev.name, date=date)
        rows.append(row)
        with open(stem.with_suffix(".csv"), "w", newline="") as f:
            w = csv.DictWriter(f, fieldnames=COLUMNS)
            w.writeheader()
            w.writerows(rows)
        stem.with_suffix(".json").write_text(json.dumps(rows, indent=1))
        print(f"settle μ {mu:g} μ_r {mu_r:g}: {row['grains']} grains, surface {row['surface_height_m'] * 1e3:.2f} mm, "
              f"φ {row['packing_fraction']:.4f} (core {row['packing_fraction_core']:.4f}); settle "
              f"{row['settle_time_s']:.3f} s simulated in {row['settle_wall_s']:.0f} s (settled: {row['settled']}), "
              f"trim {row['trim_wall_s']:.0f} s", flush=True)


if __name__ == "__main__":
    main()
