"""The grains of the angle-of-repose scene (scenarios/validation/angle_of_repose.yaml): a rough base and a column.

    python benchmarks/repose_grains.py          # writes scenarios/validation/angle_of_repose_grains.csv
    python benchmarks/repose_grains.py --full   # the full-size variant's (not kept in the repository: 1.5 MB)

The base: one layer of the study's grains (Table I sizes, 0.6-1.4 mm) on a hexagonal lattice of pitch 1.42 mm
over a disk of radius 24 mm, each resting on the floor (centre at z = R), to be glued by the scene's first stage:
the heap spreads on a rough floor, not on smooth steel (docs/physics.md §9.6). The column: COUNT grains on a
square lattice of pitch 1.45 mm inside the lifted cylinder (radius 8 mm, its bottom rim 1.5 mm above the floor,
above the base's tops), from z = 2.3 mm up, at rest: the scene's settle lets it fall onto the base.
"""

from __future__ import annotations

import argparse
import math
import pathlib

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
OUT = ROOT / "scenarios" / "validation" / "angle_of_repose_grains.csv"
DIAMETERS = np.array([0.0006, 0.0008, 0.0010, 0.0012, 0.0014])
WEIGHTS = np.array([21524, 128125, 643002, 128053, 21421], dtype=float)  # the study's Table I counts


def radii(rng, n):
    return 0.5 * rng.choice(DIAMETERS, size=n, p=WEIGHTS / WEIGHTS.sum())


def base(rng, radius=0.024, pitch=0.00142):
    """One layer on a hexagonal lattice over a disk of ``radius`` [m], each grain on the floor."""
    rows = int(radius / (pitch * math.sqrt(3) / 2)) + 1
    pts = []
    for j in range(-rows, rows + 1):
        y = j * pitch * math.sqrt(3) / 2
        shift = 0.5 * pitch * (j % 2)
        for i in range(-rows - 1, rows + 2):
            x = i * pitch + shift
            if math.hypot(x, y) <= radius:
                pts.append((x, y))
    r = radii(rng, len(pts))
    xy = np.array(pts)
    return np.column_stack([xy, r]), r


def column(rng, count, radius=0.008, pitch=0.00145, z0=0.0023):
    """``count`` grains on a square lattice of ``pitch`` [m] inside a cylinder of ``radius`` [m], from ``z0`` up."""
    r_max = 0.5 * DIAMETERS.max()
    k = int(radius / pitch) + 1
    layer = [(i * pitch, j * pitch) for i in range(-k, k + 1) for j in range(-k, k + 1)
             if math.hypot(i * pitch, j * pitch) <= radius - r_max - 1e-4]
    layers = math.ceil(count / len(layer))
    pts = [(x, y, z0 + m * pitch) for m in range(layers) for x, y in layer][:count]
    return np.array(pts), radii(rng, count)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=3000, help="grains in the column (default 3000)")
    ap.add_argument("--base-radius", type=float, default=0.024, help="the base disk's radius [m] (default 0.024)")
    ap.add_argument("--column-radius", type=float, default=0.008,
                    help="the lifted cylinder's radius [m] (default 0.008); the column fills it")
    ap.add_argument("--full", action="store_true",
                    help="the full-size variant's grains (scenarios/validation/angle_of_repose_full.yaml): 30000 in "
                         "a 40 mm cylinder on a 120 mm base, into angle_of_repose_full_grains.csv")
    ap.add_argument("--seed", type=int, default=11)
    ap.add_argument("--out", default=str(OUT))
    args = ap.parse_args(argv)
    if args.full:
        args.count, args.base_radius, args.column_radius = 30000, 0.06, 0.02
        args.out = str(OUT.with_name("angle_of_repose_full_grains.csv"))
    rng = np.random.default_rng(args.seed)
    b, rb = base(rng, args.base_radius)
    c, rc = column(rng, args.count, radius=args.column_radius)
    x = np.vstack([np.column_stack([b[:, 0], b[:, 1], rb]), c])
    r = np.concatenate([rb, rc])
    lines = ["x,y,z,radius"] + [f"{p[0]:.9g},{p[1]:.9g},{p[2]:.9g},{q:.9g}" for p, q in zip(x, r)]
    pathlib.Path(args.out).write_text("\n".join(lines) + "\n")
    print(f"wrote {args.out}: {len(rb)} base grains (glue below {1e3 * rb.max():.2f} mm) and {len(rc)} in the "
          f"column, up to z = {1e3 * c[:, 2].max():.1f} mm")


if __name__ == "__main__":
    main()
