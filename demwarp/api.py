"""Running a scene from Python: ``demwarp.run`` (the command line's ``python -m demwarp.scenario`` as a function).

    import demwarp
    r = demwarp.run("scenarios/impact.yaml", overrides=["grains.count=2000"], device="cpu", out="runs/try")
    print(r.results["penetration_depth"])          # the run's /results (SI)
    traj = r.trajectory()                          # the projectile from its first contact
    r.close()                                      # (or: with demwarp.run(...) as r: ...)

The scene is a path to a YAML file, YAML text, or a :class:`demwarp.config.Scene`. Progress shows as a bar
(tqdm: a widget in Jupyter, with ipywidgets installed, else text) and the log lines (stage starts and ends, the
figures of each stage, warnings) go to ``sys.stderr``, which Jupyter shows under the cell; ``quiet=True`` keeps
warnings only. Bad input raises :class:`demwarp.errors.ConfigError` (each message names the key), numerical trouble
:class:`demwarp.errors.InstabilityError` (the last good state kept in the run folder's checkpoint).
"""

from __future__ import annotations

import logging
import sys
from contextlib import contextmanager
from pathlib import Path


def run(scene, *, overrides=(), device=None, out=None, overwrite=False, quiet=False, resume=None):
    """Run every stage of ``scene`` and return its :class:`demwarp.results.Result` (the open ``result.h5``).

    ``overrides``: ``--set``-style ``key=value`` strings applied to a file or text scene. ``device``: ``cpu``,
    ``cuda``, ``cuda:N`` or ``auto`` (the scene's ``device`` when None). ``out``: the run folder (default the
    scene's ``output.directory``; relative to the current directory). ``overwrite``: replace another run's files
    there. ``resume``: a run folder to continue from its checkpoint (``scene`` then None, or the run's own).
    """
    from .config import Scene, load_scene, load_scene_text
    from .results import open_result
    from .scenario import run_scene, summary_lines

    if isinstance(scene, (str, Path)) and (isinstance(scene, Path) or "\n" not in scene):
        scene = load_scene(scene, overrides=list(overrides))
    elif isinstance(scene, str):
        scene = load_scene_text(scene, overrides=list(overrides), source="<scene text>", base_dir=str(Path.cwd()))
    elif scene is not None and not isinstance(scene, Scene):
        raise TypeError(f"scene must be a path, YAML text or a demwarp.config.Scene, not {type(scene).__name__}")
    elif overrides:
        raise ValueError("overrides apply to a scene file or text; for a Scene use dataclasses.replace")
    with _log_to_stderr(quiet):
        runner = run_scene(scene, device=device, out=out, quiet=quiet, resume=resume, overwrite=overwrite)
        for line in summary_lines(runner):  # (what the command line prints at the end: the stages, /results)
            logging.getLogger("demwarp").info(line.strip())
    return open_result(runner.out_dir)


@contextmanager
def _log_to_stderr(quiet):
    """demwarp's log lines to ``sys.stderr`` for the duration of a run (at INFO, or WARNING when quiet), unless the
    caller's logging already handles them."""
    log = logging.getLogger("demwarp")
    previous = log.level
    log.setLevel(logging.WARNING if quiet else logging.INFO)
    handler = None
    if not log.handlers and not logging.getLogger().handlers:
        handler = logging.StreamHandler(sys.stderr)
        handler.setFormatter(logging.Formatter("%(levelname)s: %(message)s"))
        log.addHandler(handler)
    try:
        yield
    finally:
        if handler is not None:
            log.removeHandler(handler)
        log.setLevel(previous)
