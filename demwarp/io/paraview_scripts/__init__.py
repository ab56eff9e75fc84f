"""Scripts run by ParaView's own Python (``pvbatch``/``pvpython``), not imported by demwarp: ``view_state.py``
(started by ``python -m demwarp.view``). They live in a folder of their own because ParaView puts the script's
folder first on ``sys.path``, where a module named like a library (``paraview.py``, ``io``) would shadow it."""
