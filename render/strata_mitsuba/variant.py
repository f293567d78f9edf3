"""Which Mitsuba variant renders: CUDA where a GPU is present, else Dr.Jit's LLVM backend
(many times faster than scalar_rgb here: a 256x256 Cornell box at 64 spp took 0.26 s against
13.4 s on 2 cores), else scalar_rgb."""

import ctypes.util
import glob
import os

# Dr.Jit needs a libLLVM newer than the LLVM 14/15 Debian 12 also ships (those fail with
# "Cannot select: fminimum"); scripts/bootstrap installs libllvm19.
_LLVM_MIN = 16


def _newest_libllvm():
    found = []
    for pattern in ("/usr/lib/x86_64-linux-gnu/libLLVM-*.so*", "/usr/lib/llvm-*/lib/libLLVM*.so*",
                    "/usr/lib64/libLLVM-*.so*", "/usr/lib/libLLVM-*.so*"):
        for path in glob.glob(pattern):
            name = os.path.basename(path)
            digits = "".join(c if c.isdigit() else " " for c in name.split(".so")[0]).split()
            if digits and int(digits[0]) >= _LLVM_MIN:
                found.append((int(digits[0]), path))
    return max(found)[1] if found else None


# Instancing in the JIT variants (llvm, cuda) costs JIT tracing per instance (Mitsuba 3
# issues 1017 and 1712): 1000 instances of a 128-triangle sphere took 87 s to render a 64x36
# image at 1 spp with llvm_ad_rgb here, 4000 did not finish in 120 s; scalar_rgb rendered
# 4000 in 0.01 s, and seed 3's plain (23 552 instances) at 320x180 and 16 spp in 10 s.
INSTANCED_NOTE = "the stage instances geometry, which Mitsuba's JIT variants trace per " \
                 "instance (Mitsuba 3 issues 1017, 1712): scalar_rgb"


def choose(wanted, instanced=False):
    """Sets and returns the variant for `wanted` (auto, cpu, cuda, llvm, scalar), with a note
    on why, or raises RuntimeError naming what is missing. `auto` takes scalar_rgb for a
    stage with instances, else CUDA where a GPU is present, else LLVM, else scalar; `cpu` the
    same without CUDA."""
    if "DRJIT_LIBLLVM_PATH" not in os.environ:
        lib = _newest_libllvm()
        if lib:
            os.environ["DRJIT_LIBLLVM_PATH"] = lib
    import mitsuba as mi
    available = set(mi.variants())
    order = {"auto": ["cuda_ad_rgb", "llvm_ad_rgb", "scalar_rgb"], "cuda": ["cuda_ad_rgb"],
             "cpu": ["llvm_ad_rgb", "scalar_rgb"], "llvm": ["llvm_ad_rgb"],
             "scalar": ["scalar_rgb"]}[wanted]
    tried = []
    if wanted in ("auto", "cpu") and instanced:
        order, tried = ["scalar_rgb"], [INSTANCED_NOTE]
    for v in order:
        if v not in available:
            tried.append("%s not built" % v)
            continue
        if v.startswith("cuda") and not _has_cuda():
            tried.append("no CUDA device")
            continue
        if v.startswith("llvm") and not _has_llvm():
            tried.append("no usable libLLVM (>= %d; scripts/bootstrap installs libllvm19)" % _LLVM_MIN)
            continue
        mi.set_variant(v)
        return v, "; ".join(tried)
    raise RuntimeError("no Mitsuba variant for --variant %s: %s" % (wanted, "; ".join(tried)))


def _has_cuda():
    if ctypes.util.find_library("cuda") is None and not os.path.exists("/dev/nvidia0"):
        return False
    import drjit as dr
    try:
        return bool(dr.has_backend(dr.JitBackend.CUDA))
    except Exception:  # noqa: BLE001 - a driver without a device
        return False


def _has_llvm():
    import drjit as dr
    try:
        return bool(dr.has_backend(dr.JitBackend.LLVM))
    except Exception:  # noqa: BLE001
        return False
