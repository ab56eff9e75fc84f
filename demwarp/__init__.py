"""demwarp: a data-parallel discrete element method for dry granular matter on NVIDIA Warp.

``import demwarp`` is light: it loads no Warp module and initialises no device. ``demwarp.run(scene, ...)`` runs a
scene from Python (:mod:`demwarp.api`). The public modules: ``demwarp.api`` (``run``),
``demwarp.config`` (scene files), ``demwarp.scenario`` (the command line and ``run_scene``), ``demwarp.sweep``
(sweeps), ``demwarp.results`` (reading runs), ``demwarp.analysis`` (measures), ``demwarp.plot`` (the study's
figure types), ``demwarp.core.grains`` (grain files), ``demwarp.workspace`` (where notebooks read runs and write figures),
``demwarp.view`` (a run in ParaView). The architecture, one concept per module, is in docs/design.md.
"""

from .version import __version__  # noqa: F401  (the package's version, demwarp.__version__)


def run(scene, **options):
    """Run a scene (a YAML path, YAML text or a Scene) and return its open result: :func:`demwarp.api.run`."""
    from .api import run as _run

    return _run(scene, **options)
