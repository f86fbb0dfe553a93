"""CPU runtime settings that make GG-CNN inference and training fast.

**Precision.** A forward pass runs in float32, or in bfloat16 autocast (convolutions in
bfloat16 with float32 accumulation; weights stay float32): on CPUs with AMX or AVX512-BF16
it makes training steps and ``predict`` faster (scripts/bench.py perception measures both).
Elsewhere oneDNN emulates bfloat16, slower than float32 (:func:`native_bf16`).

**Memory** (process-wide). GG-CNN's last layers allocate ~25 MB of temporaries per 300 x 300
frame (GBs per training step). glibc's malloc serves blocks that large with fresh ``mmap`` pages, or trims them
back to the OS when they are freed, so every frame page-faults and zeroes them again, a
large share of the time of a forward pass and of a training step on the CPU. Keeping freed
blocks in the heap (``mallopt``) removes that cost. The settings are
process-wide and keep the heap at its peak size; they are a no-op off glibc.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import functools
from contextlib import AbstractContextManager

import torch

from mvp_tasks.validation import check_choice

_M_TRIM_THRESHOLD = -1
_M_MMAP_MAX = -4
_M_MMAP_THRESHOLD = -3
#: glibc's largest allowed mmap threshold on 64-bit systems (HEAP_MAX_SIZE / 2).
MMAP_THRESHOLD_BYTES = 32 * 1024 * 1024
#: Freed memory kept at the top of the heap before it goes back to the OS.
TRIM_THRESHOLD_BYTES = 512 * 1024 * 1024
#: The largest trim threshold ``mallopt`` takes (an int), for training processes.
MAX_TRIM_THRESHOLD_BYTES = 2**31 - 1


@functools.cache
def retain_freed_memory(use_mmap: bool = True) -> bool:
    """Keep freed memory for reuse instead of returning it to the OS; True if set.

    ``use_mmap=True`` (inference, in a process shared with the simulator): blocks under
    32 MB come from the heap and up to 512 MB of freed heap is kept. ``use_mmap=False``
    (a training process): every block comes from the heap and up to 2 GB is kept.
    """
    try:
        libc = ctypes.CDLL(ctypes.util.find_library("c") or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    mallopt.restype = ctypes.c_int
    if use_mmap:
        return bool(mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD_BYTES)) and bool(
            mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD_BYTES))
    return bool(mallopt(_M_MMAP_MAX, 0)) and bool(
        mallopt(_M_TRIM_THRESHOLD, MAX_TRIM_THRESHOLD_BYTES))


#: Arithmetic of a network's forward pass (see the module docstring).
PRECISIONS = ("fp32", "bf16")


def check_precision(value: str, field: str = "precision", choices: tuple[str, ...] = PRECISIONS) -> str:
    """``value`` if it is one of ``choices``, else a ``ValueError`` naming ``field`` (its config key)."""
    return check_choice(field, value, choices)


@functools.cache
def native_bf16() -> bool:
    """Whether this CPU computes bfloat16 in hardware (AMX tiles or AVX512-BF16)."""
    try:
        return bool(torch.cpu._is_amx_tile_supported() or torch.cpu._is_avx512_bf16_supported())
    except AttributeError:  # older torch: no probe, assume emulation
        return False


def resolve_precision(value: str, device: str = "cpu", field: str = "precision") -> str:
    """The precision a forward pass on ``device`` runs in, for a configured ``value``: one of
    :data:`PRECISIONS`, or ``"auto"`` (bf16 on a CPU with :func:`native_bf16`, else fp32).
    bfloat16 autocast is set up for the CPU only. A bad value raises ``ValueError`` naming
    ``field`` (its config key)."""
    check_precision(value, field, choices=(*PRECISIONS, "auto"))
    on_cpu = torch.device(device).type == "cpu"
    if value == "auto":
        return "bf16" if on_cpu and native_bf16() else "fp32"
    if value == "bf16" and not on_cpu:
        raise ValueError(f"{field}='bf16' is for device='cpu', got device={device!r}")
    return value


def autocast(precision: str) -> AbstractContextManager:
    """The autocast context of a forward pass in ``precision`` (a no-op for ``"fp32"``)."""
    return torch.autocast("cpu", dtype=torch.bfloat16, enabled=check_precision(precision) == "bf16")
