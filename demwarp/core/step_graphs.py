"""Step blocks as captured graphs: a block's launches recorded once per shape and replayed without Python.

A block's *key* names everything its launches depend on (its length, the sampling phase, the address and
length of every array it touches and the rows' capacity). A key is captured the second time it comes: blocks
cut short by an output or a check come in many one-off lengths, and a capture costs more than launching the
block once. The :data:`GRAPH_CACHE` most recently used graphs are kept. Warp replays graphs on the CPU too. A
device or driver that cannot capture or launch a graph turns the graphs off: the blocks then run eagerly, with
the same result.
"""

from __future__ import annotations

import logging
from collections import OrderedDict

import warp as wp

log = logging.getLogger(__name__)

#: captured step blocks kept per solver (each holds its launches' arguments; a few kB to MB on a GPU)
GRAPH_CACHE = 16


class StepGraphs:
    """The captured blocks of one solver.

    Attributes:
        enabled: capture and replay blocks (False: every block launches eagerly).
        log: (steps, replayed?) of the recent blocks, for tests and benchmarks.
    """

    def __init__(self, device, *, enabled=True):
        self.device = device
        self.enabled = bool(enabled)
        self.log = []
        self._graphs = OrderedDict()  # key -> captured graph, least recently used first
        self._seen = OrderedDict()  # keys run once without a graph

    def run(self, key, steps: int, launch, load_modules):
        """Run a block of ``steps`` steps whose launches ``launch()`` issues: replayed if ``key`` was captured,
        captured if it was seen once, else launched eagerly. ``load_modules()`` loads every kernel before a
        capture (a graph cannot load modules). Returns whether a graph was replayed."""
        graph, replayed = None, False
        if self.enabled:
            graph = self._graphs.get(key)
            if graph is not None:
                self._graphs.move_to_end(key)
                replayed = True
            elif key in self._seen:
                graph = self._capture(key, launch, load_modules)
            else:
                self._seen[key] = None
                while len(self._seen) > 4 * GRAPH_CACHE:
                    self._seen.popitem(last=False)
        if graph is None:
            launch()
        else:
            try:
                wp.capture_launch(graph)
            except RuntimeError as exc:  # the driver would not instantiate it (nothing of it ran)
                log.warning("a captured block failed to launch on %s (%s): stepping without graphs", self.device, exc)
                self.enabled = False
                self._graphs.clear()
                launch()
                replayed = False
        self.log = (self.log + [(steps, replayed)])[-64:]
        return replayed

    def _capture(self, key, launch, load_modules):
        """Capture ``launch()`` as a graph (not run: :meth:`run` launches it); None if the capture fails."""
        load_modules()
        try:
            with wp.ScopedCapture(device=self.device, force_module_load=False) as capture:
                launch()
        except Exception as exc:  # noqa: BLE001  (e.g. a driver without conditional graph nodes)
            log.warning("graph capture failed on %s (%s): stepping without graphs", self.device, exc)
            self.enabled = False
            return None
        self._graphs[key] = capture.graph
        while len(self._graphs) > GRAPH_CACHE:  # layouts change (reordering keeps them, restores and growth do not)
            self._graphs.popitem(last=False)
        return capture.graph
