r"""The measured claims of docs/compare.md, checked on a short comparison.

The paper's arm, 1 s horizons (the move over the first 0.5 s, then
rest), two seeds, FIDC against IDC and CTSM.

Why FIDC amplifies sensor noise, and by how much. At rest the true
errors are ~0 and the law sees the noise n alone: FIDC commands
:math:`M K_d \mathrm{Sig}(n)^{a_2}` where IDC commands :math:`M K_d n`
(velocity noise; :math:`K_p` and :math:`a_1` for position noise). For
Gaussian n of standard deviation σ the ratio of the two RMS torques is

.. math:: \rho(a) = \sigma^{a - 1} \sqrt{E|z|^{2a}},\qquad
          E|z|^{p} = 2^{p/2}\,\Gamma(\tfrac{p + 1}{2}) / \sqrt{\pi},

and so is the ratio of their RMS second differences (a linear filter of
i.i.d. samples scales both alike). The effective gain
:math:`K_d |\dot e|^{a_2 - 1}` grows without bound as :math:`\dot e \to
0`: the finer the sensor, the larger ρ. The table's roughness is the RMS
over the whole horizon: IDC's noise term is the same in motion and at
rest, FIDC's is ρ times IDC's in the rest half (from 0.5 s to 1 s) and
at least 0 in motion, so the ratio is at least ρ/√2 ≈ 0.71 ρ; we
require ρ/2, leaving 30 % for M(q) differing between the move and the
rest. There is no upper bound as simple: the noise makes the arm move a
little, and FIDC's velocity term amplifies that motion's small
velocities too (on a 2 s horizon the position-noise ratio is 1.2 ρ).
"""

from __future__ import annotations

import math

import pytest

from finite_time_ctrl.comparison import SCENARIOS, compare

A1 = 0.5  # FIDC's default a1; a2 = 2 a1 / (1 + a1)
A2 = 2 * A1 / (1 + A1)


def _rho(sigma, a):
    moment = 2**a * math.gamma((2 * a + 1) / 2) / math.sqrt(math.pi)
    return sigma ** (a - 1) * math.sqrt(moment)


@pytest.fixture(scope="module")
def summary():
    table = compare(
        "paper_2dof",
        ["fidc", "idc", "ctsm"],
        ["nominal", "noise", "velocity_noise"],
        seeds=2,
        t_final=1.0,
    )
    assert table["success"].all()
    # Worst joint per member, then the mean over the seeds.
    worst = table.groupby(["scenario", "controller", "seed"]).max(
        numeric_only=True
    )
    return worst.groupby(["scenario", "controller"]).mean()


def _ratio(summary, scenario, metric="tau_rms_second_difference"):
    return (
        summary.loc[(scenario, "fidc"), metric]
        / summary.loc[(scenario, "idc"), metric]
    )


def test_fidc_settles_faster_than_idc_nominally(summary):
    """Section 5: "a faster response ... in comparison with" IDC."""
    t = summary["settling_time_1e-3"]
    fidc, idc = t[("nominal", "fidc")], t[("nominal", "idc")]
    assert fidc < 0.5  # [s]: settled within the move
    # IDC has not settled by the end of the horizon (NaN), or later.
    assert math.isnan(idc) or idc > 2 * fidc


def test_fidc_torque_is_far_smoother_than_ctsm_nominally(summary):
    """Section 5: FIDC's torque "much smoother than that of the CTSM"."""
    rough = summary["tau_rms_second_difference"]
    assert rough[("nominal", "fidc")] < 0.01 * rough[("nominal", "ctsm")]


def test_fidc_amplifies_velocity_noise_more_than_idc(summary):
    sigma = SCENARIOS["velocity_noise"].factors["condition.velocity_noise"]
    rho = _rho(sigma, A2)  # 4.2 at 0.01 rad/s
    assert _ratio(summary, "velocity_noise") > rho / 2


def test_fidc_amplifies_position_noise_far_more_than_idc(summary):
    sigma = SCENARIOS["noise"].factors["condition.noise"]
    rho = _rho(sigma, A1)  # 89 at 1e-4 rad
    assert _ratio(summary, "noise") > rho / 2
