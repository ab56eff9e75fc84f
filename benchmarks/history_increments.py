"""Do the contact histories lose increments in float32 the way positions do (issue 18, item 4)? Run by hand:

    python benchmarks/history_increments.py [--device cpu] [--steps 2000]

A bed at rest (the benchmarks' settled tile, study grains, Hertz + history + EPSD2, Δt = 8e-7 s) is relaxed in
float64, then stepped one step at a time. For every touching contact and every step, each component of the
change of the tangential spring ξ [m] and of the rolling torque history M [N m] is compared with half an ulp of
that component in float32: a smaller change is one that plain float32 would round away. The same count is taken
for the grains' positions (the drift Δt·v against half an ulp of x), the loss the mixed precision repairs, at
the tile's own coordinates (near the origin) and shifted to the middle of the study's bed (``x_study``).

Reported: the share of the changes below half an ulp, and the share of the total |change| they carry (what
float32 would lose of the motion), for ξ, M and x. Writes ``benchmarks/results/history_increments_<device>_<date>.json``.
"""

from __future__ import annotations

import argparse
import datetime
import json
import pathlib
import sys

import numpy as np

HERE = pathlib.Path(__file__).resolve().parent
try:
    import demwarp.kernels  # noqa: F401
except ImportError:
    sys.path.insert(0, str(HERE.parent))


#: [m] a grain of the tile moved to the middle of the study's bed (x, y half a radius out, z half the height)
STUDY_OFFSET = np.array([0.03, 0.03, 0.036])


def half_ulp32(a):
    """Half the spacing of float32 numbers at |a| (the largest change float32 rounds away)."""
    a = np.abs(np.asarray(a, dtype=np.float32))
    return 0.5 * np.spacing(a).astype(np.float64)


def lost(delta, value):
    """(share of the nonzero changes below half an ulp of the value, share of the total |change| they carry)."""
    d = np.abs(delta).ravel()
    h = half_ulp32(value).ravel()
    moving = d > 0
    if not moving.any():
        return float("nan"), float("nan")
    small = moving & (d < h)
    return float(small.sum() / moving.sum()), float(d[small].sum() / d[moving].sum())


def main(argv=None):
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--device", default="cpu")
    p.add_argument("--steps", type=int, default=2000)
    p.add_argument("--relax", type=int, default=25000, help="steps of relaxation before the measurement")
    p.add_argument("--out", default=str(HERE / "results"))
    a = p.parse_args(argv)
    sys.path.insert(0, str(HERE))
    from throughput import SCENE, stacked_bed

    from demwarp.config import load_scene_text
    from demwarp.core.simulation import Simulation, init_warp

    wp = init_warp()
    grains, width, _ = stacked_bed(1, HERE / "data" / "tile.npz")
    text = SCENE.format(precision="float64", mu=0.5, mur=0.05, mu_ss=0.52, mur_ss=0.3, width=width + 1e-5,
                        skin=3e-4, block=100, pair_list="full", slot_layout="row")
    sim = Simulation.from_scene(load_scene_text(text, source="<history>"), device=a.device, grains=grains)
    s, st, c = sim.solver, sim.state, sim.contacts
    s.advance(a.relax)

    def snapshot():
        rows = c.history_rows(st)
        return rows, st.to_host(("x",))["x"]

    rows, x = snapshot()
    rebuilds = c.rebuilds
    out = {"spring_t": [], "spring_r": [], "x": []}
    speeds = []
    for _ in range(a.steps):
        s.advance(1)
        new_rows, new_x = snapshot()
        out["x"].append((new_x - x, x))
        if c.rebuilds == rebuilds:  # the same slots hold the same pairs
            same = (new_rows["partner"] == rows["partner"]) & (np.arange(c.capacity)[None, :] <
                                                               np.minimum(rows["count"], new_rows["count"])[:, None])
            for name in ("spring_t", "spring_r"):
                old, new = rows[name][same], new_rows[name][same]
                touching = np.any(old != 0, axis=1) & np.any(new != 0, axis=1)
                out[name].append((new[touching] - old[touching], old[touching]))
        rebuilds = c.rebuilds
        rows, x = new_rows, new_x
        speeds.append(np.linalg.norm(st.to_host(("v",))["v"], axis=1))
    report = {}
    for name, parts in out.items():
        delta = np.concatenate([d for d, _ in parts]) if parts else np.zeros((0, 3))
        value = np.concatenate([v for _, v in parts]) if parts else np.zeros((0, 3))
        if name == "x_study":
            continue
        share, carried = lost(delta, value)
        report[name] = {"changes": int(np.count_nonzero(delta)), "share_below_half_ulp": share,
                        "share_of_change_lost": carried, "median_abs_value": float(np.median(np.abs(value))),
                        "median_abs_change": float(np.median(np.abs(delta[delta != 0]))) if delta.size else None}
    # the same drifts where the study's grains are (the tile sits at the origin, 13 mm high; the study's bed spans
    # 125 mm across and 72 mm up): half an ulp at the tile's coordinates shifted to mid-bed
    delta = np.concatenate([d for d, _ in out["x"]])
    value = np.concatenate([x for _, x in out["x"]]) + STUDY_OFFSET
    share, carried = lost(delta, value)
    report["x_study"] = {"changes": int(np.count_nonzero(delta)), "share_below_half_ulp": share,
                         "share_of_change_lost": carried, "median_abs_value": float(np.median(np.abs(value))),
                         "median_abs_change": float(np.median(np.abs(delta[delta != 0])))}
    v = np.concatenate(speeds)
    dev = wp.get_device(a.device)
    date = datetime.date.today().isoformat()
    result = {"meta": {"date": date, "device_name": dev.name, "grains": st.grain_count, "steps": a.steps,
                       "relax_steps": a.relax, "median_speed_m_s": float(np.median(v)),
                       "command": " ".join(["python", "benchmarks/history_increments.py", *sys.argv[1:]])},
              **report}
    for name, r in report.items():
        print(f"{name:9s}: {r['changes']} changes, {100 * r['share_below_half_ulp']:.3g} % below half a float32 ulp, "
              f"carrying {100 * r['share_of_change_lost']:.3g} % of the total change (median |value| "
              f"{r['median_abs_value']:.3g}, median |change| {r['median_abs_change']:.3g})")
    print(f"median grain speed {np.median(v):.3g} m/s")
    path = pathlib.Path(a.out) / f"history_increments_{'cuda' if dev.is_cuda else 'cpu'}_{date}.json"
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(result, indent=1))
    print(f"wrote {path}")


if __name__ == "__main__":
    main()
