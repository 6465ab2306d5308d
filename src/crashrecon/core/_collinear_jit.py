"""The collinear impact compiled (:mod:`crashrecon.core._collinear_kernels` through :mod:`~crashrecon.core._jit`).

Imported on the first array solve only (see :mod:`crashrecon.core._jit` for
the cache and a read-only install).
"""

from __future__ import annotations

from crashrecon.core import _collinear_kernels as _source
from crashrecon.core._jit import compile_module

impact_loop = compile_module(_source, ("impact", "impact_loop"))["impact_loop"]
