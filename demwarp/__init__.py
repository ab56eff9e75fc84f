"""demwarp: a data-parallel discrete element method for dry granular matter on NVIDIA Warp.

``import demwarp`` is light: it loads no Warp module and initialises no device. The pieces:
``demwarp.config`` (scene files), ``demwarp.model`` (static model), ``demwarp.state`` (device arrays),
``demwarp.contacts`` (neighbour list and contact history), ``demwarp.projectile`` (large bodies),
``demwarp.solver`` (time stepping), ``demwarp.simulation`` (building them from a scene), ``demwarp.bed``
(bed generation), ``demwarp.stages`` and ``demwarp.runner`` (settle, trim, relax, impact, run),
``demwarp.h5md``, ``demwarp.paraview`` and ``demwarp.checkpoint`` (files), ``demwarp.analysis`` (measures and
literature correlations), ``demwarp.scenario`` (the command line).
"""

__version__ = "0.1.0"
