"""Reading finished (or running) runs: the public face of :mod:`demwarp.io.reader`.

    from demwarp import results
    with results.open_result("runs/impact-small") as r:    # a run directory or its result.h5
        print(r.results)                                    # /results: δ, t_c, a_peak, D_c, φ, ...
        traj = r.trajectory()                               # from the first contact: time, depth y, V_y, a_y
    table = results.table("runs/paper")                     # one row per finished run: parameters + /results
"""

from .io.reader import Result, Trajectory, open_result, run_row, table

__all__ = ["Result", "Trajectory", "open_result", "run_row", "table"]
