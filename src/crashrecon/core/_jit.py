"""Compiles the per-sample kernels of the core with numba (internal).

A kernel module (:mod:`crashrecon.core._planar_kernels`,
:mod:`crashrecon.core._collinear_kernels`) is plain Python on floats: one
sample of the physics, and the loops that run it over 1-D arrays. A single
solve calls those functions as they are, without numba; :func:`compile_module`
compiles the same functions for arrays, with their calls to each other bound
to the compiled versions (one namespace of compiled functions), so that the
physics has one source.

``cache=True`` keeps the machine code on disk, keyed to the kernel module's
source file (editing it recompiles all of its functions): beside the package
in ``core/__pycache__``, or, where the installed package is read-only, in the
user's cache directory (``~/.cache/numba`` or ``$NUMBA_CACHE_DIR``); a process
that can write neither compiles in memory (some seconds, once per process).
This module is imported on the first array solve only, so that a single
solve never starts numba.
"""

from __future__ import annotations

import types
from typing import Any

import numba as nb

#: Compiled once and cached on disk; IEEE division (inf, nan) as numpy; the GIL is
#: released, so that threads run ranges of samples in parallel.
OPTIONS: dict[str, Any] = {"cache": True, "nogil": True, "error_model": "numpy"}


def compile_module(source: types.ModuleType, names: tuple[str, ...]) -> dict[str, Any]:
    """``name → compiled function`` for ``names`` of ``source``, calling each other compiled."""
    namespace: dict[str, Any] = dict(vars(source))
    for name in names:
        fn = getattr(source, name)
        namespace[name] = nb.njit(**OPTIONS)(
            types.FunctionType(fn.__code__, namespace, name, fn.__defaults__)
        )
    return {name: namespace[name] for name in names}
