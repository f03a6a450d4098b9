"""Which implementation the hot path runs: the C kernels or NumPy.

``finite_time_ctrl._kernels`` (``_kernels.c``) is an optional compiled
extension: it does the elementwise arithmetic of the control laws and of
RK4 in one call where NumPy needs a dozen, with the same IEEE operations
in the same order, hence the same bits (docs/performance.md). Where it was
not built (no compiler at install time), or with the environment variable
``FTC_KERNELS=0`` set before the package is imported, ``kernels`` is None
and the NumPy code runs instead.
"""

from __future__ import annotations

import os

kernels = None
"""The ``_kernels`` module, or None when the NumPy path runs."""

try:
    from . import _kernels as compiled
except ImportError:  # pragma: no cover - depends on the build
    compiled = None
"""The ``_kernels`` module if it was built, whatever ``FTC_KERNELS`` says."""

built = compiled is not None
"""Whether the compiled extension is importable at all."""

if compiled is not None and os.environ.get("FTC_KERNELS", "1") != "0":
    kernels = compiled

# What a kernel raises for an argument it cannot read as a contiguous
# float64 buffer of the right length (a strided view, a list, ...): the
# caller then runs the NumPy expression, which gives the same numbers.
KERNEL_INPUT_ERRORS = (TypeError, ValueError, BufferError)
