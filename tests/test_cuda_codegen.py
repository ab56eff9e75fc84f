"""The CUDA code of the kernels a study run uses compiles for an H100/H200 (sm_90), on any machine.

Warp's NVRTC compiles CUDA modules without a GPU, so a machine without one (CI) still checks that every
kernel of the GPU path builds: the force kernel in the variants a study run takes (the half list, the CUDA
default, with and without projectiles; the full list too), the projectile kernels, the integrators,
the reductions, the neighbour search and the row gathers. The numbers the kernels give on a GPU are tested
by the rest of the suite where a GPU is present.
"""

import pytest

from demwarp.core.simulation import init_warp


def _kernels(namespace):
    import warp as wp

    items = namespace if isinstance(namespace, (tuple, list)) else vars(namespace).values()
    return [k for k in items if isinstance(k, wp.Kernel)]


def _study_modules(scalar):
    import warp as wp
    from demwarp.kernels.forces import make_force_kernels, make_grain_force_kernel
    from demwarp.kernels.grid import make_gather, make_grid_kernels
    from demwarp.kernels.integrate import make_integrators
    from demwarp.kernels.projectile import make_projectile_kernels
    from demwarp.kernels.reduce import make_reductions
    from demwarp.kernels.walls import make_wall_motion

    from demwarp.core.model import RollingModel

    epsd2 = int(RollingModel.EPSD2)
    kernels = [make_grain_force_kernel(scalar, epsd2, True, True, projectiles, half)
               for projectiles, half in ((False, True), (True, True), (False, False), (True, False))]
    kernels += _kernels(make_projectile_kernels(scalar, epsd2, True)) + [make_wall_motion(scalar)]
    kernels += _kernels(make_integrators(scalar)) + _kernels(make_reductions(scalar)) + _kernels(
        make_grid_kernels(scalar))
    if scalar == wp.float32:  # the mixed precision: compensated drift, samples and contact distances
        kernels += _kernels(make_projectile_kernels(scalar, epsd2, True, True, True)) + _kernels(
            make_integrators(scalar, True))
        kernels += [make_grain_force_kernel(scalar, epsd2, True, True, True, True, True)]
        kernels += list(make_force_kernels(scalar, epsd2, True, True, True, True, True, True))  # (body_contacts: apart)
    for dtype in (wp.int32, scalar, wp.types.vector(3, scalar)):
        kernels += _kernels(make_gather(dtype))
    return list({id(k.module): k.module for k in kernels}.values())


def test_study_kernels_compile_for_sm90(tmp_path):
    wp = init_warp()
    from warp._src import context

    if 90 not in getattr(context.runtime, "nvrtc_supported_archs", ()):
        pytest.skip("this Warp build has no NVRTC for sm_90 (CUDA code cannot be compiled here)")
    modules = _study_modules(wp.float32)
    assert len(modules) >= 10
    for module in modules:
        paths = wp.compile_aot_module(module, arch=90, use_ptx=False, module_dir=tmp_path)
        assert paths and all(p.exists() and p.stat().st_size > 0 for p in paths), module.name


def test_the_force_kernel_keeps_its_register_cap_on_sm90():
    """benchmarks/cuda_frames.py reads each variant's registers and stack frame from its sm_90 cubin: the force
    kernel stays within FORCE_KERNEL_REGISTERS (what the occupancy of a launch rests on), and the pairs-only variant
    carries the smallest frame (walls and projectiles add live values that spill)."""
    wp = init_warp()
    from warp._src import context

    if 90 not in getattr(context.runtime, "nvrtc_supported_archs", ()):
        pytest.skip("this Warp build has no NVRTC for sm_90 (CUDA code cannot be compiled here)")
    import sys
    from pathlib import Path

    sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "benchmarks"))
    import cuda_frames
    from demwarp.kernels.forces import FORCE_KERNEL_REGISTERS

    figures = {label: cuda_frames.kernel_figures(k) for label, k in cuda_frames.variants() if label.startswith("float32")}
    assert all(0 < f["registers"] <= FORCE_KERNEL_REGISTERS[wp.float32] for f in figures.values()), figures
    assert figures["float32: pairs"]["frame"] == min(f["frame"] for label, f in figures.items()
                                                      if "apart" not in label), figures
    # apart, the pair loop carries no more than the pairs alone, and neither kernel as much as the one kernel
    inline = figures["float32: pairs, walls, projectiles"]["frame"]
    assert figures["float32: apart, the pairs"]["frame"] <= figures["float32: pairs"]["frame"] + 8, figures
    assert figures["float32: apart, walls and projectiles"]["frame"] < inline, figures
