"""The pipeline: a scene's grains (a file, inline, a generated bed) and the checks before a run, the stages
(settle, trim, relax, impact, run) and the runner that drives them and writes the output (docs/design.md §2). The
command line (:mod:`demwarp.scenario`), ``demwarp.run`` and the sweeps sit on it."""
