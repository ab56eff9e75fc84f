"""Command line: ``python -m demwarp.scenario SCENE.yaml [--device …] [--out DIR] [--set KEY=VALUE …] [--quiet]``.

Runs the scene's stages and writes DIR/result.h5 (H5MD), DIR/scene.yaml (the fully resolved
scene) and prints a summary. Exit status: 0 on success; 2 on bad input; 3 on a numerical
instability (the last good state is kept); 130 on interruption (Ctrl-C or SIGTERM; the output
written so far stays readable). Every error is one line naming the key or the cause.
"""

from __future__ import annotations

import argparse
import logging
import signal
import sys

from .errors import ConfigError, DemwarpError

log = logging.getLogger("demwarp")


class Interrupted(Exception):
    """Ctrl-C or SIGTERM."""


def _on_sigterm(signum, frame):
    raise Interrupted()


def build_parser():
    p = argparse.ArgumentParser(prog="python -m demwarp.scenario", description="Run a demwarp scene file.")
    p.add_argument("scene", help="scene file (YAML)")
    p.add_argument("--device", help="cpu, cuda or cuda:N (default: the scene's device key, auto)")
    p.add_argument("--out", help="output directory (default: the scene's output.directory)")
    p.add_argument("--set", action="append", default=[], metavar="KEY=VALUE",
                   help="override a key by its dotted path, e.g. --set stages.run.time=0.01 (repeatable)")
    p.add_argument("--quiet", action="store_true", help="no progress bar and no log lines")
    return p


def run_scene(scene, *, device=None, out=None, quiet=False):
    """Run every stage of ``scene``; returns the :class:`demwarp.runner.Runner` (closed)."""
    from .runner import Runner
    from .simulation import Simulation
    from .stages import STAGES

    if device is not None and device != "auto":
        import re

        if not re.fullmatch(r"cpu|cuda(:\d+)?", device):
            raise ConfigError([("--device", f"must be cpu, cuda or cuda:N, got {device!r}")])
    sim = Simulation.from_scene(scene, device=device)
    runner = Runner(sim, out or scene.output.directory, quiet=quiet)
    try:
        runner.start()
        for index, stage in enumerate(scene.stages):
            STAGES[stage.kind](runner, stage, index)
        runner.finish()
    finally:
        runner.close()
    return runner


def summary_lines(runner):
    """The summary printed at the end of a run."""
    sim = runner.sim
    o = sim.solver.observables()
    lines = [f"demwarp: {sim.grains.count} grains on {sim.device} ({sim.model.variant}), "
             f"time step {sim.model.time_step:.3g} s = {sim.model.time_step / sim.model.rayleigh_time:.3f} T_R"]
    for r in runner.records:
        rate = r.steps / r.wall_seconds if r.wall_seconds > 0 else float("inf")
        lines.append(f"  {r.name:<12} {r.steps:>9d} steps  t = {r.t_start:.6g} → {r.t_end:.6g} s  "
                     f"wall {r.wall_seconds:.2f} s  ({rate:.0f} steps/s)")
    lines.append(f"  final: kinetic energy {o.kinetic_energy:.6g} J, contacts {o.contacts}, "
                 f"neighbour rebuilds {o.rebuilds}")
    lines.append(f"  output: {runner.out_dir / 'result.h5'}")
    return lines


def main(argv=None) -> int:
    from .config import load_scene

    args = build_parser().parse_args(argv)
    logging.basicConfig(level=logging.WARNING if args.quiet else logging.INFO, format="%(levelname)s: %(message)s",
                        stream=sys.stderr)
    logging.getLogger("demwarp").setLevel(logging.WARNING if args.quiet else logging.INFO)
    previous = signal.signal(signal.SIGTERM, _on_sigterm)
    try:
        scene = load_scene(args.scene, overrides=args.set)
        runner = run_scene(scene, device=args.device, out=args.out, quiet=args.quiet)
    except ConfigError as exc:
        for line in exc.lines():
            print(f"error: {line}", file=sys.stderr)
        return exc.exit_code
    except DemwarpError as exc:
        print(f"error: {exc}", file=sys.stderr)
        return exc.exit_code
    except (KeyboardInterrupt, Interrupted):
        print("error: interrupted; the output written so far is kept", file=sys.stderr)
        return 130
    finally:
        signal.signal(signal.SIGTERM, previous)
    for line in summary_lines(runner):
        print(line)
    return 0


if __name__ == "__main__":
    sys.exit(main())
