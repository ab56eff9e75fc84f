"""Warp kernels of demwarp: only ``@wp.kernel``, ``@wp.func``, ``wp.struct`` and ``wp.constant`` (docs/design.md §1,
§11).

Each module builds its kernels through a small factory (``make_*``) keyed by the scalar type and
the compile-time switches of a scene, so that a scene compiles only what it uses (docs/design.md §4). The
factories cache their kernels; each kernel is its own Warp module (``module="unique"``), compiled without its adjoint
(``enable_backward=False``: nothing differentiates through the solver; the adjoints made a force kernel's CUDA
build 3-7 times longer).

Modules: ``contact`` (the Hertz-Mindlin law), ``walls`` (plane and cylinder geometry), ``forces`` (force and
torque on every grain), ``projectile`` (the projectiles' walls, gravity and samples), ``integrate`` (velocity
Verlet), ``reduce`` (observables), ``cells`` (linked cells, the Verlet list), ``history`` (springs over a
rebuild), ``reorder`` (spatial reordering, gathers), ``grid`` (the last three in one namespace), ``rows`` (where a
neighbour row lives), ``packing`` (the history's packed copy), ``types`` (structs and the error word). A factory returns a namespace of its kernels by name.
"""
