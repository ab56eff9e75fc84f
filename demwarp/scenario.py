"""Command line: ``python -m demwarp.scenario SCENE.yaml [--device …] [--out DIR] [--set KEY=VALUE …]
[--resume DIR] [--quiet]``.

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

from .errors import ConfigError, DemwarpError
from .runner import Interrupted

log = logging.getLogger("demwarp")


def build_parser():
    p = argparse.ArgumentParser(prog="python -m demwarp.scenario", description="Run a demwarp scene file.")
    p.add_argument("scene", help="scene file (YAML)")
    p.add_argument("--device", help="cpu, cuda or cuda:N (default: the scene's device key, auto)")
    p.add_argument("--out", help="output directory (default: the scene's output.directory)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a key by its dotted path, e.g. --set stages.run.time=0.01 (repeatable)")
    p.add_argument("--resume", metavar="DIR", help="continue the run whose checkpoint.h5 is in DIR")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no log lines")
    return p


_current_runner = []


def _on_signal(signum, frame):
    """First SIGTERM/SIGINT: stop at the end of the step block (checkpoint); a second SIGINT: at once."""
    if _current_runner and not _current_runner[-1].stop_requested:
        _current_runner[-1].request_stop()
        return
    raise KeyboardInterrupt()


def run_scene(scene, *, device=None, out=None, quiet=False, resume=None):
    """Run every stage of ``scene`` (or continue from the checkpoint in the folder ``resume``);
    returns the :class:`demwarp.runner.Runner` (closed)."""
    from .runner import Runner
    from .simulation import Simulation
    from .stages import STAGES

    if device is not None and device != "auto":
        import re

        if not re.fullmatch(r"cpu|cuda(:\d+)?", device):
            raise ConfigError([("--device", f"must be cpu, cuda or cuda:N, got {device!r}")])
    data = None
    if resume is not None:
        from pathlib import Path

        from .io.checkpoint import checkpoint_scene, read_checkpoint, restore_simulation

        data = read_checkpoint(Path(resume) / "checkpoint.h5")
        if not (Path(resume) / "result.h5").is_file():
            raise ConfigError([("--resume", f"no result.h5 in {resume} to continue")])
        scene = checkpoint_scene(data, str(Path(resume) / "checkpoint.h5"))
        sim = restore_simulation(scene, data, device)
        out = resume
    else:
        sim = Simulation.from_scene(scene, device=device, check_overlaps=True)  # bad input stops before any file
    runner = Runner(sim, out or scene.output.directory, quiet=quiet, resume=data)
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
    finally:
        _current_runner.remove(runner)
        runner.close()
    return runner


def summary_lines(runner):
    """The summary printed at the end of a run."""
    sim = runner.sim
    o = sim.solver.observables()
    lines = [f"demwarp: {sim.grains.count} grains on {sim.device} ({sim.model.variant}), "
             f"time step {sim.model.time_step:.3g} s = {sim.model.time_step / sim.model.rayleigh_time:.3f} T_R"]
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

    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.WARNING if args.quiet else logging.INFO, format="%(levelname)s: %(message)s",
                        stream=sys.stderr)
    logging.getLogger("demwarp").setLevel(logging.WARNING if args.quiet else logging.INFO)
    previous = {sig: signal.signal(sig, _on_signal) for sig in (signal.SIGTERM, signal.SIGINT)}
    try:
        scene = load_scene(args.scene, overrides=args.set) if args.resume is None else None
        runner = run_scene(scene, device=args.device, out=args.out, quiet=args.quiet, resume=args.resume)
    except ConfigError as exc:
        for line in exc.lines():
            print(f"error: {line}", file=sys.stderr)
        return exc.exit_code
    except DemwarpError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exc.exit_code
    except Interrupted as exc:
        print(f"error: interrupted; checkpoint written, continue with --resume {exc.args[0] if exc.args else 'DIR'}",
              file=sys.stderr)
        return 130
    except KeyboardInterrupt:
        print("error: interrupted; the output written so far is kept", file=sys.stderr)
        return 130
    finally:
        for sig, handler in previous.items():
            signal.signal(sig, handler)
    for line in summary_lines(runner):
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
