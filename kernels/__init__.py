"""Warp kernels of demwarp: only ``@wp.kernel``, ``@wp.func`` and ``wp.constant`` (DESIGN §1, style.md §Code 1).

Each module builds its kernels through a small factory (``make_*``) keyed by the scalar type and
the compile-time switches of a scene, so that a scene compiles only what it uses (DESIGN §4). The
factories cache their kernels; each kernel is its own Warp module (``module="unique"``), compiled without its adjoint
(``enable_backward=False``: nothing differentiates through the solver; the adjoints made a force kernel's CUDA
build 3-7 times longer).

Modules: ``contact`` (the Hertz-Mindlin law), ``walls`` (plane and cylinder geometry), ``forces``
(force and torque on every grain), ``grid`` (neighbour search, history remapping, reordering),
``integrate`` (velocity Verlet), ``reduce`` (observables).
"""
