"""The planar impulse model compiled (:mod:`crashrecon.core._planar_kernels` through :mod:`~crashrecon.core._jit`).

Imported on the first array solve only (see :mod:`crashrecon.core._jit` for
the cache and a read-only install).
"""

from __future__ import annotations

from crashrecon.core import _planar_kernels as _source
from crashrecon.core._jit import compile_module

_compiled = compile_module(
    _source,
    (
        "_div", "_pdof", "_clock", "_vehicle", "contact_velocity", "contact_normal",
        "inverse_mass", "impulse", "velocities", "outputs",
        "_copy_out", "velocities_loop", "full_loop", "outputs_loop",
    ),
)  # fmt: skip

velocities_loop = _compiled["velocities_loop"]
full_loop = _compiled["full_loop"]
outputs_loop = _compiled["outputs_loop"]
