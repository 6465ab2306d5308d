"""The planar impulse model compiled (numba): :mod:`crashrecon.core._planar_kernels`, jitted.

The functions and loops of :mod:`~crashrecon.core._planar_kernels` are
compiled here as they are written there, with their calls to each other
bound to the compiled versions (one namespace of compiled functions), so the
physics has one source. ``cache=True`` keeps the machine code on disk,
keyed to that source file, so editing it recompiles everything: beside the
package in ``core/__pycache__``, or, where the installed package is
read-only, in the user's cache directory (``~/.cache/numba`` or
``$NUMBA_CACHE_DIR``); a process that can write neither compiles in memory
(some seconds, once per process). Imported on the first array solve only,
so that a single impact never starts numba.
"""

from __future__ import annotations

import types
from typing import Any

import numba as nb

from crashrecon.core import _planar_kernels as _source

#: Compiled once and cached on disk; IEEE division (inf, nan) as numpy; the GIL is
#: released, so that threads run blocks of samples in parallel.
OPTIONS: dict[str, Any] = {"cache": True, "nogil": True, "error_model": "numpy"}

_FUNCTIONS = ("_div", "_pdof", "_clock", "_vehicle", "impulse", "velocities", "outputs")
_LOOPS = ("velocities_loop", "full_loop", "outputs_loop")

_namespace: dict[str, Any] = dict(vars(_source))
for _name in _FUNCTIONS + _LOOPS:
    _fn = getattr(_source, _name)
    _namespace[_name] = nb.njit(**OPTIONS)(
        types.FunctionType(_fn.__code__, _namespace, _name, _fn.__defaults__)
    )

velocities_loop = _namespace["velocities_loop"]
full_loop = _namespace["full_loop"]
outputs_loop = _namespace["outputs_loop"]
impulse = _namespace["impulse"]
