"""``python -m demwarp.view RUN``: a run in ParaView, set up: grains as spheres of their true radius coloured by
speed, the projectile, the translucent container (the script ``demwarp/io/paraview_scripts/view_state.py``, run by ParaView's
``pvbatch``, under ``xvfb-run`` where there is no display).

    python -m demwarp.view runs/impact-small                      # writes runs/impact-small/view.pvsm
    python -m demwarp.view runs/impact-small --png crater.png      # and a picture of the last frame
    paraview --state=runs/impact-small/view.pvsm                   # then open it in the ParaView GUI

Exit status: 0 done, 2 bad input (no such run, no VTK output, ParaView missing), 1 ParaView failed.
"""

from __future__ import annotations

import argparse
import os
import shutil
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parent / "io" / "paraview_scripts" / "view_state.py"


def command(run, *, state=None, png=None, time=None, size=None, pvbatch=None, xvfb=None):
    """The command line that makes the view (a list), or raise ``ValueError`` with a one-line reason."""
    pvbatch = pvbatch or shutil.which("pvbatch")
    if pvbatch is None:
        raise ValueError("ParaView's pvbatch is not on PATH: install ParaView (e.g. apt-get install paraview "
                         "python3-paraview) or open RUN/vtk/series.pvd in ParaView by hand (README: Viewing)")
    series = Path(run) / "vtk" / "series.pvd"
    if not series.is_file():
        raise ValueError(f"{series}: no such file (is {run} a run folder written with output.vtk: true?)")
    args = [pvbatch, str(SCRIPT), str(run)]
    for flag, value in (("--state", state), ("--png", png), ("--time", time)):
        if value is not None:
            args += [flag, str(value)]
    if size:
        args += ["--size", *map(str, size)]
    if not os.environ.get("DISPLAY"):
        xvfb = xvfb or shutil.which("xvfb-run")
        if xvfb is None:
            raise ValueError("no display and no xvfb-run: install xvfb (apt-get install xvfb xauth) or run where "
                             "there is a display")
        args = [xvfb, "-a", *args]
    return args


def main(argv=None) -> int:
    p = argparse.ArgumentParser(prog="python -m demwarp.view", description=__doc__.split("\n\n")[0])
    p.add_argument("run", help="a run folder (the one holding result.h5 and vtk/)")
    p.add_argument("--state", help="where to write the ParaView state (default RUN/view.pvsm)")
    p.add_argument("--png", help="also write a picture here")
    p.add_argument("--time", type=float, help="the simulated time to show [s] (default: the last frame)")
    p.add_argument("--size", type=int, nargs=2, metavar=("W", "H"), help="picture size in pixels (1600 1000)")
    a = p.parse_args(argv)
    try:
        args = command(a.run, state=a.state, png=a.png, time=a.time, size=a.size)
    except ValueError as e:
        print(f"demwarp.view: {e}", file=sys.stderr)
        return 2
    done = subprocess.run(args, capture_output=True, text=True, check=False)
    lines = [x for x in done.stdout.splitlines() if x.startswith(("state:", "picture:"))]
    print("\n".join(lines))
    if done.returncode != 0 or not lines:
        tail = (done.stderr or done.stdout).strip().splitlines()[-1:] or ["(no output)"]
        print(f"demwarp.view: ParaView failed (exit {done.returncode}): {tail[0]}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
