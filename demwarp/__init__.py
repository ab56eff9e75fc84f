"""demwarp: a data-parallel discrete element method for dry granular matter on NVIDIA Warp.

``import demwarp`` is light: it loads no Warp module and initialises no device. The public modules:
``demwarp.config`` (scene files), ``demwarp.scenario`` (the command line and ``run_scene``), ``demwarp.sweep``
(sweeps), ``demwarp.results`` (reading runs), ``demwarp.analysis`` (measures), ``demwarp.plot`` (the study's
figure types), ``demwarp.grains`` (grain files). The architecture, one concept per module, is in docs/design.md.
"""

__version__ = "0.1.0"
