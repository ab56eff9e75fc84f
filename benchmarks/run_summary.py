"""A run's small summary for the record: /results, the stages' attributes and the projectile series (decimated),
from a result.h5 too large to keep. Run by hand:

    python benchmarks/run_summary.py RUN_DIR OUT.json [--every 10]
"""

from __future__ import annotations

import argparse
import json
import pathlib

import h5py
import numpy as np


def plain(v):
    a = np.asarray(v)
    if a.dtype.kind in "SUO":
        return str(v.decode() if isinstance(v, bytes) else v)
    return a.item() if a.size == 1 else a.tolist()


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("run")
    p.add_argument("out")
    p.add_argument("--every", type=int, default=10, help="keep every N-th projectile sample")
    a = p.parse_args(argv)
    with h5py.File(pathlib.Path(a.run) / "result.h5", "r") as f:
        out = {"results": {k: plain(v) for k, v in f["results"].attrs.items()} if "results" in f else {},
               "stages": {k: {kk: plain(vv) for kk, vv in g.attrs.items()} for k, g in f["stages"].items()},
               "grains": int(f["particles/grains/radius"].shape[0]),
               "scene_yaml": str(f["parameters"].attrs["scene_yaml"])}
        if "observables/projectile/position" in f:
            g = f["observables/projectile"]
            out["projectile"] = {"time": g["position/time"][:: a.every].tolist()}
            for name in ("position", "velocity", "force"):
                out["projectile"][name] = g[f"{name}/value"][:: a.every].tolist()
    pathlib.Path(a.out).write_text(json.dumps(out))
    print(json.dumps({k: out[k] for k in ("results", "grains")}, indent=1))


if __name__ == "__main__":
    main()
