"""Make the benchmarks' bed tile: settle, trim and relax ``benchmarks/data/tile.yaml`` on the CPU and store its
grains (positions [m], radii [m], the box side and the stacking height) in ``benchmarks/data/tile.npz``.

    python benchmarks/make_tile.py            # about 3 minutes on one CPU core

``throughput.py`` stacks copies of the tile into beds of 10^4-10^6 grains. Box walls bound the tile, so copies
side by side or on top of each other do not overlap.
"""

import pathlib
import subprocess
import sys

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent


def main():
    scene = HERE / "data" / "tile.yaml"
    out = HERE.parent / "runs" / "benchmark-tile"
    subprocess.run([sys.executable, "-m", "demwarp.scenario", str(scene), "--out", str(out), "--quiet"], check=True)
    from demwarp.core.grains import read_grain_h5

    g = read_grain_h5(out / "checkpoint.h5", ["sand", "wall"], "tile")
    top = float(np.max(g.position[:, 2] + g.radius))
    side = 0.010
    assert np.all(np.abs(g.position[:, :2]) + g.radius[:, None] <= 0.5 * side + 1e-6), "a grain pokes through a wall"
    np.savez_compressed(HERE / "data" / "tile.npz", x=g.position, radius=g.radius, side=side, height=top + 1e-5)
    print(f"tile: {len(g.radius)} grains, {side * 1e3:.0f} mm box, {top * 1e3:.2f} mm high")


if __name__ == "__main__":
    main()
