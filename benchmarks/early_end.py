"""Could an impact end sooner than its cap without changing its measures? (issue 35, the cost per impact)

Two questions, answered from runs already made:

1. **t_c.** Each projectile series is cut where the speed has stayed below 1 % of V_p (the t_c threshold,
   ``analysis.STOP_FRACTION``) for ``T`` seconds, and t_c (``analysis.final_stop_time``) measured again on the
   cut series. Prints, for each ``T``, how many runs keep their t_c and the share of the window they would use.
   The runs: the frictional full-scale rows of ``docs/study/runs.csv`` (their trajectories in ``docs/study/traj/``)
   and the finished demwarp runs of the reduced campaign (``runs/reduced/demwarp/runs/*/``, where present).
2. **D_c.** For a run with grain frames in time (``--frames RUN``, e.g. the default scene's ``runs/impact-small``,
   which writes a frame every 10 ms), the crater diameter of each frame after the contact, measured as the impact
   stage measures it (``analysis.bed_crater_diameter``).

    python benchmarks/early_end.py [--quiet-times 0.005 0.01 0.015 0.02] [--frames runs/impact-small]
"""

from __future__ import annotations

import argparse
import pathlib
import sys

import numpy as np

ROOT = pathlib.Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))

from demwarp import analysis
from demwarp.results import open_result


def cut_stop_time(time, velocity, quiet, fraction=analysis.STOP_FRACTION):
    """(t_c of the series cut once the speed stayed below ``fraction`` V_p for ``quiet`` s, the cut instant [s];
    NaN when it never did, and then t_c of the whole series)."""
    speed = np.linalg.norm(velocity, axis=1)
    below = speed < fraction * speed[0]
    since = None
    for k, t in enumerate(time):
        since = (t if since is None else since) if below[k] else None
        if since is not None and t - since >= quiet:
            return analysis.final_stop_time(time[: k + 1], velocity[: k + 1]), float(t)
    return analysis.final_stop_time(time, velocity), float("nan")


def series():
    """(label, time [s], velocity (S, 3) [m/s]) of every finished frictional run at hand, from its contact."""
    import study_campaign

    out = []
    rows, traj = study_campaign.load_runs()
    for r in rows:
        if r["run"] in traj and study_campaign._friction_case(r) == "all":
            tr = traj[r["run"]]
            out.append((f"full {r['run']}", tr.time, tr.velocity))
    for done in sorted((ROOT / "runs" / "reduced" / "demwarp" / "runs").glob("*/done.json")):
        with open_result(done.parent / "result.h5") as res:
            tr = res.trajectory()
        out.append((f"reduced {done.parent.name}", tr.time, tr.velocity))
    return out


def stop_time_table(runs, quiet_times):
    for quiet in quiet_times:
        same, used, moved = 0, [], []
        for _, t, v in runs:
            whole = analysis.final_stop_time(t, v)
            cut, end = cut_stop_time(t, v, quiet)
            if (np.isnan(whole) and np.isnan(cut)) or cut == whole:
                same += 1
            else:
                moved.append(abs(cut - whole))
            used.append(end / t[-1] if np.isfinite(end) else 1.0)
        worst = f", by up to {1e3 * max(moved):.2f} ms" if moved else ""
        print(f"quiet {1e3 * quiet:4.0f} ms: t_c unchanged in {same} of {len(runs)} runs{worst}; "
              f"window used {np.mean(used):.2f} on average")


def crater_in_time(run):
    with open_result(run) as r:
        t0, spec, container = r.results["t_contact"], r.impact_spec(), r.container
        print(f"{run}: t_c {1e3 * r.results['final_stop_time']:.1f} ms, D_c at the end "
              f"{1e3 * r.results['crater_diameter']:.2f} mm")
        for k, t in enumerate(r.frame_times()):
            if t <= t0:
                continue
            f = r.frame(k)
            d_c = analysis.bed_crater_diameter(f["x"], f["radius"], container, centre=spec.position,
                                               d_max=2 * float(np.max(f["radius"])))
            print(f"  {1e3 * (t - t0):6.1f} ms after contact: D_c {1e3 * d_c:7.2f} mm")


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quiet-times", type=float, nargs="+", default=[0.005, 0.01, 0.015, 0.02])
    ap.add_argument("--frames", default=None, help="a run with grain frames in time: D_c against time")
    args = ap.parse_args(argv)
    stop_time_table(series(), args.quiet_times)
    if args.frames:
        crater_in_time(args.frames)


if __name__ == "__main__":
    main()
