"""Registers and stack frame of the force kernel's CUDA variants, without a GPU (run by hand):

    python benchmarks/cuda_frames.py            # sm_90 (H100, H200)

Warp's NVRTC compiles each variant to an sm_90 cubin here; the cubin's ``.nv.info`` section holds, per function,
its register count (EIATTR_REGCOUNT) and its stack frame in bytes (EIATTR_FRAME_SIZE): at the register cap
(``demwarp.kernels.forces.FORCE_KERNEL_REGISTERS``) a larger frame means values spilled to local memory, which
every thread of the launch carries, whether it takes the branch that needs them or not (benchmarks/NOTES.md §32);
the registers set how many threads an SM holds at once (:func:`occupancy`).
"""

from __future__ import annotations

import pathlib
import struct
import sys
import tempfile

HERE = pathlib.Path(__file__).resolve().parent
try:
    import demwarp.kernels  # noqa: F401  (installed, or on PYTHONPATH with its kernels)
except ImportError:  # a plain checkout: the package from the repository
    sys.path.insert(0, str(HERE.parent))

EIATTR = {0x2F: "registers", 0x11: "frame"}  # (EIATTR_REGCOUNT, EIATTR_FRAME_SIZE)


def _sections(data: bytes) -> dict:
    """{name: (offset, size, link, index)} of an ELF64 file's sections."""
    shoff, = struct.unpack_from("<Q", data, 0x28)
    entsize, count, names = struct.unpack_from("<HHH", data, 0x3A)
    heads = [struct.unpack_from("<IIQQQQIIQQ", data, shoff + i * entsize) for i in range(count)]
    base = heads[names][4]

    def name(at):
        return data[base + at: data.index(b"\0", base + at)].decode()

    return {name(h[0]): (h[4], h[5], h[6], i) for i, h in enumerate(heads)}


def cubin_functions(data: bytes) -> dict:
    """{function name: {"registers": n, "frame": bytes}} from a cubin's ``.nv.info``."""
    secs = _sections(data)
    off, size, link, _ = secs[".symtab"]
    by_index = {v[3]: v for v in secs.values()}
    strings = by_index[link][0]
    symbols = [data[strings + n: data.index(b"\0", strings + n)].decode()
               for n in (struct.unpack_from("<I", data, off + 24 * i)[0] for i in range(size // 24))]
    out = {}
    at, end = secs[".nv.info"][0], secs[".nv.info"][0] + secs[".nv.info"][1]
    while at < end:
        fmt, attr, length = data[at], data[at + 1], struct.unpack_from("<H", data, at + 2)[0]
        if fmt == 0x04:  # (EIFMT_SVAL: a length, then the value: here the symbol and a number)
            if attr in EIATTR:
                symbol, value = struct.unpack_from("<II", data, at + 4)
                out.setdefault(symbols[symbol], {})[EIATTR[attr]] = value
            at += 4 + length
        else:
            at += 4
    return out


#: sm_90 (H100, H200) per SM: registers, threads; registers are given to a warp in units of 256
SM90_REGISTERS, SM90_THREADS, REGISTER_UNIT = 65536, 2048, 256


def occupancy(registers: int, block: int = 256) -> float:
    """The share of an sm_90 SM's 2048 threads that blocks of ``block`` threads (Warp's default) at ``registers``
    per thread can hold at once, from the registers alone (the kernels use no shared memory)."""
    per_warp = -(-registers * 32 // REGISTER_UNIT) * REGISTER_UNIT
    warps = SM90_REGISTERS // per_warp
    blocks = min(warps // (block // 32), SM90_THREADS // block)
    return blocks * block / SM90_THREADS


def kernel_figures(kernel, arch: int = 90) -> dict:
    """{"registers", "frame"} of ``kernel``'s forward function compiled for ``arch``."""
    import warp as wp

    with tempfile.TemporaryDirectory() as d:
        (path,) = wp.compile_aot_module(kernel.module, arch=arch, use_ptx=False, module_dir=d)
        data = pathlib.Path(path).read_bytes()
    (figures,) = [v for k, v in cubin_functions(data).items() if k.endswith("kernel_forward")]
    return figures


def variants():
    """(label, kernel) of the force kernel variants a study run may take (half list, EPSD2, friction), with
    ``solver.body_contacts`` inline (one kernel) and apart (two)."""
    import warp as wp
    from demwarp.kernels import forces

    from demwarp.core.model import RollingModel

    epsd2 = int(RollingModel.EPSD2)
    for prec, compensated in (("float32", False), ("mixed", True)):
        for label, walls, bodies in (("pairs", False, False), ("pairs, walls", True, False),
                                     ("pairs, walls, projectiles", True, True)):
            yield f"{prec}: {label}", forces.make_grain_force_kernel(wp.float32, epsd2, True, walls, bodies, True,
                                                                     compensated)
        # solver.body_contacts: apart — the pairs' kernel, then the walls' and projectiles'
        pairs, bodies = forces.make_force_kernels(wp.float32, epsd2, True, True, True, True, compensated, True)
        yield f"{prec}: apart, the pairs", pairs
        yield f"{prec}: apart, walls and projectiles", bodies


def main():
    from warp._src import context

    from demwarp.core.simulation import init_warp

    init_warp()
    if 90 not in getattr(context.runtime, "nvrtc_supported_archs", ()):
        raise SystemExit("error: this Warp build has no NVRTC for sm_90")
    print("| force kernel variant (sm_90) | registers | stack frame [B] | occupancy (registers) |\n| --- | --- | --- | --- |")
    for label, kernel in variants():
        f = kernel_figures(kernel)
        print(f"| {label} | {f['registers']} | {f['frame']} | {occupancy(f['registers']):.1%} |", flush=True)


if __name__ == "__main__":
    main()
