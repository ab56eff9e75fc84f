"""Command line: ``demwarp SCENE.yaml [--device …] [--out DIR] [--overwrite] [--set KEY=VALUE …] [--quiet]``, or
``demwarp --resume DIR [SCENE.yaml] [--device …] [--quiet]``; ``demwarp --version``. ``python -m demwarp.scenario``
is the same command.

Runs the scene's stages and writes DIR/result.h5 (H5MD), DIR/scene.yaml (the fully resolved
scene), DIR/checkpoint.h5 (at the end of each stage, every ``output.checkpoint_every`` seconds and
on interruption) and prints a summary. ``--resume DIR`` continues from DIR/checkpoint.h5 with the
scene stored in it. Exit status: 0 on success; 2 on bad input; 3 on a numerical instability (the
last good state is checkpointed); 130 on interruption (Ctrl-C or SIGTERM: a checkpoint is written
at the end of the step block and the output stays readable). Every error is one line naming the
key or the cause.
"""

from __future__ import annotations

import argparse
import logging
import signal
import sys
from pathlib import Path

from .errors import ConfigError, DemwarpError, OutputError
from .pipeline.runner import Interrupted

log = logging.getLogger("demwarp")


def program_name() -> str:
    """How the user called us: ``demwarp`` (the console script) or ``python -m demwarp.scenario``."""
    import os

    return "demwarp" if os.path.basename(sys.argv[0] or "") == "demwarp" else "python -m demwarp.scenario"


def version_line() -> str:
    """``demwarp X.Y.Z (warp-lang A.B.C, Python D.E.F)``, without importing Warp."""
    import platform
    from importlib import metadata

    from .version import __version__

    try:
        warp = metadata.version("warp-lang")
    except metadata.PackageNotFoundError:
        warp = "not installed"
    return f"demwarp {__version__} (warp-lang {warp}, Python {platform.python_version()})"


def build_parser():
    p = argparse.ArgumentParser(prog=program_name(), description="Run a demwarp scene file.")
    p.add_argument("scene", nargs="?", help="scene file (YAML); with --resume only if it is the run's own scene "
                                            "(the checkpoint holds the scene)")
    p.add_argument("--device", help="cpu, cuda or cuda:N (default: the scene's device key, auto)")
    p.add_argument("--out", help="output directory (default: the scene's output.directory)")
    p.add_argument("--overwrite", action="store_true",
                   help="replace the run already in the output directory (its files, vtk/ included, are removed)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a key by its dotted path, e.g. --set stages.run.time=0.01 (repeatable)")
    p.add_argument("--resume", metavar="DIR", help="continue the run whose checkpoint.h5 is in DIR")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no log lines")
    p.add_argument("--version", action="version", version=version_line())
    return p


_current_runner = []


def _on_signal(signum, frame):
    """First SIGTERM/SIGINT: stop at the end of the step block (checkpoint); a second one: at once (exit 130, the
    output written so far kept)."""
    if _current_runner and not _current_runner[-1].stop_requested:
        _current_runner[-1].request_stop()
        return
    raise KeyboardInterrupt()


def run_scene(scene, *, device=None, out=None, quiet=False, resume=None, overwrite=False):
    """Run every stage of ``scene`` (or continue from the checkpoint in the folder ``resume``; ``scene``, if given
    then, must be the run's own); returns the :class:`demwarp.pipeline.runner.Runner` (closed). The output folder is locked
    for the run (a second run there is refused); a new run refuses a folder that holds another run unless
    ``overwrite``."""
    from .io.run_dir import RunDirectory

    if device is not None and device != "auto":
        import re

        if not re.fullmatch(r"cpu|cuda(:\d+)?", device):
            raise ConfigError([("--device", f"must be cpu, cuda or cuda:N, got {device!r}")])
    if resume is not None:
        with RunDirectory(resume, mode="resume", option="--resume"):
            return _resume(resume, device, quiet, given=scene)
    from .core.simulation import Simulation
    from .pipeline.stages import model_needs

    sim = Simulation.from_scene(scene, device=device, check_overlaps=True, needs=model_needs(scene))  # (bad input
    # stops before any file)
    folder = out or scene.output_directory
    with RunDirectory(folder, mode="overwrite" if overwrite else "new", option="--out",
                      taken=f"continue it with --resume {folder}, replace it with --overwrite, or choose another "
                            f"folder") as folder:
        from .io.run_dir import new_run_id

        return _run(sim, folder.path, quiet, data=None, run_id=new_run_id())


def _resume(folder, device, quiet, given=None):
    """Continue the run in ``folder`` from its checkpoint (which must belong to its result file; a ``given`` scene
    must be the one stored in it)."""
    from .core.simulation import restore
    from .io.checkpoint import checkpoint_scene, read_checkpoint, result_run_id
    from .pipeline.stages import model_needs

    folder = Path(folder)
    data = read_checkpoint(folder / "checkpoint.h5", where="--resume")
    if not (folder / "result.h5").is_file():
        raise ConfigError([("--resume", f"no result.h5 in {folder} to continue")])
    run_id = str(data["attrs"].get("run_id", ""))
    if result_run_id(folder / "result.h5", where="--resume") != run_id:
        raise ConfigError([("--resume", (f"{folder}: checkpoint.h5 belongs to another run than result.h5 (run ids "
                                        f"differ); the run cannot be continued from it"))])
    try:
        scene = checkpoint_scene(data, str(folder / "checkpoint.h5"))
        if given is not None:
            _check_same_scene(given, scene, folder)
        sim = restore(scene, data, device, needs=model_needs(scene))
    except (KeyError, ValueError, TypeError, IndexError) as exc:
        raise ConfigError([("--resume", (f"{folder / 'checkpoint.h5'} is damaged (a part missing or of the wrong "
                                        f"shape: {str(exc)[:120]}); the run cannot be continued from it"))]) from None
    return _run(sim, folder, quiet, data=data, run_id=run_id)


#: keys of the resolved scene that the run derived (a scene file's ``auto`` becomes a number) or that name where it
#: wrote: a scene given with --resume is not compared on them
_RESOLVED_KEYS = {"time_step", "device", "solver.skin", "solver.pair_list", "solver.slot_layout",
                  "solver.body_contacts", "output.directory"}


def _check_same_scene(given, stored, folder):
    """Refuse (ConfigError) a scene given with --resume that differs from the run's stored scene, naming the first
    key that differs."""
    from .config import scene_to_dict

    def walk(a, b, path):
        if path in _RESOLVED_KEYS:
            return None
        if isinstance(a, dict) and isinstance(b, dict):
            for key in list(a) + [k for k in b if k not in a]:
                found = walk(a.get(key), b.get(key), f"{path}.{key}" if path else str(key))
                if found:
                    return found
            return None
        if isinstance(a, list) and isinstance(b, list) and len(a) == len(b):
            for k, (x, y) in enumerate(zip(a, b)):
                found = walk(x, y, f"{path}[{k}]")
                if found:
                    return found
            return None
        return None if a == b else (path, a, b)

    found = walk(scene_to_dict(given), scene_to_dict(stored), "")
    if found:
        key, mine, theirs = found
        raise ConfigError([(f"--resume: {key}", (f"the scene file says {mine!r}, the run in {folder} was started with "
                                                f"{theirs!r}; leave the scene file out to continue the run as it was, "
                                                f"or start a new run"))])


def _run(sim, folder, quiet, *, data, run_id):
    """The stages of ``sim``'s scene from where ``data`` (a checkpoint, or None) left off, written to ``folder``."""
    from .pipeline.runner import Runner
    from .pipeline.stages import STAGES

    scene = sim.scene
    runner = Runner(sim, folder, quiet=quiet, resume=data, run_id=run_id)
    _current_runner.append(runner)
    try:
        if data is None:
            runner.start()
        for index, stage in enumerate(scene.stages):
            if index < runner.stage_index:
                continue
            if index > runner.stage_index:
                runner.begin_stage(index)
            STAGES[stage.kind](runner, stage, index)
        runner.finish()
    except OutputError as exc:  # (no room: the last complete checkpoint is kept, and the run goes on from it)
        if (Path(folder) / "checkpoint.h5").is_file() and "--resume" not in str(exc):
            raise OutputError(f"{exc}; continue with: {program_name()} --resume {folder}") from None
        raise
    finally:
        _current_runner.remove(runner)
        runner.close()
    return runner


def summary_lines(runner):
    """The summary printed at the end of a run."""
    sim = runner.sim
    o = sim.solver.observables()
    lines = [(f"demwarp: {sim.grains.count} grains on {sim.device} ({sim.model.variant}), "
             f"time step {sim.model.time_step:.3g} s = {sim.model.time_step / sim.model.rayleigh_time:.3f} T_R")]
    for r in runner.records:
        rate = f"  ({r.steps / r.wall_seconds:.0f} steps/s)" if r.steps and r.wall_seconds > 0 else ""
        lines.append(f"  {r.name:<12} {r.steps:>9d} steps  t = {r.t_start:.6g} → {r.t_end:.6g} s  "
                     f"wall {r.wall_seconds:.2f} s{rate}")
        if r.info:
            lines.append("               " + ", ".join(
                f"{k} = {v:.5g}" if isinstance(v, float) else f"{k} = {v}" for k, v in r.info.items()))
    memory = sim.device_memory()
    pool = f", the device pool {memory['device_pool'] / 1e6:.1f} MB" if "device_pool" in memory else ""
    lines.append(f"  final: kinetic energy {o.kinetic_energy:.6g} J, contacts {o.contacts}, "
                 f"neighbour rebuilds {o.rebuilds}; device arrays {memory['total'] / 1e6:.1f} MB "
                 f"({memory['total'] / max(sim.state.grain_count, 1):.0f} B per grain){pool}")
    if runner.results:
        lines.append("  results (SI): " + ", ".join(f"{k} = {v:.5g}" for k, v in sorted(runner.results.items())))
    lines.append(f"  output: {runner.out_dir / 'result.h5'}")
    return lines


def main(argv=None) -> int:
    from .config import load_scene

    parser = build_parser()
    args = parser.parse_args(argv)
    usage = _usage_problem(args)
    if usage:
        print(f"error: {usage}", file=sys.stderr)
        return 2
    logging.basicConfig(level=logging.WARNING if args.quiet else logging.INFO, format="%(levelname)s: %(message)s",
                        stream=sys.stderr)
    logging.getLogger("demwarp").setLevel(logging.WARNING if args.quiet else logging.INFO)
    previous = {sig: signal.signal(sig, _on_signal) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        scene = load_scene(args.scene, overrides=args.set) if args.scene else None
        runner = run_scene(scene, device=args.device, out=args.out, quiet=args.quiet, resume=args.resume,
                           overwrite=args.overwrite)
    except ConfigError as exc:
        for line in exc.lines():
            print(f"error: {line}", file=sys.stderr)
        return exc.exit_code
    except DemwarpError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exc.exit_code
    except Interrupted as exc:
        print(f"error: interrupted; checkpoint written, continue with: {program_name()} --resume "
              f"{exc.args[0] if exc.args else 'DIR'}", file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print("error: interrupted; the output written so far is kept", file=sys.stderr)
        return 130
    except (OSError, UnicodeError, OverflowError, RecursionError, MemoryError) as exc:
        print(f"error: {_os_problem(exc)}", file=sys.stderr)
        return 2
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    for line in summary_lines(runner):
        print(line)
    return 0


def _usage_problem(args) -> str:
    """What is wrong with the command line's combination of arguments, or an empty string."""
    if args.resume is None:
        return "" if args.scene else "give a scene file (or --resume DIR to continue a run)"
    given = [name for name, on in (("--set", args.set), ("--out", args.out), ("--overwrite", args.overwrite)) if on]
    if given:
        return (f"--resume: {' and '.join(given)} cannot go with it: a run continues as it was, with the scene and "
                f"the folder of its checkpoint")
    return ""


def _os_problem(exc) -> str:
    """One line for an operating-system or encoding error (a path, a permission, a full disk, a bad byte)."""
    from .io.run_dir import no_space

    if isinstance(exc, OSError) and no_space(exc):
        return f"no space left writing {exc.filename or 'the output'}: free some disk space; the last checkpoint " \
               f"is kept"
    if isinstance(exc, UnicodeError):
        return f"a file is not UTF-8 text ({str(exc)[:200]})"
    if isinstance(exc, RecursionError):
        return "an input is nested too deeply to read"
    if isinstance(exc, MemoryError):
        return "out of host memory: the scene is too large for this machine"
    if isinstance(exc, OverflowError):
        return f"a number is too large ({str(exc)[:200]})"
    where = f" {exc.filename}" if getattr(exc, "filename", None) else ""
    return f"cannot use{where}: {exc.strerror or exc}"


def _exit_interrupted(signum, frame):
    """A SIGTERM or SIGINT once the run has ended (its output written): exit 130 at once."""
    import os

    os._exit(130)


def cli():
    """The ``demwarp`` command and ``python -m demwarp.scenario``: :func:`main`, with a signal arriving as main
    returns (it has restored the handlers) exiting 130, and one arriving once it has returned ignored: the run's
    outcome is decided, and the interpreter's shutdown puts the default handlers back, which would end the process
    as -15 instead of its exit status."""
    for sig in (signal.SIGTERM, signal.SIGINT):
        signal.signal(sig, _exit_interrupted)
    code = main()
    for sig in (signal.SIGTERM, signal.SIGINT):  # (an ignored signal stays ignored through the shutdown)
        signal.signal(sig, signal.SIG_IGN)
    sys.exit(code)


if __name__ == "__main__":
    cli()
