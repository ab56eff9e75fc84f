"""The physics core: the static model (:mod:`~demwarp.core.model`), the device state, the contacts and their rows,
the solver and its helpers (restore points, step graphs, samples, instability errors) and the one assembly of a
:class:`~demwarp.core.simulation.Simulation` (docs/design.md §1-2). It reads the validated scene and the grains;
it knows no stage, no file but the schema's, and no command line."""
