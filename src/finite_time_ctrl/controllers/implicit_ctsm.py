"""Implicit CTSM: Eq. (18) discretized so that the held torque stays smooth."""

from __future__ import annotations

from ._sampled import SampledData
from .ctsm import CTSM


class ImplicitCTSM(SampledData, CTSM):
    r"""CTSM of Eq. (18) with its sliding dynamics discretized implicitly.

    Beyond [SuZheng2011]_: sampled at T = 1 ms, the explicit CTSM chatters
    (the RMS second difference of link 1's torque is about 141 N m),
    because :math:`\mathrm{Sig}(\dot e)^{2-\gamma}` and
    :math:`\mathrm{Sig}(s)^r` are steep near zero and an explicit
    evaluation overshoots the sliding surface every period. This law
    makes each period's torque meet one implicit step of CTSM's own
    error dynamics,

    .. math:: \dot e_{k+1} = \dot e_k - T\,[\beta^{-1}\gamma^{-1}
              \mathrm{Sig}(\dot e_{k+1})^{2-\gamma} + k_1 s_{k+1}
              + k_2 \mathrm{Sig}(s_{k+1})^r],

    .. math:: s_{k+1} = e_{k+1} + \beta\,\mathrm{Sig}(\dot e_{k+1})^\gamma,
              \qquad e_{k+1} = e_k + \tfrac{T}{2}(\dot e_k + \dot e_{k+1}),

    the implicit treatment of sliding modes of Acary and Brogliato
    (Systems & Control Letters 59(5), 2010) and Huber, Acary and
    Brogliato (IEEE Trans. Automatic Control 61(10), 2016), met by the
    one-step predictive inversion of
    :mod:`~finite_time_ctrl.controllers._sampled` (exact model assumed).
    The residue of non-smoothness is a kink at the instant s reaches 0,
    which the continuous law has too.

    Declarations: CTSM's (not homogeneous; finite-time in continuous
    time, the limit T -> 0 of this law).

    Args:
        robot: Nominal robot model (also the model the law predicts with).
        beta: As for :class:`~finite_time_ctrl.CTSM`.
        gamma: As for :class:`~finite_time_ctrl.CTSM`.
        k1: As for :class:`~finite_time_ctrl.CTSM`.
        k2: As for :class:`~finite_time_ctrl.CTSM`.
        r: As for :class:`~finite_time_ctrl.CTSM`.

    Raises:
        GainError: As for :class:`~finite_time_ctrl.CTSM`.
        SettingError: (When run) if no control period is given: the
            law is held over the loop's ``dt``, or ``torque(..., dt=T)``.
    """

    cli_name = "ictsm"
    #: Its C++ twin in the engine (src/engine/sampled.cpp).
    engine_name = "implicit_ctsm"
    label = "I-CTSM"
    gain_help = (
        "as ctsm; implicit sampled-data, held over the loop's period "
        "(exact model assumed)"
    )

    def __init__(self, robot, *, beta, gamma, k1, k2, r):
        """Validate the gains (see the class docstring)."""
        super().__init__(robot, beta=beta, gamma=gamma, k1=k1, k2=k2, r=r)
        self._init_sampled()
