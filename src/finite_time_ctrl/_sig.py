r"""The signed power of Eq. (6) of [SuZheng2011]_.

.. math:: \mathrm{Sig}(x)^a = [|x_1|^a \operatorname{sgn}(x_1), \ldots,
          |x_n|^a \operatorname{sgn}(x_n)]^T
"""

from __future__ import annotations

import numpy as np


def sig(x, a):
    r"""Return :math:`\mathrm{Sig}(x)^a` element-wise, Eq. (6).

    ``sgn(0) = 0``, so ``sig(0, a) = 0`` for every ``a > 0``. The function is
    continuous but, for ``a < 1``, not Lipschitz at 0.

    Args:
        x: Array of any shape.
        a: Exponent, a scalar or an array broadcastable to ``x``, ``a > 0``.

    Returns:
        Array of the broadcast shape of ``x`` and ``a``.
    """
    return np.copysign(np.abs(x) ** a, x)
