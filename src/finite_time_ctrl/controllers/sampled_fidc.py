"""Sampled-data FIDC: Eq. (7) made to keep its theory under a held torque."""

from __future__ import annotations

from ._sampled import SampledData
from .fidc import FIDC


class SampledFIDC(SampledData, FIDC):
    r"""FIDC of Eq. (7) for a torque held over each control period T.

    Beyond [SuZheng2011]_, whose Theorem 1 is a continuous-time result:
    sampled with a zero-order hold, plain FIDC stops at a floor, O(T^2) in
    tracking (about 4e-8 rad on link 2 of Section 5 at 1 ms). This law
    keeps the error dynamics of Eq. (9) as its target but meets it in the
    sampled loop, by the one-step predictive inversion of
    :mod:`~finite_time_ctrl.controllers._sampled`: each period's torque
    is chosen so that the nominal model's predicted output
    :math:`e + \tfrac{T}{2}\dot e` at :math:`t_{k+1}` equals one implicit
    step of Eq. (9) (the consistent discretization of Polyakov,
    Efimov and Brogliato, SIAM J. Control Optim. 57(1), 2019), with the
    velocity offset the hold forces estimated from the last two periods
    and removed. See docs/theory.md, "Sampled-data control".

    Declarations: in the limit T -> 0 the law is FIDC, and its theory
    (homogeneity of degree a1 - 1 with weights (2, a1 + 1), finite-time
    stability) is FIDC's. The implicit step itself is homogeneous in the
    discrete sense, :math:`\Phi_T(\Delta_\varepsilon x) = \Delta_\varepsilon
    \Phi_{\varepsilon^k T}(x)`, which the theory tests check. All of this
    assumes the model is exact: with a mismatched plant the predicted
    state is wrong by O(T^2) per period and a floor returns (a paper arm
    whose M22 is 0.76 against the model's 0.62 stops link 2 at 4.5e-3
    rad, plain FIDC at 3.8e-3). It assumes exact measurements too: the
    offset estimate differentiates positions three times, and with a
    position noise of 1e-6 rad the law does worse than FIDC (see
    docs/theory.md).

    Args:
        robot: Nominal robot model (also the model the law predicts with).
        Kp: As for :class:`~finite_time_ctrl.FIDC`.
        Kd: As for :class:`~finite_time_ctrl.FIDC`.
        a1: As for :class:`~finite_time_ctrl.FIDC`.
        a2: As for :class:`~finite_time_ctrl.FIDC`.

    Raises:
        GainError: As for :class:`~finite_time_ctrl.FIDC`.
        SettingError: (When run) if no control period is given: the
            law is held over the loop's ``dt``, or ``torque(..., dt=T)``.
    """

    cli_name = "sfidc"
    #: Its C++ twin in the engine (src/engine/sampled.cpp).
    engine_name = "sampled_fidc"
    label = "SD-FIDC"
    gain_help = (
        "as fidc; sampled-data, held over the loop's period (exact model "
        "assumed)"
    )

    def __init__(self, robot, *, Kp, Kd, a1, a2=None):
        """Validate the gains (see the class docstring)."""
        super().__init__(robot, Kp=Kp, Kd=Kd, a1=a1, a2=a2)
        self._init_sampled()
