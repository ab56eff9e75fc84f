"""``python -m demwarp.view RUN``: a run in ParaView, set up: grains as spheres of their true radius coloured by
speed, the projectile, the translucent container (the script ``demwarp/io/paraview_scripts/view_state.py``, run by ParaView's
``pvbatch``, on a private Xvfb server where there is no display).

    python -m demwarp.view runs/impact-small                      # writes runs/impact-small/view.pvsm
    python -m demwarp.view runs/impact-small --png crater.png      # and a picture of the last frame
    paraview --state=runs/impact-small/view.pvsm                   # then open it in the ParaView GUI

Exit status: 0 done, 2 bad input (no such run, no VTK output, ParaView missing), 1 ParaView failed.
"""

from __future__ import annotations

import argparse
import contextlib
import os
import select
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

SCRIPT = Path(__file__).resolve().parent / "io" / "paraview_scripts" / "view_state.py"
NO_XVFB = "no display and no Xvfb: install xvfb (apt-get install xvfb) or run where there is a display"


def command(run, *, state=None, png=None, time=None, size=None, pvbatch=None, xvfb=None):
    """The pvbatch command line that makes the view (a list), or raise ``ValueError`` with a one-line reason (also
    when there is no display and no Xvfb to make one: :func:`virtual_display`)."""
    pvbatch = pvbatch or shutil.which("pvbatch")
    if pvbatch is None:
        raise ValueError("ParaView's pvbatch is not on PATH: install ParaView (e.g. apt-get install paraview "
                         "python3-paraview) or open RUN/vtk/series.pvd in ParaView by hand (README: Viewing)")
    series = Path(run) / "vtk" / "series.pvd"
    if not series.is_file():
        raise ValueError(f"{series}: no such file (is {run} a run folder written with output.vtk: true?)")
    if not os.environ.get("DISPLAY") and (xvfb or shutil.which("Xvfb")) is None:
        raise ValueError(NO_XVFB)
    args = [pvbatch, str(SCRIPT), str(run)]
    for flag, value in (("--state", state), ("--png", png), ("--time", time)):
        if value is not None:
            args += [flag, str(value)]
    if size:
        args += ["--size", *map(str, size)]
    return args


@contextlib.contextmanager
def virtual_display(xvfb=None, timeout: float = 60.0):
    """The environment to run a renderer in: this one where it has a DISPLAY, else one whose DISPLAY is a private
    Xvfb server, started for the block and stopped after it.

    The server picks a free display number itself and reports it once it accepts clients (``-displayfd``), so
    two views started together never race for a display, and it does not reset when its last client goes
    (``-noreset``): pvbatch connects more than once, and under load its next connection could meet a server
    still resetting and abort with "bad X server connection" (as under ``xvfb-run``, on a busy machine).
    ``timeout``: seconds to wait for the server [s]; RuntimeError if it does not come up."""
    if os.environ.get("DISPLAY"):
        yield dict(os.environ)
        return
    xvfb = xvfb or shutil.which("Xvfb")
    if xvfb is None:
        raise RuntimeError(NO_XVFB)
    read, write = os.pipe()
    with tempfile.TemporaryFile() as log:
        server = subprocess.Popen([xvfb, "-displayfd", str(write), "-screen", "0", "1280x1024x24", "-nolisten",
                                   "tcp", "-noreset"], pass_fds=(write,), stdin=subprocess.DEVNULL,
                                  stdout=subprocess.DEVNULL, stderr=log)
        os.close(write)
        try:
            number = b""
            while not number.endswith(b"\n"):
                ready, _, _ = select.select([read], [], [], timeout)
                chunk = os.read(read, 16) if ready else b""
                if not chunk:  # (timed out, or the server exited)
                    server.kill()
                    server.wait()
                    log.seek(0)
                    said = log.read().decode(errors="replace").strip().splitlines()
                    raise RuntimeError("Xvfb did not start: "
                                       + (said[-1] if said else f"no display within {timeout:g} s"))
                number += chunk
            yield {**os.environ, "DISPLAY": f":{int(number)}"}
        finally:
            os.close(read)
            if server.poll() is None:
                server.terminate()
                try:
                    server.wait(timeout=10)
                except subprocess.TimeoutExpired:
                    server.kill()
                    server.wait()


def run_pvbatch(args, *, timeout=None) -> subprocess.CompletedProcess:
    """Run a pvbatch command line (text output captured) on the display of :func:`virtual_display`."""
    with virtual_display() as env:
        return subprocess.run(args, capture_output=True, text=True, check=False, env=env, timeout=timeout)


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
    try:
        done = run_pvbatch(args)
    except RuntimeError as e:
        print(f"demwarp.view: {e}", file=sys.stderr)
        return 1
    lines = [x for x in done.stdout.splitlines() if x.startswith(("state:", "picture:"))]
    print("\n".join(lines))
    if done.returncode != 0 or not lines:
        tail = (done.stderr or done.stdout).strip().splitlines()[-1:] or ["(no output)"]
        print(f"demwarp.view: ParaView failed (exit {done.returncode}): {tail[0]}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
